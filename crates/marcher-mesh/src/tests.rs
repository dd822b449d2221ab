//! The mesher's own tests: the extraction on random fields, the sphere's volume and area,
//! clean topology on fractal scenes, determinism across thread counts, stitching of runs,
//! dust removal and decimation.

use super::*;
use crate::extract::Extractor;
use std::path::Path;

fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name);
    marcher_scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn mesh_of(scene: &Scene, resolution: u32) -> Mesh {
    Mesher::new(scene, &MeshOptions::new(resolution))
        .expect("a mesher")
        .mesh(None)
        .expect("a mesh")
}

/// A small deterministic generator (SplitMix64).
fn noise(seed: u64) -> impl FnMut() -> f32 {
    let mut s = seed;
    move || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    }
}

/// Extracts a field given sample by sample into a mesh (positions only).
fn extract(grid: Grid, mut value: impl FnMut(u32, u32, u32) -> f32) -> Mesh {
    let [cx, cy, cz] = grid.cells;
    let mut ex = Extractor::new(grid, 0, 0);
    let mut mesh = Mesh::default();
    let mut fill = |ex: &mut Extractor, k: u32| {
        let buf = ex.plane_buffer();
        for j in 0..=cy {
            for i in 0..=cx {
                let edge = i == 0 || j == 0 || k == 0 || i == cx || j == cy || k == cz;
                let v = value(i, j, k);
                buf[(j * (cx + 1) + i) as usize] = if edge { v.max(0.0) } else { v };
            }
        }
    };
    let push = |mesh: &mut Mesh, made: crate::extract::Made| {
        mesh.vertices.extend(made.vertices.iter().map(|v| Vertex {
            position: v.position.map(|c| c as f32),
            normal: [0.0; 3],
            colour: [0.0; 3],
        }));
        mesh.faces.extend(made.faces);
    };
    fill(&mut ex, 0);
    let made = ex.start().unwrap();
    push(&mut mesh, made);
    for k in 0..cz {
        fill(&mut ex, k + 1);
        let made = ex.layer().unwrap();
        push(&mut mesh, made);
    }
    mesh
}

#[test]
fn random_fields_give_closed_oriented_manifolds() {
    // Random signs make every ambiguous face and cube configuration occur many times.
    let grid = Grid {
        origin: [0.0; 3],
        cell: 1.0,
        cells: [9, 8, 7],
    };
    let mut faces = 0;
    for seed in 0..60 {
        let mut rand = noise(seed);
        let mesh = extract(grid, |_, _, _| rand());
        let t = mesh.topology();
        assert!(t.is_clean(), "seed {seed}: {t:?}");
        assert_eq!(t.unused_vertices, 0, "seed {seed}");
        assert!(mesh.volume() > 0.0, "seed {seed}: outward orientation");
        faces += mesh.faces.len();
    }
    assert!(
        faces > 10_000,
        "the fields made surfaces ({faces} triangles)"
    );
}

#[test]
fn a_lone_inside_sample_is_a_tetrahedron_facing_out() {
    let grid = Grid {
        origin: [0.0; 3],
        cell: 1.0,
        cells: [2, 2, 2],
    };
    let mesh = extract(
        grid,
        |i, j, k| if (i, j, k) == (1, 1, 1) { -1.0 } else { 1.0 },
    );
    // The six crossings about the sample, joined as an octahedron: 8 triangles.
    assert_eq!((mesh.vertices.len(), mesh.faces.len()), (6, 8));
    assert!(mesh.topology().is_clean());
    // The crossings are halfway along each edge: an octahedron of "radius" ½.
    assert!(
        (mesh.volume() - 4.0 / 3.0 * 0.125).abs() < 1e-6,
        "{}",
        mesh.volume()
    );
}

#[test]
fn a_sphere_has_its_volume_and_area_and_the_error_falls_with_resolution() {
    let s = scene("sphere.toml");
    let r = 1.0f64;
    let (volume, area) = (
        4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
        4.0 * std::f64::consts::PI * r * r,
    );
    let mut last = (f64::MAX, f64::MAX);
    for n in [24, 48, 96] {
        let m = mesh_of(&s, n);
        assert!(m.topology().is_clean(), "{n}: {:?}", m.topology());
        assert_eq!(m.topology().components, 1);
        let ev = (m.volume() / volume - 1.0).abs();
        let ea = (m.area() / area - 1.0).abs();
        if n >= 48 {
            assert!(
                ev < 0.01 && ea < 0.01,
                "{n}: volume off by {ev}, area by {ea}"
            );
        }
        assert!(ev < last.0 && ea < last.1, "{n}: {ev} {ea} after {last:?}");
        last = (ev, ea);
        // Normals are the sphere's: the unit position.
        for v in &m.vertices {
            let p = glam::Vec3::from(v.position).normalize();
            assert!(p.dot(glam::Vec3::from(v.normal)) > 0.999, "{v:?}");
        }
        // The material's colour.
        assert!(m.vertices.iter().all(|v| v.colour == [0.7, 0.25, 0.2]));
    }
}

#[test]
fn fractal_scenes_mesh_clean() {
    for name in [
        "julia.toml",
        "kifs_menger.toml",
        "difference.toml",
        "mandelbulb.toml",
    ] {
        let m = mesh_of(&scene(name), 40);
        let t = m.topology();
        assert!(t.is_clean(), "{name}: {t:?}");
        assert!(m.faces.len() > 1000, "{name}: {} triangles", m.faces.len());
        assert!(m.volume() > 0.0, "{name}");
    }
}

#[test]
fn the_same_mesh_on_one_thread_and_two() {
    let s = scene("julia.toml");
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| mesh_of(&s, 36));
    let two = pool(2).install(|| mesh_of(&s, 36));
    assert!(one == two, "1 and 2 threads differ");
}

#[test]
fn runs_over_consecutive_layers_stitch_into_the_whole() {
    let s = scene("julia.toml");
    let mesher = Mesher::new(&s, &MeshOptions::new(30)).unwrap();
    let whole = mesher.mesh(None).unwrap();
    let n = mesher.layers();
    let mut stitched = Mesh::default();
    let mut tail = 0;
    for range in [0..7, 7..8, 8..19, 19..n] {
        let mut part = Mesh::default();
        let info = mesher
            .run(range.clone(), &mut part, &mut |_| {}, None)
            .unwrap();
        let offset = stitched.vertices.len() as u32;
        let skip = if range.start == 0 { 0 } else { info.prefix };
        let base = offset - skip;
        let prefix_to = tail;
        stitched
            .vertices
            .extend_from_slice(&part.vertices[skip as usize..]);
        stitched.faces.extend(
            part.faces
                .iter()
                .map(|f| f.map(|v| if v < skip { prefix_to + v } else { base + v })),
        );
        tail = base + info.tail;
    }
    assert!(stitched == whole, "stitched runs differ from the whole");
}

#[test]
fn clipping_closes_the_cut() {
    let mut s = scene("sphere.toml");
    s.clip.enabled = true;
    s.clip.normal = [0.0, 1.0, 0.0];
    s.clip.offset = 0.0;
    let m = mesh_of(&s, 48);
    assert!(m.topology().is_clean(), "{:?}", m.topology());
    let half = 2.0 / 3.0 * std::f64::consts::PI;
    assert!((m.volume() / half - 1.0).abs() < 0.01, "{}", m.volume());
    assert!(m.vertices.iter().all(|v| v.position[1] <= 1e-3));
}

#[test]
fn dust_is_removed_and_decimation_keeps_the_mesh_closed() {
    // At this resolution the sponge leaves specks of a cell or two beside its body.
    let mut m = mesh_of(&scene("kifs_menger.toml"), 64);
    let before = m.topology().components;
    let removed = m.remove_small(0.2);
    let t = m.topology();
    assert!(t.is_clean() && t.unused_vertices == 0);
    assert!(removed > 10, "{removed} of {before} pieces removed");
    assert_eq!(t.components + removed as u64, before);
    assert_eq!(t.components, 1);
    let mut s = mesh_of(&scene("sphere.toml"), 48);
    let n = s.faces.len();
    let (v0, a0) = (s.volume(), s.area());
    s.decimate(n / 4);
    let t = s.topology();
    assert!(t.is_clean() && t.components == 1, "{t:?}");
    assert!(s.faces.len() <= n / 4 + 8, "{} of {n}", s.faces.len());
    assert_eq!(t.unused_vertices, 0);
    assert!((s.volume() / v0 - 1.0).abs() < 0.01 && (s.area() / a0 - 1.0).abs() < 0.01);
}

#[test]
fn every_shipped_scene_meshes_closed_and_oriented() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut files = Vec::new();
    for d in [
        dir.clone(),
        dir.join("peers"),
        dir.join("plane"),
        dir.join("traps"),
    ] {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 45, "{} scenes", files.len());
    for path in files {
        let s = marcher_scene::load(&path).unwrap();
        let mut options = MeshOptions::new(20);
        if !s.fractal.bounding_radius().is_finite() {
            options.bounds = Some(Bounds {
                min: [-1.5; 3],
                max: [1.5; 3],
            });
        }
        let m = Mesher::new(&s, &options).unwrap().mesh(None).unwrap();
        let t = m.topology();
        assert!(
            t.is_clean() && t.unused_vertices == 0,
            "{}: {t:?}",
            path.display()
        );
        assert!(
            !m.faces.is_empty() && m.volume() > 0.0,
            "{}",
            path.display()
        );
    }
}

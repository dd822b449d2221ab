//! `marcher mesh`: a scene's surface as a closed triangle mesh (PLY, OBJ, STL or glTF),
//! streamed to the file layer by layer, or cleaned in memory first (dust, decimation).

use crate::{Failure, bad_input, catch_interrupts, chosen_frame, load, runtime, shown, target_of};
use indicatif::{ProgressBar, ProgressStyle};
use marcher_mesh::write::Writer;
use marcher_mesh::{Bounds, Format, Mesh, MeshError, MeshOptions, Mesher, Sink};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// The arguments of `marcher mesh`.
#[derive(clap::Args)]
pub struct MeshArgs {
    /// The scene: TOML, or a PNG with an embedded scene.
    scene: PathBuf,
    /// The mesh to write; its extension picks the format: .ply (binary, with normals and
    /// colours), .obj (normals and colours), .stl (binary) or .glb (binary glTF).
    #[arg(short, long, value_name = "OUT.ply")]
    output: PathBuf,
    /// Cells along the longest side of the box (2 to 8192). Memory grows with its square.
    #[arg(short, long, default_value_t = 256)]
    resolution: u32,
    /// The box to mesh, in scene units: X0,Y0,Z0,X1,Y1,Z1 (default: the fractal's bounding
    /// sphere's cube). The mesh is closed where the box cuts the surface.
    #[arg(long, value_name = "X0,Y0,Z0,X1,Y1,Z1", allow_hyphen_values = true)]
    bounds: Option<String>,
    /// The iso level of the distance estimate, in scene units (default: 0 for an exact
    /// distance, else the scene's hit epsilon with a cell as the pixel).
    #[arg(long, allow_hyphen_values = true)]
    level: Option<f32>,
    /// Simplify the mesh to about this many triangles (edge collapses that keep it closed).
    #[arg(long, value_name = "TRIANGLES")]
    decimate: Option<usize>,
    /// Remove the pieces whose bounding box's diagonal is shorter than this, in scene units
    /// (the dust a fractal leaves).
    #[arg(long, value_name = "SIZE", allow_hyphen_values = true)]
    min_size: Option<f32>,
    /// The frame of the scene's animation to mesh (frame 0 of an animated scene without it).
    #[arg(long, value_name = "N")]
    frame: Option<u32>,
    /// Threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar and no summary.
    #[arg(short, long)]
    quiet: bool,
}

/// `X0,Y0,Z0,X1,Y1,Z1` as a box.
fn parse_bounds(text: &str) -> Result<Bounds, String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && x.abs() <= 1e6)
                .ok_or_else(|| format!("`{}` is not a number from -1e6 to 1e6", s.trim()))
        })
        .collect::<Result<_, _>>()?;
    let [x0, y0, z0, x1, y1, z1] = v[..] else {
        return Err(format!(
            "give six numbers X0,Y0,Z0,X1,Y1,Z1, not {}",
            v.len()
        ));
    };
    if !(x0 < x1 && y0 < y1 && z0 < z1) {
        return Err(
            "each least corner must be below the greatest (X0 < X1, Y0 < Y1, Z0 < Z1)".into(),
        );
    }
    Ok(Bounds {
        min: [x0, y0, z0],
        max: [x1, y1, z1],
    })
}

pub fn mesh(args: MeshArgs) -> Result<(), Failure> {
    let started = Instant::now();
    marcher_render::setup::check_threads(args.threads)
        .map_err(|e| bad_input(format!("--threads: {e}")))?;
    let pool = marcher_render::pool_of(args.threads.unwrap_or(0)).map_err(runtime)?;
    let format = Format::of_path(&args.output).ok_or_else(|| {
        bad_input(format!(
            "{}: name the mesh .ply, .obj, .stl or .glb (the extension picks the format)",
            shown(&args.output)
        ))
    })?;
    let bounds = args
        .bounds
        .as_deref()
        .map(parse_bounds)
        .transpose()
        .map_err(|e| bad_input(format!("--bounds: {e}")))?;
    if let Some(l) = args.level
        && !l.is_finite()
    {
        return Err(bad_input("--level: give a number"));
    }
    if let Some(s) = args.min_size
        && !(s.is_finite() && s >= 0.0)
    {
        return Err(bad_input("--min-size: give a size of 0 or more"));
    }
    if args.decimate == Some(0) {
        return Err(bad_input("--decimate: give a number of triangles above 0"));
    }
    let loaded = load(&args.scene, args.quiet)?;
    let frame = chosen_frame(&loaded, args.frame, &args.scene)?;
    let scene = match frame {
        Some(n) => loaded.frame(n as f64).map_err(bad_input)?,
        None => loaded.scene.clone(),
    };
    let target = target_of(&args.output)?;
    crate::check_distinct(&loaded, &[(&args.output, &target)])?;
    let options = MeshOptions {
        resolution: args.resolution,
        bounds,
        level: args.level,
    };
    let mesher = Mesher::new(&scene, &options).map_err(|e| match e {
        MeshError::Resolution(_) => bad_input(format!("--resolution: {e}")),
        e => bad_input(format!("{}: {e}", shown(&args.scene))),
    })?;
    let stop = catch_interrupts()?;
    let spill_dir = target.scratch_dir();
    let layers = mesher.layers();
    let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = ProgressBar::new(layers as u64);
        bar.set_style(
            ProgressStyle::with_template("{spinner} [{bar:40}] {percent:>3}%  ETA {eta}  {msg}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        let [x, y, z] = mesher.grid().cells;
        bar.set_message(format!("{x}×{y}×{z} cells"));
        bar
    });
    let comment = format!("Marcher mesh of {}", shown(&args.scene));
    let failed = |e: MeshError| match e {
        MeshError::Stopped => Failure {
            code: 130,
            message: format!(
                "interrupted; {} was not written (an earlier file there is as it was)",
                shown(&args.output)
            ),
        },
        e => runtime(format!("{}: {e}", shown(&args.output))),
    };
    let mut progress = |n: u32| {
        if let Some(b) = &bar {
            b.set_position(n as u64);
        }
    };
    let in_memory = args.decimate.is_some() || args.min_size.is_some();
    let mut notes = Vec::new();
    let mut writer = Writer::new(format, &spill_dir, &comment).map_err(|e| {
        runtime(format!(
            "{}: cannot make a spill file: {e}",
            spill_dir.display()
        ))
    })?;
    pool.install(|| {
        if in_memory {
            let mut mesh = Mesh::default();
            mesher.run(0..layers, &mut mesh, &mut progress, Some(&stop))?;
            if let Some(size) = args.min_size {
                let removed = mesh.remove_small(size);
                notes.push(format!("{removed} pieces under {size} removed"));
            }
            if let Some(n) = args.decimate {
                let before = mesh.faces.len();
                let error = mesh.decimate(n);
                notes.push(format!(
                    "decimated from {before} triangles (error {:.2} % of its size)",
                    100.0 * error
                ));
            }
            writer.add(&marcher_mesh::Chunk {
                first: 0,
                vertices: &mesh.vertices,
                faces: &mesh.faces,
                previous: &[],
            })?;
            Ok(())
        } else {
            mesher
                .run(0..layers, &mut writer, &mut progress, Some(&stop))
                .map(|_| ())
        }
    })
    .map_err(failed)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let (vertices, triangles) = writer.counts();
    if triangles == 0 {
        return Err(runtime(format!(
            "{}: no surface in the box at level {} (nothing written); widen --bounds or raise --level",
            shown(&args.scene),
            mesher.level()
        )));
    }
    let written = marcher_render::output::stage(&target, Some(&stop), |w| writer.finish(w))
        .and_then(|(staged, _)| staged.commit());
    written.map_err(|e| runtime(format!("{}: cannot write: {e}", shown(&args.output))))?;
    if !args.quiet {
        let [x, y, z] = mesher.grid().cells;
        let mut line = format!(
            "{}: {vertices} vertices, {triangles} triangles from {x}×{y}×{z} cells at level {} in {:.2} s",
            shown(&args.output),
            mesher.level(),
            started.elapsed().as_secs_f64()
        );
        for n in notes {
            line += &format!("; {n}");
        }
        eprintln!("{line}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_bounds;

    #[test]
    fn bounds_are_six_numbers_least_first() {
        let b = parse_bounds("-1,-2,-3, 1,2,3").unwrap();
        assert_eq!((b.min, b.max), ([-1.0, -2.0, -3.0], [1.0, 2.0, 3.0]));
        assert!(parse_bounds("1,2,3").unwrap_err().contains("six numbers"));
        assert!(parse_bounds("1,0,0,0,1,1").unwrap_err().contains("below"));
        assert!(parse_bounds("a,0,0,1,1,1").unwrap_err().contains("`a`"));
        assert!(parse_bounds("nan,0,0,1,1,1").is_err());
    }
}

//! End-to-end tests of `marcher mesh`: the four formats from one mesh, the same bytes on
//! one thread and two, refusals before any work, an empty box, cleaning, and Ctrl-C.

use std::fs;
use std::process::{Command, Output};
use std::time::Duration;

mod common;
use common::{TempDir, assert_code, interrupt, s, stderr};

const SCENES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");

fn scene(name: &str) -> String {
    format!("{SCENES}{name}")
}

fn marcher(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(args)
        .output()
        .expect("run marcher")
}

/// The counts in a binary PLY's header.
fn ply_counts(bytes: &[u8]) -> (u64, u64) {
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("a header");
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    let count = |what: &str| -> u64 {
        header
            .lines()
            .find_map(|l| l.strip_prefix(&format!("element {what} ")))
            .expect(what)
            .parse()
            .unwrap()
    };
    let (v, f) = (count("vertex"), count("face"));
    assert_eq!(
        bytes.len() as u64 - end as u64 - 11,
        v * 27 + f * 13,
        "the body's size"
    );
    (v, f)
}

#[test]
fn one_mesh_in_four_formats_with_the_same_bytes_on_one_thread_and_two() {
    let dir = TempDir::new("mesh-formats");
    let julia = scene("julia.toml");
    let out = |name: &str| dir.path(name);
    for (name, threads) in [
        ("a.ply", "1"),
        ("b.ply", "2"),
        ("m.obj", "2"),
        ("m.stl", "2"),
        ("m.glb", "2"),
    ] {
        let o = marcher(&[
            "mesh",
            &julia,
            "-o",
            s(&out(name)),
            "-r",
            "40",
            "--threads",
            threads,
        ]);
        assert_code(&o, 0);
        assert!(stderr(&o).contains("triangles from 40×"), "{}", stderr(&o));
    }
    let ply = fs::read(out("a.ply")).unwrap();
    assert_eq!(
        ply,
        fs::read(out("b.ply")).unwrap(),
        "1 and 2 threads differ"
    );
    let (v, f) = ply_counts(&ply);
    assert!(f > 1000 && v > 500, "{v} vertices, {f} triangles");
    // STL: 80 bytes, the count, 50 bytes a triangle.
    let stl = fs::read(out("m.stl")).unwrap();
    assert_eq!(
        u32::from_le_bytes(stl[80..84].try_into().unwrap()) as u64,
        f
    );
    assert_eq!(stl.len() as u64, 84 + 50 * f);
    // OBJ: a v and a vn line per vertex, an f line per triangle.
    let obj = fs::read_to_string(out("m.obj")).unwrap();
    let lines = |p: &str| obj.lines().filter(|l| l.starts_with(p)).count() as u64;
    assert_eq!((lines("v "), lines("vn "), lines("f ")), (v, v, f));
    // glTF binary: magic, version 2, the file's length, a JSON chunk then the buffer.
    let glb = fs::read(out("m.glb")).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes(glb[4..8].try_into().unwrap()), 2);
    assert_eq!(
        u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize,
        glb.len()
    );
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    assert_eq!(&glb[16..20], b"JSON");
    let json = std::str::from_utf8(&glb[20..20 + json_len]).unwrap();
    assert!(
        json.contains("\"POSITION\"") && json.contains("\"COLOR_0\""),
        "{json}"
    );
    let bin = &glb[20 + json_len..];
    assert_eq!(&bin[4..8], b"BIN\0");
    assert_eq!(
        u32::from_le_bytes(bin[0..4].try_into().unwrap()) as u64,
        v * 36 + f * 12
    );
    assert_eq!(dir.entries().len(), 5, "no spill or temporary file is left");
}

#[test]
fn bad_requests_exit_2_before_any_work_and_write_nothing() {
    let dir = TempDir::new("mesh-refusals");
    let julia = scene("julia.toml");
    let out = dir.path("m.ply");
    let xyz = dir.path("m.xyz");
    let cases: &[(&[&str], &str)] = &[
        (&["-o", s(&xyz)], ".ply, .obj, .stl or .glb"),
        (&["-o", s(&out), "--bounds", "1,2,3"], "six numbers"),
        (
            &["-o", s(&out), "--bounds", "1,-1,-1,-1,1,1"],
            "below the greatest",
        ),
        (&["-o", s(&out), "-r", "1"], "--resolution"),
        (&["-o", s(&out), "-r", "9000"], "8192"),
        (&["-o", s(&out), "--frame", "2"], "no frames"),
        (&["-o", s(&out), "--decimate", "0"], "--decimate"),
        (&["-o", s(&out), "--min-size", "-1"], "--min-size"),
    ];
    for (args, message) in cases {
        let mut all = vec!["mesh", &julia];
        all.extend_from_slice(args);
        let o = marcher(&all);
        assert_code(&o, 2);
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
    // Infinitely many spheres have no bounding box of their own.
    let o = marcher(&["mesh", &scene("spheres.toml"), "-o", s(&out)]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("--bounds"), "{}", stderr(&o));
    // ... and mesh in a box given (cut closed by it).
    let o = marcher(&[
        "mesh",
        &scene("spheres.toml"),
        "-o",
        s(&out),
        "-r",
        "32",
        "--bounds",
        "-1,-1,-1,1,1,1",
    ]);
    assert_code(&o, 0);
    assert!(
        dir.entries() == vec!["m.ply".to_string()],
        "{:?}",
        dir.entries()
    );
}

#[test]
fn an_empty_box_is_a_failure_that_writes_nothing() {
    let dir = TempDir::new("mesh-empty");
    let out = dir.path("m.stl");
    let o = marcher(&[
        "mesh",
        &scene("sphere.toml"),
        "-o",
        s(&out),
        "-r",
        "8",
        "--bounds",
        "3,3,3,4,4,4",
    ]);
    assert_code(&o, 1);
    assert!(
        stderr(&o).contains("no surface in the box"),
        "{}",
        stderr(&o)
    );
    assert!(dir.entries().is_empty());
}

#[test]
fn dust_removal_and_decimation_report_what_they_did() {
    let dir = TempDir::new("mesh-clean");
    let out = dir.path("m.ply");
    let o = marcher(&[
        "mesh",
        &scene("sphere.toml"),
        "-o",
        s(&out),
        "-r",
        "48",
        "--decimate",
        "2000",
        "--min-size",
        "0.5",
    ]);
    assert_code(&o, 0);
    let text = stderr(&o);
    assert!(
        text.contains("0 pieces under 0.5 removed") && text.contains("decimated from"),
        "{text}"
    );
    let (_, f) = ply_counts(&fs::read(&out).unwrap());
    assert!((1500..=2000).contains(&f), "{f} triangles");
}

/// Ctrl-C (SIGINT) while meshing: exit 130, the earlier file untouched, no other file.
#[test]
fn an_interrupted_mesh_leaves_the_earlier_file_and_nothing_else() {
    let dir = TempDir::new("mesh-interrupt");
    let out = dir.path("m.ply");
    fs::write(&out, b"the earlier result").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args([
            "mesh",
            &scene("julia.toml"),
            "-o",
            s(&out),
            "-r",
            "2000",
            "--threads",
            "1",
            "--quiet",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run marcher");
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "marcher ended before the interrupt"
    );
    interrupt(child, Duration::from_secs(20));
    assert_eq!(fs::read(&out).unwrap(), b"the earlier result");
    assert_eq!(dir.entries(), vec!["m.ply".to_string()]);
}

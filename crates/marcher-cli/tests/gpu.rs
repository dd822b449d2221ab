//! `marcher render --device`: the GPU back end from the command line, on whatever adapter
//! wgpu finds (in CI Mesa's lavapipe), and what happens where there is none.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{TempDir, assert_code, s, stderr};

const JULIA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/julia.toml");
const JULIA_ENV: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenes/julia_env_path.toml"
);

/// Renders `scene` at 64×48 to `out` on `device`; `hidden` hides every GPU adapter (no
/// Vulkan driver, and only the Vulkan back end).
fn render(scene: &str, out: &Path, device: &str, hidden: bool) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_marcher"));
    cmd.args([
        "render",
        scene,
        "-o",
        s(out),
        "--width",
        "64",
        "--height",
        "48",
    ])
    .args(["--device", device]);
    if hidden {
        let none = out.with_file_name("no-such-icd.json");
        cmd.env("VK_ICD_FILENAMES", &none)
            .env("VK_DRIVER_FILES", &none)
            .env("WGPU_BACKEND", "vulkan");
    }
    cmd.output().expect("run marcher")
}

#[test]
fn device_gpu_draws_the_cpus_picture_and_says_where() {
    let dir = TempDir::new("gpu-parity");
    let (gpu, cpu) = (dir.path("gpu.png"), dir.path("cpu.png"));
    let o = render(JULIA, &gpu, "gpu", false);
    assert_code(&o, 0);
    assert!(
        stderr(&o).contains("rendering on the GPU: "),
        "{}",
        stderr(&o)
    );
    assert_code(&render(JULIA, &cpu, "cpu", false), 0);
    let a = marcher_render::Rgb8::read_png(&gpu).unwrap();
    let b = marcher_render::Rgb8::read_png(&cpu).unwrap();
    let c = marcher_render::compare(&a, &b).unwrap();
    assert!(c.hit_agreement >= 0.999, "{c:?}");
    assert!(c.both_hit > 500 && c.mean_grey_difference <= 1.0, "{c:?}");
}

#[test]
fn device_gpu_without_an_adapter_exits_2_and_writes_nothing() {
    let dir = TempDir::new("gpu-none");
    let out = dir.path("out.png");
    let o = render(JULIA, &out, "gpu", true);
    assert_code(&o, 2);
    assert!(
        stderr(&o).contains("no GPU adapter was found"),
        "{}",
        stderr(&o)
    );
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn device_auto_without_an_adapter_renders_the_cpus_bytes() {
    let dir = TempDir::new("gpu-auto");
    let (auto, cpu) = (dir.path("auto.png"), dir.path("cpu.png"));
    let o = render(JULIA, &auto, "auto", true);
    assert_code(&o, 0);
    assert!(!stderr(&o).contains("GPU"), "{}", stderr(&o));
    assert_code(&render(JULIA, &cpu, "cpu", false), 0);
    assert_eq!(std::fs::read(&auto).unwrap(), std::fs::read(&cpu).unwrap());
}

#[test]
fn device_gpu_refuses_what_only_the_cpu_renders_before_any_work() {
    let dir = TempDir::new("gpu-unsupported");
    let out = dir.path("out.png");
    let o = render(JULIA_ENV, &out, "gpu", false);
    assert_code(&o, 2);
    let e = stderr(&o);
    assert!(
        e.contains("julia_env_path.toml") && e.contains("environment maps"),
        "{e}"
    );
    assert!(e.contains("--device cpu"), "{e}");
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

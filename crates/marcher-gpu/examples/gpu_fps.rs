//! Frames per second of the GPU back end: `gpu_fps SCENE WIDTH HEIGHT FRAMES` renders the
//! scene once to compile its pipeline, then FRAMES times (colour only, read back to the
//! host as the CLI's renders are), and prints the mean; then once on the CPU engine at the
//! same size, for comparison. `bench/gpu.sh` runs it over the peer scenes.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        eprintln!("usage: gpu_fps SCENE WIDTH HEIGHT FRAMES");
        std::process::exit(2);
    }
    let number = |i: usize| -> u32 {
        args[i].parse().unwrap_or_else(|_| {
            eprintln!("gpu_fps: `{}` is not a whole number", args[i]);
            std::process::exit(2)
        })
    };
    let mut scene = marcher_scene::load(std::path::Path::new(&args[1])).unwrap_or_else(|e| {
        eprintln!("gpu_fps: {e}");
        std::process::exit(2)
    });
    (scene.image.width, scene.image.height) = (number(2), number(3));
    let frames = number(4).max(1);
    let gpu = marcher_gpu::Gpu::new(false).unwrap_or_else(|e| {
        eprintln!("gpu_fps: {e}");
        std::process::exit(2)
    });
    let fail = |e: marcher_gpu::GpuError| -> ! {
        eprintln!("gpu_fps: {e}");
        std::process::exit(1)
    };
    let t = Instant::now();
    gpu.render(&scene, false, None, None)
        .unwrap_or_else(|e| fail(e));
    let first = t.elapsed().as_secs_f64();
    let t = Instant::now();
    for _ in 0..frames {
        gpu.render(&scene, false, None, None)
            .unwrap_or_else(|e| fail(e));
    }
    let each = t.elapsed().as_secs_f64() / frames as f64;
    let t = Instant::now();
    marcher_render::render(&scene, &marcher_render::RenderOptions::default()).unwrap_or_else(|e| {
        eprintln!("gpu_fps: the CPU: {e}");
        std::process::exit(1)
    });
    let cpu = t.elapsed().as_secs_f64();
    println!(
        "{} {}x{}: {:.1} fps ({:.2} ms a frame; first frame with the pipeline's compilation {:.0} ms) on {}; CPU engine {:.1} ms ({:.1}x)",
        args[1],
        scene.image.width,
        scene.image.height,
        1.0 / each,
        each * 1e3,
        first * 1e3,
        gpu.name(),
        cpu * 1e3,
        cpu / each
    );
}

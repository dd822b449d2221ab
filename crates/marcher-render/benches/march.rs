//! Rays per second of the whole engine (march, normals, shadows, shading) on the peer
//! scenes, one thread, at every packet width, in single and (`…_f64`) double precision:
//! `cargo bench -p marcher-render --bench march`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use marcher_core::scene::Precision;
use marcher_render::{LaneWidth, Region, RenderOptions};
use std::path::Path;

fn march(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut group = c.benchmark_group("rays");
    let precisions = [("", Precision::F32), ("_f64", Precision::F64)];
    for (name, (suffix, precision)) in ["julia_quat", "sierpinski"]
        .into_iter()
        .flat_map(|n| precisions.map(|p| (n, p)))
    {
        let path = root.join(format!("scenes/peers/{name}.toml"));
        let mut scene = marcher_scene::load(&path).expect("the peer scene loads");
        scene.march.precision = precision;
        let name = format!("{name}{suffix}");
        // The middle of the image, where the fractal is: 128×96 rays.
        let region = Region {
            x: scene.image.width / 2 - 64,
            y: scene.image.height / 2 - 48,
            width: 128,
            height: 96,
        };
        group.throughput(Throughput::Elements(128 * 96));
        for lanes in [
            LaneWidth::Scalar,
            LaneWidth::X4,
            LaneWidth::X8,
            LaneWidth::X16,
        ] {
            let opts = RenderOptions {
                threads: Some(1),
                lanes,
                region: Some(region),
                ..Default::default()
            };
            group.bench_with_input(BenchmarkId::new(&name, lanes.count()), &opts, |b, opts| {
                b.iter(|| marcher_render::render(&scene, opts).expect("renders"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, march);
criterion_main!(benches);

//! Distance-estimate throughput of every formula at every lane width, beside the machine's
//! fused-multiply-add peak: `cargo bench -p marcher-core --bench de`.
//!
//! The points are a fixed pseudo-random set near each formula's surface (0 < DE < 0.25),
//! where marching spends its steps. For each formula the bench also prints the mean
//! iterations per evaluation at those points, so evaluations per second convert into
//! iterations per second and, with the operations per iteration, into a share of the peak.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use marcher_core::fractal::{FORMULAS, Fractal, Orbit};
use marcher_core::lane::V3;
use marcher_core::quat::Quat;
use marcher_core::sample::cube_points;
use marcher_core::simd::{Width, de_batch, fma_peak_probe};
use std::hint::black_box;

/// Points per measured batch (a multiple of every lane width).
const POINTS: usize = 1024;

/// Counts iterations: lanes still iterating, summed over every iteration.
struct Count(u64);

impl Orbit<f32> for Count {
    fn visit(&mut self, _: Quat<f32>, active: bool) {
        self.0 += active as u64;
    }
}

fn near_surface(f: &Fractal) -> Vec<glam::Vec3> {
    let bound = f.bounding_radius().min(4.0);
    let mut pts: Vec<glam::Vec3> = cube_points(7, 400_000, bound)
        .filter(|&p| {
            let d = f.de(V3::<f32>::splat(p), &mut ());
            d > 0.0 && d < 0.25
        })
        .take(POINTS)
        .collect();
    // Formulas whose shell is thin everywhere still get a full batch.
    let mut i = 0;
    while pts.len() < POINTS && !pts.is_empty() {
        pts.push(pts[i]);
        i += 1;
    }
    pts
}

fn bench_width(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    f: &Fractal,
    pts: &[[f32; 3]],
    width: Width,
) {
    let mut out = vec![0.0; pts.len()];
    group.bench_with_input(BenchmarkId::new(name, width.count()), pts, |b, pts| {
        b.iter(|| {
            de_batch(f, black_box(pts), &mut out, width);
            out[0]
        })
    });
}

fn de(c: &mut Criterion) {
    let mut group = c.benchmark_group("de");
    group.throughput(Throughput::Elements(POINTS as u64));
    for info in FORMULAS {
        let f = Fractal::from_tag(info.tag).expect("registered");
        let pts = near_surface(&f);
        if pts.is_empty() {
            continue;
        }
        let mut count = Count(0);
        for &p in &pts {
            f.de(V3::<f32>::splat(p), &mut count);
        }
        eprintln!(
            "{}: {:.2} iterations per evaluation at these points",
            info.tag,
            count.0 as f64 / pts.len() as f64
        );
        let pts: Vec<[f32; 3]> = pts.iter().map(|p| p.to_array()).collect();
        for width in [Width::Scalar, Width::X4, Width::X8, Width::X16] {
            bench_width(&mut group, info.tag, &f, &pts, width);
        }
    }
    group.finish();
}

fn fma_peak(c: &mut Criterion) {
    const ROUNDS: u32 = 20_000;
    let (_, lanes) = fma_peak_probe(1);
    let mut group = c.benchmark_group("fma_peak");
    // Elements are single-lane fused multiply-adds (2 floating-point operations each).
    group.throughput(Throughput::Elements(ROUNDS as u64 * 12 * lanes as u64));
    group.bench_function(BenchmarkId::new("lanes", lanes), |b| {
        b.iter(|| fma_peak_probe(black_box(ROUNDS)))
    });
    group.finish();
}

criterion_group!(benches, fma_peak, de);
criterion_main!(benches);

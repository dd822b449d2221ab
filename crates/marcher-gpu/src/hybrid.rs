//! The hybrid's chain in the parameter buffer, after its settings, as `hybrid.wgsl` reads
//! it: a header (the number of ops, what `Hybrid::new` derives, the slice's rows), then
//! one fixed-size record per op of the chain as `Hybrid::new` compiles it (a step once per
//! repeat, an addition taken over by the step before in that step's record), with the
//! parameters prepared as the Rust prepares them (products, rotation matrices, turns).

use marcher_core::fractal::hybrid::steps::{STEPS, Step};
use marcher_core::fractal::hybrid::{ChainStep, Hybrid};
use marcher_core::fractal::slice::Slice;
use marcher_core::lane::V3;
use marcher_core::rotation::Rotation;

/// Floats before the first record (`HYBRID_CHAIN_HEADER`): the number of ops, four_d,
/// log, squared, whether the slice is turned, its rows (16).
const HEADER: usize = 21;
/// Floats per op (`HYBRID_OP_STRIDE`).
const STRIDE: usize = 20;
/// Where an op's parameters start (`HYBRID_OP_PARAMS`): after the kind, first, last, the
/// addition and its constant (4).
const PARAMS: usize = 8;

/// What a record's step adds at its end (`HYBRID_ADD_*`).
const ADD_NOTHING: f32 = 0.0;
const ADD_CONSTANT: f32 = 1.0;
const ADD_POINT: f32 = 2.0;

/// An iteration number as the shader compares it: exact below 2²⁴, and numbers beyond
/// any chain's iterations stay beyond them.
fn iteration(i: u32) -> f32 {
    i.min(1 << 24) as f32
}

fn flag(b: bool) -> f32 {
    if b { 1.0 } else { 0.0 }
}

/// The step's parameters as the shader reads them.
fn params(step: &Step, four: bool) -> Vec<f32> {
    match step {
        Step::BoxFold(s) => vec![s.limit, s.value, flag(s.value == 2.0 * s.limit)],
        Step::SphereFold(s) => {
            let (min2, fixed2) = (s.min_radius * s.min_radius, s.fixed_radius * s.fixed_radius);
            let inner = if min2 > 0.0 { fixed2 / min2 } else { 1.0 };
            let mut v = vec![min2, fixed2, inner, min2.max(1e-30)];
            v.extend(s.offset);
            v
        }
        Step::Scale(s) => {
            let mut v = vec![s.scale, s.scale.abs(), flag(s.point == [0.0; 3])];
            v.extend(s.point.map(|q| q * (s.scale - 1.0)));
            v
        }
        Step::Rotate(s) => match Rotation::from_euler_deg(s.angles_deg) {
            Some(r) => std::iter::once(1.0)
                .chain(r.0.into_iter().flatten())
                .collect(),
            None => vec![0.0],
        },
        Step::Translate(s) => s.offset.to_vec(),
        Step::Menger(s) => {
            let offset = s.scale_point.map(|c| c * (s.scale - 1.0));
            let mut v = vec![s.scale];
            v.extend(offset);
            v.push(0.5 * offset[2]);
            v
        }
        Step::BulbPower(s) => {
            // `Mandelbulb::whole_power` and `turn`.
            let n = s.power;
            let whole = (n.fract() == 0.0 && (2.0..=16.0).contains(&n)).then_some(n as u32);
            let turn = |deg: f32| match whole {
                Some(k) if deg != 0.0 => {
                    let (sin, cos) = (k as f32 * deg.to_radians()).sin_cos();
                    [1.0, cos, sin]
                }
                _ => [0.0; 3],
            };
            let mut v = vec![
                n,
                flag(s.polar),
                whole.unwrap_or(0) as f32,
                s.theta_offset_deg.to_radians(),
                s.phi_offset_deg.to_radians(),
            ];
            v.extend(turn(s.theta_offset_deg));
            v.extend(turn(s.phi_offset_deg));
            v.push(n - 1.0);
            v
        }
        Step::AddC(s) => constant(s.c, four).to_vec(),
        _ => Vec::new(),
    }
}

/// The constant of a 4D chain, or its first three coordinates.
fn constant(c: [f32; 4], four: bool) -> [f32; 4] {
    if four { c } else { [c[0], c[1], c[2], 0.0] }
}

/// An op of `s`, which adds nothing unless it is `add_point`.
fn record(s: &ChainStep, four: bool) -> [f32; STRIDE] {
    let mut r = [0.0; STRIDE];
    let kind = STEPS
        .iter()
        .position(|info| info.tag == s.step.tag())
        .expect("a library step");
    r[0] = kind as f32;
    r[1] = iteration(s.first);
    r[2] = iteration(s.last);
    r[3] = if matches!(s.step, Step::AddPoint(_)) {
        ADD_POINT
    } else {
        ADD_NOTHING
    };
    let p = params(&s.step, four);
    r[PARAMS..PARAMS + p.len()].copy_from_slice(&p);
    r
}

/// Appends the chain of `h` after its settings.
pub(crate) fn pack_chain(h: &Hybrid, out: &mut Vec<f32>) {
    let steps = h.steps();
    let (four, log, squared) = (h.is_four_d(), h.is_log(), h.is_squared());

    // `compile`.
    let mut records: Vec<[f32; STRIDE]> = Vec::new();
    let mut previous: Option<&ChainStep> = None;
    for s in steps {
        if let (Some(p), Some(last)) = (previous, records.last_mut())
            && s.step.is_addition()
            && last[3] == ADD_NOTHING
            && p.step.takes_addition()
            && (p.repeat, p.first, p.last) == (1, s.first, s.last)
            && s.repeat == 1
        {
            match &s.step {
                Step::AddC(a) => {
                    last[3] = ADD_CONSTANT;
                    last[4..8].copy_from_slice(&constant(a.c, four));
                }
                _ => last[3] = ADD_POINT,
            }
            previous = None;
            continue;
        }
        let op = record(s, four);
        records.extend(std::iter::repeat_n(op, s.repeat as usize));
        previous = Some(s);
    }

    // The slice's rows, `Slice::new`'s in f64, read off its points: column j is the
    // image of the j-th unit vector.
    let angles = h.settings.slice_rotation_deg;
    let mut rows = [[0.0f32; 4]; 4];
    for j in 0..4 {
        let e = |i: usize| if i == j { 1.0 } else { 0.0 };
        let q = Slice::new(e(3), angles).point(V3::<f32>::new(e(0), e(1), e(2)));
        for (row, x) in rows.iter_mut().zip([q.r, q.i, q.j, q.k]) {
            row[j] = x;
        }
    }

    out.extend([
        records.len() as f32,
        flag(four),
        flag(log),
        flag(squared),
        flag(angles != [0.0; 3]),
    ]);
    out.extend(rows.iter().flatten());
    debug_assert_eq!(HEADER, 5 + 16);
    for r in &records {
        out.extend(r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use marcher_core::fractal::Fractal;
    use marcher_core::fractal::hybrid::HybridSettings;

    fn wgsl() -> &'static str {
        crate::shader::twin("hybrid").expect("the hybrid's twin")
    }

    fn declares(name: &str, value: usize) -> bool {
        wgsl().contains(&format!("const {name}: u32 = {value}u;"))
    }

    #[test]
    fn the_layout_is_the_shaders() {
        assert!(declares("HYBRID_CHAIN_HEADER", HEADER));
        assert!(declares("HYBRID_OP_STRIDE", STRIDE));
        assert!(declares("HYBRID_OP_PARAMS", PARAMS));
        assert!(declares("HYBRID_ADD_CONSTANT", ADD_CONSTANT as usize));
        assert!(declares("HYBRID_ADD_POINT", ADD_POINT as usize));
        for (i, info) in STEPS.iter().enumerate() {
            let name = format!("HYBRID_KIND_{}", info.tag.to_ascii_uppercase());
            assert!(
                declares(&name, i),
                "`{}` is not kind {i} in the shader",
                info.tag
            );
            let p = params(&Step::from_tag(info.tag).unwrap(), true);
            assert!(
                PARAMS + p.len() <= STRIDE,
                "`{}` has too many parameters",
                info.tag
            );
        }
        assert!(declares(
            "HYBRID_MAX_OPS",
            marcher_core::fractal::hybrid::MAX_STEPS
                * marcher_core::fractal::hybrid::MAX_REPEAT as usize
        ));
    }

    /// The preset: the bulb with the point added in iterations 1–2, then the box whose
    /// scale adds it: four records, linear (no power in the last iteration).
    #[test]
    fn the_preset_fuses_its_additions() {
        let h = Hybrid::default();
        let mut out = Vec::new();
        pack_chain(&h, &mut out);
        assert_eq!(&out[..5], &[4.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(out.len(), HEADER + 4 * STRIDE);
        let rec = |k: usize| &out[HEADER + k * STRIDE..HEADER + (k + 1) * STRIDE];
        assert_eq!(&rec(0)[..4], &[9.0, 1.0, 2.0, ADD_POINT]);
        assert_eq!(rec(0)[PARAMS + 2], 8.0, "power 8 is whole");
        assert_eq!(&rec(1)[..4], &[0.0, 3.0, 0.0, ADD_NOTHING]);
        assert_eq!(&rec(3)[..4], &[2.0, 3.0, 0.0, ADD_POINT]);
        // The identity slice.
        assert_eq!(&out[5..9], &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(&out[17..21], &[0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn a_quaternion_chain_is_4d_and_squared() {
        let steps = ["quat_square", "rotation", "add_c", "quat_cube", "add_c"]
            .map(|t| ChainStep::new(Step::from_tag(t).unwrap()))
            .to_vec();
        let settings = HybridSettings {
            slice_rotation_deg: [10.0, 0.0, -20.0],
            ..HybridSettings::default()
        };
        let h = Hybrid::new(settings, steps).unwrap();
        let mut out = Vec::new();
        pack_chain(&h, &mut out);
        // The cube takes the second addition over.
        assert_eq!(&out[..5], &[4.0, 1.0, 1.0, 1.0, 1.0]);
        assert_eq!(out[HEADER + 3 * STRIDE + 3], ADD_CONSTANT);
        // The rows are the slice's.
        let s = Slice::new(0.5, h.settings.slice_rotation_deg);
        let q = s.point(V3::<f32>::new(0.25, -0.5, 1.0));
        let p = [0.25f32, -0.5, 1.0, 0.5];
        for (i, want) in [q.r, q.i, q.j, q.k].into_iter().enumerate() {
            let row = &out[5 + 4 * i..9 + 4 * i];
            let got: f32 = row.iter().zip(p).map(|(a, b)| a * b).sum();
            assert!((got - want).abs() < 1e-6, "row {i}: {got} vs {want}");
        }
    }

    /// A step runs once per repeat, each an op; a repeated step takes no addition over,
    /// nor does a scaling about another point than the origin.
    #[test]
    fn repeats_are_ops_of_their_own() {
        let step = |tag: &str, repeat: u32| ChainStep {
            repeat,
            ..ChainStep::new(Step::from_tag(tag).unwrap())
        };
        let mut about = Step::from_tag("scale").unwrap();
        about
            .set(
                "point",
                &marcher_core::params::ParamValue::Vector(vec![1.0, 0.0, 0.0]),
            )
            .unwrap();
        let steps = vec![
            step("scale", 2),
            step("add_point", 1),
            ChainStep::new(about),
            step("add_point", 3),
        ];
        let h = Hybrid::new(HybridSettings::default(), steps).unwrap();
        let mut out = Vec::new();
        pack_chain(&h, &mut out);
        let ops: Vec<[f32; 2]> = out[HEADER..].chunks(STRIDE).map(|r| [r[0], r[3]]).collect();
        let (scale, add_point) = (2.0, 13.0);
        assert_eq!(
            ops,
            [
                [scale, ADD_NOTHING],
                [scale, ADD_NOTHING],
                [add_point, ADD_POINT],
                [scale, ADD_NOTHING],
                [add_point, ADD_POINT],
                [add_point, ADD_POINT],
                [add_point, ADD_POINT],
            ]
        );
        assert_eq!(out[0], 7.0);
    }

    #[test]
    fn pack_appends_after_the_settings() {
        let f = Fractal::from_tag("hybrid").unwrap();
        let mut out = Vec::new();
        crate::shader::pack(&f, &mut out);
        let settings: usize = f
            .params()
            .iter()
            .map(|p| match p.kind {
                marcher_core::params::ParamKind::Vector(n) => n,
                _ => 1,
            })
            .sum();
        assert_eq!(out[settings], 4.0);
    }
}

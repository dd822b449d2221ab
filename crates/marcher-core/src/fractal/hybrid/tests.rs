//! A chain of one formula's steps computes that formula's bits; random chains pass the
//! registry's property tests.

use super::steps::*;
use super::*;
use crate::fractal::kifs::{FOLD_MENGER, FOLD_OCTAHEDRAL, Kifs};
use crate::fractal::mandelbox::Mandelbox;
use crate::fractal::mandelbulb::Mandelbulb;
use crate::fractal::quat_cubic_julia::QuatCubicJulia;
use crate::fractal::quat_julia::QuatJulia;
use crate::fractal::quat_mandelbrot::QuatMandelbrot;
use crate::fractal::sierpinski::Sierpinski;
use crate::fractal::tests::{check_finite, check_lower_bound, check_positive_outside};
use crate::fractal::{Formula, Fractal};
use crate::packet::Pack;
use crate::sample::{Hash, cube_points};
use glam::Vec3;

fn once(step: Step) -> ChainStep {
    ChainStep::new(step)
}

fn hybrid(settings: HybridSettings, steps: Vec<Step>) -> Hybrid {
    Hybrid::new(settings, steps.into_iter().map(once).collect()).unwrap()
}

/// The addition of a formula: the point, or in Julia mode its constant.
fn addition(julia: bool, c: [f32; 3]) -> Step {
    if julia {
        Step::AddC(AddC {
            c: [c[0], c[1], c[2], 0.0],
        })
    } else {
        Step::AddPoint(AddPoint {})
    }
}

fn bulb_chain(m: &Mandelbulb) -> Hybrid {
    let settings = HybridSettings {
        iterations: m.iterations,
        escape_radius: m.escape_radius,
        bound: m.bounding_radius(),
        ..Default::default()
    };
    let power = BulbPower {
        power: m.power,
        polar: m.polar,
        theta_offset_deg: m.theta_offset_deg,
        phi_offset_deg: m.phi_offset_deg,
    };
    hybrid(
        settings,
        vec![Step::BulbPower(power), addition(m.julia, m.c)],
    )
}

fn box_chain(m: &Mandelbox) -> Hybrid {
    let settings = HybridSettings {
        iterations: m.iterations,
        escape_radius: m.escape_radius,
        de_shift: (m.scale - 1.0).abs(),
        bound: m.bounding_radius(),
        ..Default::default()
    };
    let mut steps = vec![
        Step::BoxFold(BoxFold {
            limit: m.fold_limit,
            value: m.fold_value,
        }),
        Step::SphereFold(SphereFold {
            min_radius: m.min_radius,
            fixed_radius: m.fixed_radius,
            offset: m.offset,
        }),
    ];
    if m.rotation_deg != [0.0; 3] {
        steps.push(Step::Rotate(Rotate {
            angles_deg: m.rotation_deg,
        }));
    }
    steps.push(Step::Scale(Scale {
        scale: m.scale,
        point: [0.0; 3],
    }));
    steps.push(addition(m.julia, m.c));
    hybrid(settings, steps)
}

fn kifs_chain(k: &Kifs) -> Hybrid {
    let radius = k.attractor_radius();
    let settings = HybridSettings {
        iterations: k.iterations,
        escape_radius: k.escape_radius.max(radius),
        de: 1,
        de_shift: radius,
        bound: k.bounding_radius(),
        ..Default::default()
    };
    let mut steps = Vec::new();
    if k.rotation_before_deg != [0.0; 3] {
        steps.push(Step::Rotate(Rotate {
            angles_deg: k.rotation_before_deg,
        }));
    }
    let scale = Step::Scale(Scale {
        scale: k.scale,
        point: k.scale_point,
    });
    match k.fold {
        FOLD_MENGER => {
            assert_eq!(
                k.rotation_after_deg, [0.0; 3],
                "a Menger step has no rotation inside"
            );
            steps.push(Step::Menger(Menger {
                scale: k.scale,
                scale_point: k.scale_point,
            }));
        }
        fold => {
            steps.push(if fold == FOLD_OCTAHEDRAL {
                Step::OctahedralFold(OctahedralFold {})
            } else {
                Step::TetrahedralFold(TetrahedralFold {})
            });
            if k.rotation_after_deg != [0.0; 3] {
                steps.push(Step::Rotate(Rotate {
                    angles_deg: k.rotation_after_deg,
                }));
            }
            steps.push(scale);
        }
    }
    hybrid(settings, steps)
}

/// A chain of one quaternion power and an addition, on the formula's slice.
fn quat_chain(
    power: Step,
    add: Step,
    iterations: u32,
    escape: f32,
    slice: (f32, [f32; 3]),
    bound: f32,
) -> Hybrid {
    let settings = HybridSettings {
        iterations,
        escape_radius: escape,
        bound,
        slice_w: slice.0,
        slice_rotation_deg: slice.1,
        ..Default::default()
    };
    hybrid(settings, vec![power, add])
}

/// Every formula that is a chain of library steps, with variants, beside its chain.
fn formulas_and_chains() -> Vec<(Fractal, Hybrid)> {
    let mut out = Vec::new();
    let bulbs = [
        Mandelbulb::default(),
        Mandelbulb {
            power: 7.5,
            polar: true,
            theta_offset_deg: 10.0,
            phi_offset_deg: -20.0,
            ..Default::default()
        },
        Mandelbulb {
            julia: true,
            c: [0.3, -0.4, 0.2],
            power: 3.0,
            ..Default::default()
        },
    ];
    for m in bulbs {
        out.push((Fractal::Mandelbulb(m.clone()), bulb_chain(&m)));
    }
    let boxes = [
        Mandelbox::default(),
        Mandelbox {
            scale: 2.5,
            fold_value: 1.7,
            offset: [0.1, 0.0, -0.2],
            rotation_deg: [10.0, 0.0, 25.0],
            ..Default::default()
        },
        Mandelbox {
            julia: true,
            c: [0.4, 0.2, -0.3],
            ..Default::default()
        },
    ];
    for m in boxes {
        out.push((Fractal::Mandelbox(m.clone()), box_chain(&m)));
    }
    let s = Sierpinski {
        rotation_before_deg: [5.0, 10.0, 0.0],
        rotation_after_deg: [0.0, -8.0, 3.0],
        ..Default::default()
    };
    out.push((Fractal::Sierpinski(s.clone()), kifs_chain(&s.as_kifs())));
    let kifs = [
        Kifs::default(),
        Kifs {
            fold: FOLD_OCTAHEDRAL,
            scale_point: [1.0, 0.0, 0.0],
            ..Default::default()
        },
        Kifs {
            fold: FOLD_MENGER,
            scale: 3.0,
            rotation_before_deg: [0.0, 12.0, 0.0],
            ..Default::default()
        },
    ];
    for k in kifs {
        out.push((Fractal::Kifs(k.clone()), kifs_chain(&k)));
    }
    let (square, cube) = (Step::QuatSquare(QuatSquare {}), Step::QuatCube(QuatCube {}));
    for j in [
        QuatJulia::default(),
        QuatJulia {
            slice_w: 0.2,
            slice_rotation_deg: [20.0, -10.0, 35.0],
            ..Default::default()
        },
    ] {
        let chain = quat_chain(
            square.clone(),
            Step::AddC(AddC { c: j.c }),
            j.iterations,
            j.escape_radius,
            (j.slice_w, j.slice_rotation_deg),
            j.bounding_radius(),
        );
        out.push((Fractal::QuatJulia(j), chain));
    }
    let m = QuatMandelbrot {
        slice_rotation_deg: [0.0, 30.0, 0.0],
        ..Default::default()
    };
    let chain = quat_chain(
        square,
        Step::AddPoint(AddPoint {}),
        m.iterations,
        m.escape_radius,
        (m.slice_w, m.slice_rotation_deg),
        m.bounding_radius(),
    );
    out.push((Fractal::QuatMandelbrot(m), chain));
    let j = QuatCubicJulia::default();
    let chain = quat_chain(
        cube,
        Step::AddC(AddC { c: j.c }),
        j.iterations,
        j.escape_radius,
        (j.slice_w, j.slice_rotation_deg),
        j.bounding_radius(),
    );
    out.push((Fractal::QuatCubicJulia(j), chain));
    out
}

/// `de`, but |p| − `bound` outside radius `bound` where `de` ≤ 0: the hybrid's estimate
/// of a chain whose own estimate is `de`.
fn floored(p: Vec3, de: f32, bound: f32) -> f32 {
    let p = V3::<f32>::splat(p);
    if p.dot(p) > bound * bound && de <= 0.0 {
        p.length() - bound
    } else {
        de
    }
}

/// Points in and about a set of bounding radius `r`, with the surface's neighbourhood
/// well covered.
fn points(r: f32) -> impl Iterator<Item = Vec3> {
    cube_points(11, 3000, r).chain(cube_points(12, 1000, 0.5 * r))
}

/// The chain's DE is the formula's, bit for bit, where the formula's is at least
/// |p| − bound (elsewhere the chain's is |p| − bound): in f32 and f64, one lane and 16.
#[test]
fn a_chain_of_a_formulas_steps_has_its_bits() {
    for (formula, chain) in formulas_and_chains() {
        assert_eq!(
            chain.bounding_radius(),
            formula.bounding_radius(),
            "{}",
            formula.tag()
        );
        let chain_fractal = Fractal::Hybrid(chain.clone());
        let tag = formula.tag();
        let mut checked = 0;
        for p in points(formula.bounding_radius()) {
            let want = formula.de_at(p);
            let got = chain_fractal.de_at(p);
            let bound = chain.settings.bound;
            assert_eq!(
                got.to_bits(),
                floored(p, want, bound).to_bits(),
                "{tag} at {p}: {got} vs {want}"
            );
            let q = V3::<f64>::new(p.x as f64, p.y as f64, p.z as f64);
            let (want, got) = (formula.de(q, &mut ()), chain_fractal.de(q, &mut ()));
            let outside = q.dot(q) > (bound * bound) as f64;
            let want = if outside && want <= 0.0 {
                q.length() - bound as f64
            } else {
                want
            };
            assert_eq!(got.to_bits(), want.to_bits(), "{tag} f64 at {p}");
            checked += usize::from(!outside);
        }
        assert!(
            checked > 1000,
            "{tag}: only {checked} points within the bound"
        );
        // Sixteen lanes at once.
        let ps: Vec<Vec3> = points(formula.bounding_radius()).take(16).collect();
        let p = V3::new(
            Pack::<16>::from_lanes(|k| ps[k].x),
            Pack::<16>::from_lanes(|k| ps[k].y),
            Pack::<16>::from_lanes(|k| ps[k].z),
        );
        let (want, got) = (formula.de(p, &mut ()), chain_fractal.de(p, &mut ()));
        for (k, &q) in ps.iter().enumerate() {
            let want = floored(q, want.0[k], chain.settings.bound);
            assert_eq!(got.0[k].to_bits(), want.to_bits(), "{tag} lane {k}");
        }
    }
}

/// A random chain: one of a few families of sound shapes with random parameters, or a
/// random sequence of library steps ending in an addition.
fn random_chain(seed: u32) -> Hybrid {
    let h = |k: u32| Hash::new(seed, k).unit(0);
    let pick = |k: u32, lo: f32, hi: f32| lo + (hi - lo) * h(k);
    let with = |step: Step, first: u32, last: u32| ChainStep {
        first,
        last,
        ..ChainStep::new(step)
    };
    let bulb = || {
        Step::BulbPower(BulbPower {
            power: pick(1, 2.0, 9.0).round(),
            ..Default::default()
        })
    };
    let fold_box = || {
        vec![
            Step::BoxFold(BoxFold::default()),
            Step::SphereFold(SphereFold {
                min_radius: pick(2, 0.2, 0.6),
                ..Default::default()
            }),
            Step::Scale(Scale {
                scale: pick(3, -2.5, -1.8),
                point: [0.0; 3],
            }),
            Step::AddPoint(AddPoint {}),
        ]
    };
    let (settings, steps) = match seed % 4 {
        // Bulb first, then box.
        0 => {
            let switch = 1 + (h(4) * 3.0) as u32;
            let mut steps = vec![
                with(bulb(), 1, switch),
                with(Step::AddPoint(AddPoint {}), 1, switch),
            ];
            steps.extend(fold_box().into_iter().map(|s| with(s, switch + 1, 0)));
            // The box's steps run last, so the estimate is linear.
            (
                HybridSettings {
                    iterations: 12,
                    escape_radius: 100.0,
                    de_shift: 2.0,
                    bound: 3.0,
                    ..Default::default()
                },
                steps,
            )
        }
        // A box with a rotation, the sphere fold twice in the first iteration.
        1 => {
            let mut steps: Vec<ChainStep> = fold_box().into_iter().map(once).collect();
            steps.insert(
                2,
                once(Step::Rotate(Rotate {
                    angles_deg: [pick(5, -15.0, 15.0), pick(6, -15.0, 15.0), 0.0],
                })),
            );
            steps[1] = ChainStep {
                repeat: 2,
                last: 1,
                ..steps[1].clone()
            };
            steps.insert(
                2,
                ChainStep {
                    repeat: 1,
                    first: 2,
                    last: 0,
                    ..steps[1].clone()
                },
            );
            (
                HybridSettings {
                    iterations: 12,
                    escape_radius: 100.0,
                    de: 1,
                    de_shift: 4.0,
                    bound: 6.0,
                    ..Default::default()
                },
                steps,
            )
        }
        // A quaternion Julia set with a rotation in every iteration, on a turned slice.
        2 => {
            let c = [
                pick(7, -0.4, 0.0),
                pick(8, 0.3, 0.7),
                pick(9, 0.0, 0.3),
                0.1,
            ];
            let steps = vec![
                Step::QuatSquare(QuatSquare {}),
                Step::Rotate(Rotate {
                    angles_deg: [0.0, 0.0, pick(10, -40.0, 40.0)],
                }),
                Step::AddC(AddC { c }),
            ];
            let slice = [pick(11, -30.0, 30.0), 10.0, 0.0];
            let settings = HybridSettings {
                escape_radius: 4.0,
                bound: 2.2,
                slice_rotation_deg: slice,
                ..Default::default()
            };
            (settings, steps.into_iter().map(once).collect())
        }
        // A bulb turned before its power in every iteration, twice in the first.
        _ => {
            let angles_deg = [
                pick(12, -45.0, 45.0),
                pick(13, -45.0, 45.0),
                pick(14, -45.0, 45.0),
            ];
            let steps = vec![
                ChainStep {
                    repeat: 2,
                    last: 1,
                    ..once(Step::Rotate(Rotate { angles_deg }))
                },
                ChainStep {
                    first: 2,
                    ..once(Step::Rotate(Rotate { angles_deg }))
                },
                once(bulb()),
                once(Step::AddPoint(AddPoint {})),
            ];
            (
                HybridSettings {
                    iterations: 10,
                    escape_radius: 4.0,
                    bound: 2.5,
                    ..Default::default()
                },
                steps,
            )
        }
    };
    Hybrid::new(settings, steps).unwrap()
}

#[test]
fn random_chains_pass_the_property_tests() {
    for seed in 0..8 {
        let f = Fractal::Hybrid(random_chain(seed));
        check_finite(&f);
        check_positive_outside(&f);
        check_lower_bound(&f, 40);
    }
}

/// Random chains give the same bits in 16 lanes as one at a time, and their inside test
/// agrees.
#[test]
fn random_chains_agree_across_lane_widths() {
    for seed in 0..8 {
        let f = Fractal::Hybrid(random_chain(seed));
        let ps: Vec<Vec3> = cube_points(seed, 16, 2.0).collect();
        let p = V3::new(
            Pack::<16>::from_lanes(|k| ps[k].x),
            Pack::<16>::from_lanes(|k| ps[k].y),
            Pack::<16>::from_lanes(|k| ps[k].z),
        );
        let (d, inside) = (f.de(p, &mut ()), f.inside(p));
        for (k, &q) in ps.iter().enumerate() {
            assert_eq!(d.0[k].to_bits(), f.de_at(q).to_bits(), "seed {seed} at {q}");
            assert_eq!(
                inside.lane(k),
                f.inside(V3::<f32>::splat(q)),
                "seed {seed} inside at {q}"
            );
        }
    }
}

#[test]
fn an_addition_after_a_power_is_taken_in_and_elsewhere_stays_a_step() {
    let add = || once(Step::AddPoint(AddPoint {}));
    let bulb = || once(Step::BulbPower(BulbPower::default()));
    let fused = Hybrid::new(HybridSettings::default(), vec![bulb(), add()]).unwrap();
    assert_eq!(fused.ops.len(), 1);
    assert_eq!(fused.ops[0].addition, Addition::Point);
    // A fold cannot take it; nor can a power in other iterations, or repeated.
    let fold = once(Step::BoxFold(BoxFold::default()));
    for steps in [
        vec![fold, add()],
        vec![bulb(), ChainStep { first: 2, ..add() }],
        vec![
            ChainStep {
                repeat: 2,
                ..bulb()
            },
            add(),
        ],
    ] {
        let ops = Hybrid::new(HybridSettings::default(), steps).unwrap().ops;
        assert!(
            ops.iter()
                .all(|op| op.addition == Addition::Nothing || op.step.is_addition())
        );
    }
    // Taken in or not, it is the same map (to rounding).
    let apart = Hybrid::new(
        HybridSettings::default(),
        vec![bulb(), once(Step::Translate(Translate::default())), add()],
    )
    .unwrap();
    for p in cube_points(3, 200, 1.2) {
        let (a, b) = (
            Fractal::Hybrid(fused.clone()).de_at(p),
            Fractal::Hybrid(apart.clone()).de_at(p),
        );
        assert!((a - b).abs() <= 1e-4 * (1.0 + a.abs()), "{p}: {a} vs {b}");
    }
}

#[test]
fn first_last_and_repeat_choose_the_iterations_a_step_runs_in() {
    // z ← z + t in iterations 2 and 3 only, twice each: after 4 iterations, 4t.
    let t = [0.25, 0.0, 0.0];
    let step = ChainStep {
        repeat: 2,
        first: 2,
        last: 3,
        ..once(Step::Translate(Translate { offset: t }))
    };
    let h = Hybrid::new(
        HybridSettings {
            iterations: 4,
            escape_radius: 100.0,
            de_shift: 0.0,
            bound: 10.0,
            ..Default::default()
        },
        vec![step],
    )
    .unwrap();
    let (r2, dr, _) = h.run::<f32, ()>(V3::splat(Vec3::ZERO), &mut ());
    assert_eq!((r2, dr), (1.0, 1.0));
    // Linear DE of that orbit: |z| / dr with no shift, floored at |p| − bound.
    assert_eq!(Fractal::Hybrid(h).de_at(Vec3::ZERO), 1.0);
}

#[test]
fn the_estimate_follows_the_chain() {
    let of = |steps: Vec<Step>| hybrid(HybridSettings::default(), steps);
    let bulb = of(vec![
        Step::BulbPower(BulbPower::default()),
        Step::AddPoint(AddPoint {}),
    ]);
    assert!(bulb.log && !bulb.squared);
    let julia = of(vec![
        Step::QuatSquare(QuatSquare {}),
        Step::AddC(AddC::default()),
    ]);
    assert!(julia.log && julia.squared && julia.four_d);
    let folds = of(vec![
        Step::BoxFold(BoxFold::default()),
        Step::Scale(Scale::default()),
        Step::AddPoint(AddPoint {}),
    ]);
    assert!(!folds.log && !folds.four_d);
    let forced = Hybrid::new(
        HybridSettings {
            de: 2,
            ..Default::default()
        },
        folds.steps().to_vec(),
    )
    .unwrap();
    assert!(forced.log && !forced.squared);
}

#[test]
fn bad_chains_are_refused_with_the_step_named() {
    let step = || once(Step::Abs(Abs {}));
    let cases = [
        (vec![], "step: a hybrid needs at least one step"),
        (vec![step(); MAX_STEPS + 1], "step[32]: at most 32 steps"),
        (
            vec![
                step(),
                ChainStep {
                    repeat: 0,
                    ..step()
                },
            ],
            "step[1].repeat: must be between 1 and 16, got 0",
        ),
        (
            vec![ChainStep { first: 0, ..step() }],
            "step[0].first: iterations count from 1, got 0",
        ),
        (
            vec![ChainStep {
                first: 3,
                last: 2,
                ..step()
            }],
            "step[0].last: must be 0 (to the end) or at least first (3), got 2",
        ),
    ];
    for (steps, want) in cases {
        assert_eq!(
            Hybrid::new(HybridSettings::default(), steps).unwrap_err(),
            want
        );
    }
}

#[test]
fn every_step_is_listed_with_documented_parameters() {
    let mut tags: Vec<_> = STEPS.iter().map(|s| s.tag).collect();
    for info in STEPS {
        let step = Step::from_tag(info.tag).expect("listed tag resolves");
        assert_eq!(step.tag(), info.tag);
        assert!(!info.summary.is_empty());
        for p in info.params {
            assert!(
                !p.summary().is_empty(),
                "{}.{} has no doc",
                info.tag,
                p.name
            );
            let mut s = step.clone();
            s.set(p.name, &step.get(p.name).unwrap()).unwrap();
            assert_eq!(s, step);
        }
    }
    tags.sort();
    tags.dedup();
    assert_eq!(tags.len(), STEPS.len());
}

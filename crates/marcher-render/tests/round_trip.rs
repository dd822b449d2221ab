//! Any valid scene re-renders from its own PNG: random scenes (every formula, random
//! parameters within their ranges, combinations whose members have parameters named like
//! their placement) are rendered small, written as PNGs with the scene embedded, read back
//! and rendered again, to the same bytes.

use marcher_core::fractal::combine::{Combination, Member, Operation, Transform};
use marcher_core::params::{ParamKind, ParamValue};
use marcher_core::{FORMULAS, Fractal, Scene};
use marcher_render::RenderOptions;

/// A small deterministic generator (xorshift64*), so a failure names its case.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [lo, hi].
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A formula of the catalogue with every parameter drawn in its range (iterations kept
/// small so the test stays quick), or `None` for a formula of the plane where `solid`.
fn random_formula(rng: &mut Rng, solid: bool) -> Fractal {
    loop {
        let info = &FORMULAS[rng.below(FORMULAS.len())];
        let mut f = Fractal::from_tag(info.tag).unwrap();
        if solid && f.plane().is_some() {
            continue;
        }
        for p in f.params() {
            let (lo, hi) = (p.min, p.max.min(p.min + 8.0));
            let value = match p.kind {
                ParamKind::Float => ParamValue::Float(rng.range(lo, hi) as f32 as f64),
                ParamKind::Int => {
                    let hi = if p.name.contains("iteration") {
                        lo.max(1.0) + 6.0
                    } else {
                        hi
                    };
                    ParamValue::Int(rng.range(lo, hi.min(p.max)).floor() as i64)
                }
                ParamKind::Bool => ParamValue::Bool(rng.below(2) == 1),
                ParamKind::Vector(n) => {
                    ParamValue::Vector((0..n).map(|_| rng.range(lo, hi) as f32 as f64).collect())
                }
            };
            f.set(p.name, &value)
                .unwrap_or_else(|e| panic!("{}.{}: {e}", info.tag, p.name));
        }
        return f;
    }
}

fn random_scene(rng: &mut Rng) -> Scene {
    let mut scene = Scene::default();
    scene.image.width = 12;
    scene.image.height = 9;
    scene.image.samples = 1 + rng.below(2) as u32;
    scene.fractal = if rng.below(2) == 0 {
        random_formula(rng, false)
    } else {
        let op = [Operation::Union, Operation::Intersection][rng.below(2)];
        let members = (0..1 + rng.below(3))
            .map(|_| {
                let t = Transform {
                    offset: [0, 1, 2].map(|_| rng.range(-1.0, 1.0) as f32),
                    rotation_deg: [0, 1, 2].map(|_| rng.range(-90.0, 90.0) as f32),
                    scale: rng.range(0.3, 2.0) as f32,
                };
                Member::new(random_formula(rng, true), t)
            })
            .collect();
        Fractal::Combine(Combination::new(op, members).unwrap())
    };
    scene
}

fn png_of(scene: &Scene) -> Vec<u8> {
    let film = marcher_render::render(
        scene,
        &RenderOptions {
            threads: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    let toml = marcher_scene::to_toml_string(scene);
    marcher_render::png_bytes(&film, scene.output.transfer(), 8, Some(&toml)).unwrap()
}

#[test]
fn random_valid_scenes_re_render_from_their_png_to_the_same_bytes() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut with_formula_scale = 0;
    for case in 0..24 {
        let scene = random_scene(&mut rng);
        marcher_scene::validate(&scene).unwrap_or_else(|v| panic!("case {case}: {v:?}"));
        let first = png_of(&scene);
        let toml = marcher_scene::embedded_scene(&first)
            .unwrap()
            .expect("a scene chunk");
        let again = marcher_scene::from_toml_str(&toml, "embedded")
            .unwrap_or_else(|e| panic!("case {case}: {e}\n{toml}"));
        assert!(
            again == scene,
            "case {case}: the scene read back differs\n{toml}"
        );
        assert!(
            png_of(&again) == first,
            "case {case}: the pixels differ\n{toml}"
        );
        if let Fractal::Combine(c) = &scene.fractal {
            with_formula_scale += c
                .members()
                .iter()
                .filter(|m| m.fractal().params().iter().any(|p| p.name == "scale"))
                .count();
        }
    }
    assert!(
        with_formula_scale > 0,
        "no member had a parameter named `scale`"
    );
}

/// A Sierpinski member's own scale and its placement's scale are two fields, and files
/// written before the placement table still read where no parameter shares the name.
#[test]
fn a_members_formula_scale_and_placement_scale_are_both_read() {
    let src = "[fractal]\ntype = \"union\"\n\n[[fractal.member]]\ntype = \"sierpinski\"\nscale = 2.5\nplacement = { scale = 0.5, offset = [1, 0, 0] }\n\n[[fractal.member]]\ntype = \"sphere\"\nscale = 2\noffset = [0, 1, 0]\n";
    let scene = marcher_scene::from_toml_str(src, "m.toml").unwrap();
    let Fractal::Combine(c) = &scene.fractal else {
        panic!("not a combination")
    };
    let m = c.members();
    assert_eq!(m[0].fractal().get("scale"), Some(ParamValue::Float(2.5)));
    assert_eq!(m[0].transform().scale, 0.5);
    assert_eq!(m[0].transform().offset, [1.0, 0.0, 0.0]);
    assert_eq!(m[1].transform().scale, 2.0);
    assert_eq!(m[1].transform().offset, [0.0, 1.0, 0.0]);
    let twice = "[fractal]\ntype = \"union\"\n[[fractal.member]]\ntype = \"sphere\"\noffset = [0, 1, 0]\nplacement = { offset = [1, 0, 0] }\n";
    let e = marcher_scene::from_toml_str(twice, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("fractal.member[0].offset: given twice"), "{e}");
}

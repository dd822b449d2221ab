//! The shader of a scene: the prelude, every formula's WGSL twin, the code generated for
//! the scene's fractal (its members and placements, for a combination) and the pixel
//! kernel, in one WGSL module; and the parameter buffer that the generated code reads.
//!
//! The generated code depends only on the fractal's *shape* (which formulas, how
//! combined), never on a parameter's value: values reach the shader through the
//! parameter buffer, so a changed slider reuses the compiled pipeline (`pipeline.rs`
//! caches them by source).
//!
//! # The contract of a twin
//!
//! `marcher-core/src/fractal/<tag>.wgsl`, beside the formula's Rust file, defines
//!
//! - `struct <Type>`, the formula prepared for evaluation (`<Type>` the Rust type's name);
//! - `fn <tag>_load(b: u32) -> <Type>`, which reads the formula's parameters from its base
//!   `b` in the parameter buffer at the generated offsets `<TAG>_<PARAM>` (and `<TAG>_END`,
//!   the first float after them) and prepares what the Rust prepares;
//! - `fn <tag>_de(p: vec3f, f: <Type>) -> f32`, the distance estimate, calling
//!   `orbit_visit` where the Rust visits the orbit;
//! - for formulas of the complex plane instead of `_de`:
//!   `fn <tag>_plane(x: f32, y: f32, pixel_size: f32, f: <Type>) -> vec4f`, the linear
//!   colour and 1 in w where the point lies in the set.
//!
//! It may use everything in `wgsl/prelude.wgsl` and `wgsl/math.wgsl`, and what [`needs`] names for it (another
//! formula's twin where the Rust builds on that formula).

use marcher_core::fractal::combine::Operation;
use marcher_core::fractal::{FORMULAS, Fractal};
use marcher_core::params::{ParamInfo, ParamKind, ParamValue};
use std::fmt::Write as _;

/// The prelude every twin may use, and its part of `lane/math.rs`'s functions.
pub(crate) const PRELUDE: &str = include_str!("wgsl/prelude.wgsl");
const MATH: &str = include_str!("wgsl/math.wgsl");

macro_rules! twins {
    ($($tag:literal),* $(,)?) => {
        /// Every formula's WGSL twin, by scene-file tag.
        pub(crate) const TWINS: &[(&str, &str)] = &[
            $( ($tag, include_str!(concat!("../../marcher-core/src/fractal/", $tag, ".wgsl"))), )*
        ];
    };
}

twins!(
    "quat_julia",
    "sphere",
    "mandelbrot2d",
    "julia2d",
    "sierpinski",
    "kifs",
    "spheres",
    "mandelbulb",
    "mandelbox",
    "quat_mandelbrot",
    "quat_cubic_julia",
    "hypercomplex_julia",
    "hybrid",
);

/// What a twin builds on besides the prelude, as its Rust file does: other formulas' twins
/// (included with their offsets) and `plane.wgsl`, the twin of `plane.rs`.
fn needs(tag: &str) -> &'static [&'static str] {
    match tag {
        "sierpinski" => &["kifs"],
        "julia2d" | "mandelbrot2d" => &["plane"],
        _ => &[],
    }
}

/// The twin of `plane.rs`, which the formulas of the complex plane share.
const PLANE: &str = include_str!("../../marcher-core/src/fractal/plane.wgsl");

/// The twin of the formula with scene-file tag `tag`.
pub(crate) fn twin(tag: &str) -> Option<&'static str> {
    TWINS.iter().find(|(t, _)| *t == tag).map(|(_, s)| *s)
}

/// The Rust type's name of a formula: its tag in upper camel case (`quat_julia` →
/// `QuatJulia`, `julia2d` → `Julia2d`).
pub(crate) fn type_name(tag: &str) -> String {
    tag.split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

/// How many floats a parameter takes in the buffer.
fn width(p: &ParamInfo) -> usize {
    match p.kind {
        ParamKind::Vector(n) => n,
        ParamKind::Float | ParamKind::Int | ParamKind::Bool => 1,
    }
}

/// The offset constants of one formula's parameters: `<TAG>_<PARAM>` and `<TAG>_END`.
fn offsets(tag: &str, params: &[ParamInfo], out: &mut String) {
    let mut at = 0;
    let upper = tag.to_ascii_uppercase();
    for p in params {
        let _ = writeln!(
            out,
            "const {upper}_{}: u32 = {at}u;",
            p.name.to_ascii_uppercase()
        );
        at += width(p);
    }
    let _ = writeln!(out, "const {upper}_END: u32 = {at}u;");
}

/// Appends the parameters of `fractal` (not a combination) to `out` in the registry's
/// order, flattened as the offsets count them; then, for a hybrid, its chain.
pub(crate) fn pack(fractal: &Fractal, out: &mut Vec<f32>) {
    for p in fractal.params() {
        match fractal.get(p.name) {
            Some(ParamValue::Float(v)) => out.push(v as f32),
            Some(ParamValue::Int(v)) => out.push(v as f32),
            Some(ParamValue::Bool(v)) => out.push(if v { 1.0 } else { 0.0 }),
            Some(ParamValue::Vector(v)) => out.extend(v.iter().map(|&x| x as f32)),
            None => out.extend(std::iter::repeat_n(0.0, width(p))),
        }
    }
    if let Fractal::Hybrid(h) = fractal {
        crate::hybrid::pack_chain(h, out);
    }
}

/// The generated part of a scene's shader and the parameter buffer it reads.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SceneCode {
    /// `scene_load()` (called once per invocation) and `fractal_de(p)`, or for a formula
    /// of the complex plane `fractal_plane(x, y, pixel_size)`.
    pub wgsl: String,
    pub params: Vec<f32>,
    /// The formulas it uses, by tag: the twins the module needs.
    pub tags: Vec<&'static str>,
}

/// What the generated code is building: the module text and the buffer.
struct Gen {
    decls: String,
    load: String,
    funcs: String,
    params: Vec<f32>,
    next: usize,
    tags: Vec<&'static str>,
}

impl Gen {
    /// Code for `fractal`: the name of a WGSL function `fn(p: vec3f) -> f32` that gives
    /// its distance estimate.
    fn node(&mut self, fractal: &Fractal) -> String {
        let id = self.next;
        self.next += 1;
        let name = format!("node{id}_de");
        match fractal {
            Fractal::Combine(c) => {
                let mut body = String::new();
                for (i, m) in c.members().iter().enumerate() {
                    let member = self.node(m.fractal());
                    let t = m.transform();
                    let b = self.params.len();
                    self.params.extend(t.offset);
                    let rotation = marcher_core::rotation::Rotation::from_euler_deg(t.rotation_deg)
                        .map(|r| r.inverse());
                    match rotation {
                        Some(r) => self.params.extend(r.0.iter().flatten()),
                        None => self
                            .params
                            .extend([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
                    }
                    self.params.extend([1.0 / t.scale, t.scale]);
                    let rotated = rotation.is_some();
                    let _ = writeln!(
                        body,
                        "    let d{i} = place_de_{member}(p, {b}u, {rotated});"
                    );
                    let _ = writeln!(
                        self.funcs,
                        "fn place_de_{member}(p: vec3f, b: u32, rotated: bool) -> f32 {{\n    \
                         return pf(b + 13u) * {member}(to_object(p, b, rotated));\n}}"
                    );
                    let _ = match (i, c.operation()) {
                        (0, _) => writeln!(body, "    var acc = d0;"),
                        (_, Operation::Union) => writeln!(body, "    acc = min(acc, d{i});"),
                        (_, Operation::Intersection) => writeln!(body, "    acc = max(acc, d{i});"),
                        (_, Operation::Difference) => writeln!(body, "    acc = max(acc, -d{i});"),
                    };
                }
                let _ = writeln!(
                    self.funcs,
                    "fn {name}(p: vec3f) -> f32 {{\n{body}    return acc;\n}}"
                );
            }
            f => {
                let tag = f.tag();
                if !self.tags.contains(&tag) {
                    self.tags.push(tag);
                }
                let ty = type_name(tag);
                let b = self.params.len();
                pack(f, &mut self.params);
                let _ = writeln!(self.decls, "var<private> f{id}: {ty};");
                let _ = writeln!(self.load, "    f{id} = {tag}_load({b}u);");
                let _ = writeln!(
                    self.funcs,
                    "fn {name}(p: vec3f) -> f32 {{\n    return {tag}_de(p, f{id});\n}}"
                );
            }
        }
        name
    }
}

/// The placement of combination members, `combine.rs`'s `to_object`: from the member's
/// base `b`, offset (3), object-from-world rows (9), 1/scale and scale.
const PLACEMENT: &str = "
fn to_object(p: vec3f, b: u32, rotated: bool) -> vec3f {
    var q = p - pv3(b);
    if rotated {
        let r0 = pv3(b + 3u);
        let r1 = pv3(b + 6u);
        let r2 = pv3(b + 9u);
        q = vec3f(
            fma(r0.x, q.x, fma(r0.y, q.y, r0.z * q.z)),
            fma(r1.x, q.x, fma(r1.y, q.y, r1.z * q.z)),
            fma(r2.x, q.x, fma(r2.y, q.y, r2.z * q.z)),
        );
    }
    return q * pf(b + 12u);
}
";

/// The generated code and parameters of `fractal`.
pub(crate) fn scene_code(fractal: &Fractal) -> SceneCode {
    let mut g = Gen {
        decls: String::new(),
        load: String::new(),
        funcs: String::new(),
        params: Vec::new(),
        next: 0,
        tags: Vec::new(),
    };
    if fractal.plane().is_some() {
        let tag = fractal.tag();
        pack(fractal, &mut g.params);
        let ty = type_name(tag);
        let wgsl = format!(
            "var<private> f0: {ty};\nfn scene_load() {{\n    f0 = {tag}_load(0u);\n}}\n\
             fn fractal_plane(x: f32, y: f32, pixel_size: f32) -> vec4f {{\n    \
             return {tag}_plane(x, y, pixel_size, f0);\n}}\n\
             fn fractal_de(p: vec3f) -> f32 {{\n    return 1.0;\n}}\n"
        );
        return SceneCode {
            wgsl,
            params: g.params,
            tags: vec![tag],
        };
    }
    let root = g.node(fractal);
    let wgsl = format!(
        "{}{PLACEMENT}\nfn scene_load() {{\n{}}}\n{}fn fractal_de(p: vec3f) -> f32 {{\n    return {root}(p);\n}}\n\
         fn fractal_plane(x: f32, y: f32, pixel_size: f32) -> vec4f {{\n    return vec4f(0.0);\n}}\n",
        g.decls, g.load, g.funcs
    );
    if g.params.is_empty() {
        // A storage buffer may not be empty.
        g.params.push(0.0);
    }
    SceneCode {
        wgsl,
        params: g.params,
        tags: g.tags,
    }
}

/// `sample.rs`'s Sobol direction numbers as the path tracer's `SOBOL`, 32 a dimension.
fn sobol(out: &mut String) {
    use std::fmt::Write;
    out.push_str("const SOBOL = array<u32, 128>(");
    for d in marcher_core::sample::SOBOL.iter().flatten() {
        let _ = write!(out, "{d}u, ");
    }
    out.push_str(");\n");
}

/// The whole module for `code`: the prelude, the offsets and twins of the formulas it
/// uses, the generated code and `kernel`.
pub(crate) fn module(code: &SceneCode, kernel: &str) -> String {
    let mut out = String::with_capacity(64 * 1024);
    out.push_str(PRELUDE);
    out.push('\n');
    out.push_str(MATH);
    out.push('\n');
    let wanted =
        |tag: &str| code.tags.contains(&tag) || code.tags.iter().any(|t| needs(t).contains(&tag));
    if wanted("plane") {
        out.push_str(PLANE);
        out.push('\n');
    }
    for info in FORMULAS {
        if !wanted(info.tag) {
            continue;
        }
        if let Some(src) = twin(info.tag) {
            offsets(info.tag, info.params, &mut out);
            out.push_str(src);
            out.push('\n');
        }
    }
    out.push_str(&code.wgsl);
    out.push('\n');
    sobol(&mut out);
    out.push_str(kernel);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_formula_has_its_twin() {
        for info in FORMULAS {
            if Operation::from_tag(info.tag).is_some() {
                continue; // combinations are generated, not written
            }
            assert!(twin(info.tag).is_some(), "`{}` has no WGSL twin", info.tag);
        }
    }

    /// The prelude and every twin, with the generated code of every shipped formula's
    /// preset, form a valid WGSL module (naga's front end and validator, as wgpu runs them).
    #[test]
    fn every_twin_validates() {
        for info in FORMULAS {
            let fractal = Fractal::from_tag(info.tag).expect("a registered tag");
            let code = scene_code(&fractal);
            let src = module(&code, crate::KERNEL);
            let parsed = naga::front::wgsl::parse_str(&src)
                .unwrap_or_else(|e| panic!("`{}`: {}", info.tag, e.emit_to_string(&src)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty(),
            )
            .validate(&parsed)
            .unwrap_or_else(|e| panic!("`{}`: {}", info.tag, e.emit_to_string(&src)));
        }
    }

    #[test]
    fn type_names_are_the_rust_types() {
        assert_eq!(type_name("quat_julia"), "QuatJulia");
        assert_eq!(type_name("julia2d"), "Julia2d");
        assert_eq!(type_name("hypercomplex_julia"), "HypercomplexJulia");
    }
}

//! The formulas and their registry.
//!
//! Adding a fractal is one new file in this folder (its params via
//! [`formula_params!`](crate::formula_params), its [`Formula`] impl) plus one line in the
//! [`registry!`] call below. The registry generates the [`Fractal`] enum (closed-set
//! dispatch by `match`, no vtables), the scene-file tag (= the file name), the list behind
//! `marcher list`, and the tests that run over every formula.

use crate::lane::{Mask, Real, V3};
use crate::params::{ParamError, ParamInfo, ParamValue, Params};
use crate::quat::Quat;

/// Whether a formula's distance estimate is the true distance or only a lower bound on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeKind {
    /// The exact Euclidean distance to the surface.
    Exact,
    /// A lower bound on the distance: safe for sphere tracing, never larger than the truth.
    LowerBound,
}

/// Receives the orbit of a point while a formula iterates (for orbit-trap colouring).
/// `()` ignores the orbit and costs nothing.
pub trait Orbit<T: Real>: Sized {
    /// Called after each iteration with the new orbit point; `active` marks lanes whose
    /// orbit has not escaped yet.
    fn visit(&mut self, z: Quat<T>, active: T::Mask);

    /// The distance estimate of a combination's member at `p`, reporting to this receiver.
    /// By default in a function of its own, which ends the recursion of a combination's
    /// inlined evaluation; the engine's entry points (`packet`) give a receiver that
    /// evaluates the member at the entry point again instead, so that it runs in the entry
    /// point's instructions (evaluated in a plain function, every vector intrinsic of a
    /// member would be a call).
    #[inline(always)]
    fn member_de(&mut self, f: &Fractal, p: V3<T>) -> T {
        combine::de_out_of_line(f, p, self)
    }
}

impl<T: Real> Orbit<T> for () {
    #[inline(always)]
    fn visit(&mut self, _: Quat<T>, _: T::Mask) {}
}

/// What every formula provides. Written once over the lane type `T`.
pub trait Formula: Params + Default + Clone {
    /// One line for `marcher list`.
    const SUMMARY: &'static str;
    /// Exact distance or lower bound.
    const DE_KIND: DeKind;
    /// The distance estimate at `p`; negative or below the hit epsilon inside.
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T;
    /// The inside/outside test (for marching without a distance estimate).
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask;
    /// Radius of a sphere about the origin that contains the whole surface.
    fn bounding_radius(&self) -> f32;
    /// For formulas of the complex plane: the part of the plane the image shows. Such
    /// formulas are drawn on the plane instead of being marched.
    fn plane(&self) -> Option<PlaneView> {
        None
    }
    /// For formulas of the complex plane: the linear colour at plane point (`x`, `y`) for
    /// pixels `pixel_size` wide, and whether the point lies in the set. Called only when
    /// [`Formula::plane`] is `Some`.
    fn plane_color(&self, _x: f64, _y: f64, _pixel_size: f64) -> (glam::Vec3, bool) {
        (glam::Vec3::ZERO, false)
    }
}

/// The part of the complex plane an image shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneView {
    /// The point at the image centre, [re, im].
    pub center: [f32; 2],
    /// The view's width on the plane.
    pub width: f32,
}

/// Registry entry of one formula, for listings and generic tests.
#[derive(Clone, Copy, Debug)]
pub struct FormulaInfo {
    /// The scene-file tag (`type = "…"`), equal to the formula's file name.
    pub tag: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Exact distance or lower bound.
    pub de_kind: DeKind,
    /// The parameters with their ranges and docs.
    pub params: &'static [ParamInfo],
}

macro_rules! registry {
    ($($module:ident :: $ty:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// One fractal with its parameters: closed-set dispatch over every formula, plus
        /// combinations of fractals.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Fractal {
            $(
                #[doc = concat!("`", stringify!($module), "`")]
                $ty($module::$ty),
            )*
            /// `union`, `intersection` or `difference` of placed members.
            Combine(combine::Combination),
            /// `hybrid`: a chain of steps from the step library.
            Hybrid(hybrid::Hybrid),
        }

        /// Every registered formula in registry order, then the hybrid and the combinations.
        pub const FORMULAS: &[FormulaInfo] = &[
            $( FormulaInfo {
                tag: stringify!($module),
                summary: <$module::$ty as Formula>::SUMMARY,
                de_kind: <$module::$ty as Formula>::DE_KIND,
                params: <$module::$ty as Params>::PARAMS,
            }, )*
            FormulaInfo { tag: "hybrid", summary: HYBRID_SUMMARY, de_kind: DeKind::LowerBound, params: <hybrid::HybridSettings as Params>::PARAMS },
            FormulaInfo { tag: combine::Operation::ALL[0].1, summary: combine::Operation::ALL[0].2, de_kind: DeKind::LowerBound, params: &[] },
            FormulaInfo { tag: combine::Operation::ALL[1].1, summary: combine::Operation::ALL[1].2, de_kind: DeKind::LowerBound, params: &[] },
            FormulaInfo { tag: combine::Operation::ALL[2].1, summary: combine::Operation::ALL[2].2, de_kind: DeKind::LowerBound, params: &[] },
        ];

        impl Fractal {
            /// The formula with this scene-file tag, with its default (preset) parameters.
            pub fn from_tag(tag: &str) -> Option<Self> {
                match tag {
                    $( stringify!($module) => Some(Fractal::$ty(Default::default())), )*
                    "hybrid" => Some(Fractal::Hybrid(Default::default())),
                    _ => combine::Operation::from_tag(tag)
                        .map(|op| Fractal::Combine(combine::Combination::preset(op))),
                }
            }
            /// The scene-file tag.
            pub fn tag(&self) -> &'static str {
                match self {
                    $( Fractal::$ty(_) => stringify!($module), )*
                    Fractal::Combine(c) => c.operation().tag(),
                    Fractal::Hybrid(_) => "hybrid",
                }
            }
            /// The parameter descriptions.
            pub fn params(&self) -> &'static [ParamInfo] {
                match self {
                    $( Fractal::$ty(_) => <$module::$ty as Params>::PARAMS, )*
                    Fractal::Combine(_) => &[],
                    Fractal::Hybrid(h) => h.params(),
                }
            }
            /// The value of a parameter.
            pub fn get(&self, name: &str) -> Option<ParamValue> {
                match self {
                    $( Fractal::$ty(f) => f.get(name), )*
                    Fractal::Combine(_) => None,
                    Fractal::Hybrid(h) => h.get(name),
                }
            }
            /// Sets a parameter, checking its shape and range.
            pub fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
                match self {
                    $( Fractal::$ty(f) => f.set(name, value), )*
                    Fractal::Combine(_) => {
                        let _ = value;
                        Err(ParamError::Unknown { expected: vec![] })
                    }
                    Fractal::Hybrid(h) => h.set(name, value),
                }
            }
            /// The distance estimate at `p`, reporting the orbit to `orbit`.
            // Always inlined into the one evaluation function per lane type (`packet::Lanes`),
            // so the formulas compile with its vector features; a combination is inlined too,
            // and its members go through `Real::member_de` (that entry point again, or a
            // function of its own), which breaks the recursion.
            #[inline(always)]
            pub fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
                match self {
                    $( Fractal::$ty(f) => f.de(p, orbit), )*
                    Fractal::Combine(c) => c.de(p, orbit),
                    Fractal::Hybrid(h) => h.de(p, orbit),
                }
            }
            /// The inside/outside test.
            #[inline(always)]
            pub fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
                match self {
                    $( Fractal::$ty(f) => f.inside(p), )*
                    Fractal::Combine(c) => c.inside(p),
                    Fractal::Hybrid(h) => h.inside(p),
                }
            }
            /// Radius of a sphere about the origin containing the surface.
            pub fn bounding_radius(&self) -> f32 {
                match self {
                    $( Fractal::$ty(f) => f.bounding_radius(), )*
                    Fractal::Combine(c) => c.bounding_radius(),
                    Fractal::Hybrid(h) => h.bounding_radius(),
                }
            }
            /// The view of a formula of the complex plane; `None` for 3D formulas.
            pub fn plane(&self) -> Option<PlaneView> {
                match self {
                    $( Fractal::$ty(f) => f.plane(), )*
                    Fractal::Combine(_) | Fractal::Hybrid(_) => None,
                }
            }
            /// The colour of a plane formula at (`x`, `y`), and whether it is in the set.
            #[inline]
            pub fn plane_color(&self, x: f64, y: f64, pixel_size: f64) -> (glam::Vec3, bool) {
                match self {
                    $( Fractal::$ty(f) => f.plane_color(x, y, pixel_size), )*
                    Fractal::Combine(_) | Fractal::Hybrid(_) => (glam::Vec3::ZERO, false),
                }
            }
            /// Exact distance or lower bound.
            pub fn de_kind(&self) -> DeKind {
                match self {
                    $( Fractal::$ty(_) => <$module::$ty as Formula>::DE_KIND, )*
                    Fractal::Combine(c) => c.de_kind(),
                    Fractal::Hybrid(_) => DeKind::LowerBound,
                }
            }
        }
    };
}

pub mod combine;
mod escape;
pub mod hybrid;
mod plane;
pub mod slice;

registry! {
    quat_julia::QuatJulia,
    sphere::Sphere,
    mandelbrot2d::Mandelbrot2d,
    julia2d::Julia2d,
    sierpinski::Sierpinski,
    kifs::Kifs,
    spheres::Spheres,
    mandelbulb::Mandelbulb,
    mandelbox::Mandelbox,
    quat_mandelbrot::QuatMandelbrot,
    quat_cubic_julia::QuatCubicJulia,
    hypercomplex_julia::HypercomplexJulia,
}

/// The hybrid's line in `marcher list`.
const HYBRID_SUMMARY: &str = "Hybrid: a chain of steps (folds, scalings, rotations, powers, additions) iterated, as Mandelbulber2's hybrids";

impl Default for Fractal {
    fn default() -> Self {
        Fractal::QuatJulia(Default::default())
    }
}

impl Fractal {
    /// The scalar distance estimate, ignoring the orbit.
    #[inline]
    pub fn de_at(&self, p: glam::Vec3) -> f32 {
        self.de(V3::<f32>::splat(p), &mut ())
    }

    /// The registry entry of this fractal's formula.
    pub fn info(&self) -> &'static FormulaInfo {
        let tag = self.tag();
        FORMULAS
            .iter()
            .find(|f| f.tag == tag)
            .expect("every variant is registered")
    }
}

/// `true` in every lane: the starting mask of an iteration.
#[inline(always)]
pub(crate) fn all_lanes<M: Mask>() -> M {
    M::splat(true)
}

#[cfg(feature = "serde")]
mod serde_impl {
    //! A fractal in a file is a table: `type = "<tag>"` plus its parameters by name.
    use super::Fractal;
    use super::combine::{Combination, Member, Operation, Transform};
    use super::hybrid::steps::{STEPS, Step};
    use super::hybrid::{ChainStep, Hybrid, HybridSettings};
    use crate::params::{ParamError, ParamType, ParamValue, Params};
    use serde::de::{self, MapAccess, SeqAccess, Visitor};
    use serde::ser::SerializeMap;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use std::fmt;

    impl Serialize for ParamValue {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            match self {
                ParamValue::Float(v) => s.serialize_f64(*v),
                ParamValue::Int(v) => s.serialize_i64(*v),
                ParamValue::Bool(v) => s.serialize_bool(*v),
                ParamValue::Vector(v) => v.serialize(s),
            }
        }
    }

    impl<'de> Deserialize<'de> for ParamValue {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = ParamValue;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    write!(f, "a number, a boolean or an array of numbers")
                }
                fn visit_bool<E>(self, v: bool) -> Result<ParamValue, E> {
                    Ok(ParamValue::Bool(v))
                }
                fn visit_i64<E>(self, v: i64) -> Result<ParamValue, E> {
                    Ok(ParamValue::Int(v))
                }
                fn visit_u64<E: de::Error>(self, v: u64) -> Result<ParamValue, E> {
                    i64::try_from(v)
                        .map(ParamValue::Int)
                        .map_err(|_| E::custom("integer too large"))
                }
                fn visit_f64<E>(self, v: f64) -> Result<ParamValue, E> {
                    Ok(ParamValue::Float(v))
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ParamValue, A::Error> {
                    let mut out = Vec::new();
                    while let Some(x) = seq.next_element::<f64>()? {
                        out.push(x);
                    }
                    Ok(ParamValue::Vector(out))
                }
            }
            d.deserialize_any(V)
        }
    }

    impl Serialize for Fractal {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            match self {
                Fractal::Combine(c) => {
                    let mut m = s.serialize_map(Some(2))?;
                    m.serialize_entry("type", self.tag())?;
                    m.serialize_entry(
                        "member",
                        &c.members().iter().map(MemberOut).collect::<Vec<_>>(),
                    )?;
                    m.end()
                }
                Fractal::Hybrid(h) => {
                    let mut m = s.serialize_map(None)?;
                    write_params(self, &mut m)?;
                    m.serialize_entry("step", &h.steps().iter().map(StepOut).collect::<Vec<_>>())?;
                    m.end()
                }
                _ => {
                    let mut m = s.serialize_map(None)?;
                    write_params(self, &mut m)?;
                    m.end()
                }
            }
        }
    }

    /// A hybrid's step as written: `type`, its parameters, and `repeat`, `first` and
    /// `last` where they are not the defaults.
    struct StepOut<'a>(&'a ChainStep);

    impl Serialize for StepOut<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let c = self.0;
            let mut m = s.serialize_map(None)?;
            m.serialize_entry("type", c.step.tag())?;
            for p in c.step.params() {
                m.serialize_entry(p.name, &c.step.get(p.name).expect("listed parameter"))?;
            }
            let default = ChainStep::new(c.step.clone());
            for (key, value, fallback) in [
                ("repeat", c.repeat, default.repeat),
                ("first", c.first, default.first),
                ("last", c.last, default.last),
            ] {
                if value != fallback {
                    m.serialize_entry(key, &value)?;
                }
            }
            m.end()
        }
    }

    fn write_params<M: SerializeMap>(f: &Fractal, m: &mut M) -> Result<(), M::Error> {
        m.serialize_entry("type", f.tag())?;
        for p in f.params() {
            m.serialize_entry(p.name, &f.get(p.name).expect("listed parameter"))?;
        }
        Ok(())
    }

    /// A member as written: its fractal's table, its `placement` and, for a combination,
    /// its own members.
    struct MemberOut<'a>(&'a Member);

    impl Serialize for MemberOut<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let (f, t) = (self.0.fractal(), self.0.transform());
            let mut m = s.serialize_map(None)?;
            write_params(f, &mut m)?;
            m.serialize_entry("placement", &PlacementOut(t))?;
            if let Fractal::Combine(c) = f {
                m.serialize_entry(
                    "member",
                    &c.members().iter().map(MemberOut).collect::<Vec<_>>(),
                )?;
            }
            m.end()
        }
    }

    /// A member's transform as its `placement` table.
    struct PlacementOut<'a>(&'a Transform);

    impl Serialize for PlacementOut<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut m = s.serialize_map(Some(PLACEMENT_KEYS.len()))?;
            m.serialize_entry("offset", &self.0.offset.to_value())?;
            m.serialize_entry("rotation_deg", &self.0.rotation_deg.to_value())?;
            m.serialize_entry("scale", &self.0.scale.to_value())?;
            m.end()
        }
    }

    /// The keys of a member's `placement` table, which files before it had beside the
    /// formula's parameters (and may still have where the formula has no parameter of
    /// that name).
    const PLACEMENT_KEYS: [&str; 3] = ["offset", "rotation_deg", "scale"];

    /// A fractal table as read, before it is checked: `type`, the values, the placement
    /// (of a member), the members.
    struct Table {
        tag: Option<String>,
        entries: Vec<(String, ParamValue)>,
        placement: Option<Vec<(String, ParamValue)>>,
        members: Option<Vec<Table>>,
        steps: Option<Vec<Table>>,
    }

    /// The entries of a `placement` table.
    struct PlacementIn(Vec<(String, ParamValue)>);

    impl<'de> Deserialize<'de> for PlacementIn {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = PlacementIn;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    write!(f, "a table of `offset`, `rotation_deg` and `scale`")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<PlacementIn, A::Error> {
                    let mut out = Vec::new();
                    while let Some(key) = map.next_key::<String>()? {
                        out.push((key, map.next_value()?));
                    }
                    Ok(PlacementIn(out))
                }
            }
            d.deserialize_map(V)
        }
    }

    impl<'de> Deserialize<'de> for Table {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = Table;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    write!(f, "a fractal table with `type = \"<formula>\"`")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Table, A::Error> {
                    let mut t = Table {
                        tag: None,
                        entries: Vec::new(),
                        placement: None,
                        members: None,
                        steps: None,
                    };
                    while let Some(key) = map.next_key::<String>()? {
                        match key.as_str() {
                            "type" => t.tag = Some(map.next_value()?),
                            "member" => t.members = Some(map.next_value()?),
                            "step" => t.steps = Some(map.next_value()?),
                            "placement" => t.placement = Some(map.next_value::<PlacementIn>()?.0),
                            _ => t.entries.push((key, map.next_value()?)),
                        }
                    }
                    Ok(t)
                }
            }
            d.deserialize_map(V)
        }
    }

    /// The transform of member `m` (at `at`): its `placement` table, and the placement keys
    /// written beside its parameters where its formula has no parameter of that name (the
    /// spelling before `placement`), which are taken out of its entries.
    fn placement(m: &mut Table, at: &str) -> Result<Transform, String> {
        let tag = m.tag.as_deref().unwrap_or(Fractal::default().tag());
        let formula = Fractal::from_tag(tag);
        let is_param = |key: &str| {
            formula
                .as_ref()
                .is_some_and(|f| f.params().iter().any(|p| p.name == key))
        };
        let mut given: Vec<(String, String, ParamValue)> = Vec::new();
        for (key, value) in m.placement.take().unwrap_or_default() {
            given.push((format!("{at}.placement.{key}"), key, value));
        }
        let mut rest = Vec::new();
        for (key, value) in m.entries.drain(..) {
            if PLACEMENT_KEYS.contains(&key.as_str()) && !is_param(&key) {
                if given.iter().any(|(_, k, _)| *k == key) {
                    return Err(format!("{at}.{key}: given twice, here and in `placement`"));
                }
                given.push((format!("{at}.{key}"), key, value));
            } else {
                rest.push((key, value));
            }
        }
        m.entries = rest;
        let mut transform = Transform::default();
        for (path, key, value) in given {
            let err = |e: ParamError| format!("{path}: {e}");
            match key.as_str() {
                "offset" => {
                    transform.offset = <[f32; 3]>::from_value(&value, -1e6, 1e6).map_err(err)?
                }
                "rotation_deg" => {
                    transform.rotation_deg =
                        <[f32; 3]>::from_value(&value, -1e4, 1e4).map_err(err)?
                }
                "scale" => transform.scale = f32::from_value(&value, 1e-4, 1e4).map_err(err)?,
                _ => {
                    return Err(format!(
                        "{path}: unknown field: a placement has {}",
                        PLACEMENT_KEYS.map(|k| format!("`{k}`")).join(", ")
                    ));
                }
            }
        }
        Ok(transform)
    }

    /// Most levels of combinations inside combinations.
    const MAX_DEPTH: usize = 4;

    /// Builds the fractal of `table`, found at `path` (for messages: `fractal.member[1]`).
    fn build(table: Table, path: &str, depth: usize) -> Result<Fractal, String> {
        // A member's placement was taken out of its table by `placement`.
        if table.placement.is_some() {
            return Err(format!(
                "{path}.placement: only a member of a union, intersection or difference has a placement"
            ));
        }
        let tag = table
            .tag
            .unwrap_or_else(|| Fractal::default().tag().to_owned());
        if let Some(op) = Operation::from_tag(&tag) {
            if depth >= MAX_DEPTH {
                return Err(format!(
                    "{path}.type: combinations nest at most {MAX_DEPTH} deep"
                ));
            }
            if let Some((key, _)) = table.entries.first() {
                return Err(format!(
                    "{path}.{key}: unknown field: `{tag}` has only `member` tables"
                ));
            }
            let tables = table.members.unwrap_or_default();
            if tables.len() > super::combine::MAX_MEMBERS {
                return Err(format!(
                    "{path}.member[{}]: at most {} members, and this is member {}",
                    super::combine::MAX_MEMBERS,
                    super::combine::MAX_MEMBERS,
                    super::combine::MAX_MEMBERS + 1
                ));
            }
            let mut members = Vec::new();
            for (i, mut m) in tables.into_iter().enumerate() {
                let at = format!("{path}.member[{i}]");
                let transform = placement(&mut m, &at)?;
                members.push(Member::new(build(m, &at, depth + 1)?, transform));
            }
            return Combination::new(op, members)
                .map(Fractal::Combine)
                .map_err(|e| format!("{path}: {e}"));
        }
        let mut fractal = Fractal::from_tag(&tag).ok_or_else(|| {
            let known: Vec<_> = super::FORMULAS.iter().map(|f| f.tag).collect();
            format!(
                "{path}.type: unknown formula `{tag}`, expected one of: {}",
                known.join(", ")
            )
        })?;
        if table.members.is_some() {
            return Err(format!(
                "{path}.member: only union, intersection and difference have members"
            ));
        }
        if tag == "hybrid" {
            return build_hybrid(table.entries, table.steps, path);
        }
        if table.steps.is_some() {
            return Err(format!("{path}.step: only a hybrid has steps"));
        }

        for (key, value) in &table.entries {
            fractal
                .set(key, value)
                .map_err(|e| format!("{path}.{key}: {e} (type {tag})"))?;
        }
        Ok(fractal)
    }

    /// Builds a hybrid from its settings (`entries`, over the preset's) and its step
    /// tables (without any, the preset's chain).
    fn build_hybrid(
        entries: Vec<(String, ParamValue)>,
        tables: Option<Vec<Table>>,
        path: &str,
    ) -> Result<Fractal, String> {
        let Some(tables) = tables else {
            let mut hybrid = Hybrid::default();
            for (key, value) in &entries {
                hybrid
                    .set(key, value)
                    .map_err(|e| format!("{path}.{key}: {e} (type hybrid)"))?;
            }
            return Ok(Fractal::Hybrid(hybrid));
        };
        let mut settings = HybridSettings::default();
        for (key, value) in &entries {
            settings
                .set(key, value)
                .map_err(|e| format!("{path}.{key}: {e} (type hybrid)"))?;
        }
        if tables.len() > super::hybrid::MAX_STEPS {
            return Err(format!(
                "{path}.step[{}]: at most {} steps",
                super::hybrid::MAX_STEPS,
                super::hybrid::MAX_STEPS
            ));
        }
        let mut steps = Vec::new();
        for (k, t) in tables.into_iter().enumerate() {
            let at = format!("{path}.step[{k}]");
            let nested = [
                ("member", t.members.is_some()),
                ("step", t.steps.is_some()),
                ("placement", t.placement.is_some()),
            ];
            if let Some((key, _)) = nested.iter().find(|(_, given)| *given) {
                return Err(format!(
                    "{at}.{key}: a step has only its parameters and `repeat`, `first`, `last`"
                ));
            }
            let tag = t
                .tag
                .ok_or_else(|| format!("{at}: a step needs `type`, one of: {}", step_tags()))?;
            let step = Step::from_tag(&tag).ok_or_else(|| {
                format!(
                    "{at}.type: unknown step `{tag}`, expected one of: {}",
                    step_tags()
                )
            })?;
            let mut chain = ChainStep::new(step);
            for (key, value) in &t.entries {
                let count = |min: f64, max: f64| {
                    u32::from_value(value, min, max).map_err(|e| format!("{at}.{key}: {e}"))
                };
                match key.as_str() {
                    "repeat" => chain.repeat = count(1.0, super::hybrid::MAX_REPEAT as f64)?,
                    "first" => chain.first = count(1.0, 1e6)?,
                    "last" => chain.last = count(0.0, 1e6)?,
                    _ => chain
                        .step
                        .set(key, value)
                        .map_err(|e| format!("{at}.{key}: {e} (step {tag})"))?,
                }
            }
            steps.push(chain);
        }
        Hybrid::new(settings, steps)
            .map(Fractal::Hybrid)
            .map_err(|e| format!("{path}.{e}"))
    }

    /// The step library's tags, for messages.
    fn step_tags() -> String {
        STEPS.iter().map(|s| s.tag).collect::<Vec<_>>().join(", ")
    }

    impl<'de> Deserialize<'de> for Fractal {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            build(Table::deserialize(d)?, "fractal", 0).map_err(de::Error::custom)
        }
    }
}

#[cfg(test)]
mod tests;

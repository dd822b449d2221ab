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
pub trait Orbit<T: Real> {
    /// Called after each iteration with the new orbit point; `active` marks lanes whose
    /// orbit has not escaped yet.
    fn visit(&mut self, z: Quat<T>, active: T::Mask);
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

        /// One fractal with its parameters: closed-set dispatch over every formula.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Fractal {
            $(
                #[doc = concat!("`", stringify!($module), "`")]
                $ty($module::$ty),
            )*
        }

        /// Every registered formula, in registry order.
        pub const FORMULAS: &[FormulaInfo] = &[
            $( FormulaInfo {
                tag: stringify!($module),
                summary: <$module::$ty as Formula>::SUMMARY,
                de_kind: <$module::$ty as Formula>::DE_KIND,
                params: <$module::$ty as Params>::PARAMS,
            }, )*
        ];

        impl Fractal {
            /// The formula with this scene-file tag, with its default (preset) parameters.
            pub fn from_tag(tag: &str) -> Option<Self> {
                match tag {
                    $( stringify!($module) => Some(Fractal::$ty(Default::default())), )*
                    _ => None,
                }
            }
            /// The scene-file tag.
            pub fn tag(&self) -> &'static str {
                match self { $( Fractal::$ty(_) => stringify!($module), )* }
            }
            /// The parameter descriptions.
            pub fn params(&self) -> &'static [ParamInfo] {
                match self { $( Fractal::$ty(_) => <$module::$ty as Params>::PARAMS, )* }
            }
            /// The value of a parameter.
            pub fn get(&self, name: &str) -> Option<ParamValue> {
                match self { $( Fractal::$ty(f) => f.get(name), )* }
            }
            /// Sets a parameter, checking its shape and range.
            pub fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
                match self { $( Fractal::$ty(f) => f.set(name, value), )* }
            }
            /// The distance estimate at `p`, reporting the orbit to `orbit`.
            #[inline(always)]
            pub fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
                match self { $( Fractal::$ty(f) => f.de(p, orbit), )* }
            }
            /// The inside/outside test.
            #[inline(always)]
            pub fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
                match self { $( Fractal::$ty(f) => f.inside(p), )* }
            }
            /// Radius of a sphere about the origin containing the surface.
            pub fn bounding_radius(&self) -> f32 {
                match self { $( Fractal::$ty(f) => f.bounding_radius(), )* }
            }
            /// The view of a formula of the complex plane; `None` for 3D formulas.
            pub fn plane(&self) -> Option<PlaneView> {
                match self { $( Fractal::$ty(f) => f.plane(), )* }
            }
            /// The colour of a plane formula at (`x`, `y`), and whether it is in the set.
            #[inline]
            pub fn plane_color(&self, x: f64, y: f64, pixel_size: f64) -> (glam::Vec3, bool) {
                match self { $( Fractal::$ty(f) => f.plane_color(x, y, pixel_size), )* }
            }
        }
    };
}

mod plane;

registry! {
    quat_julia::QuatJulia,
    sphere::Sphere,
    mandelbrot2d::Mandelbrot2d,
    julia2d::Julia2d,
    kifs::Kifs,
    spheres::Spheres,
}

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
    use crate::params::ParamValue;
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
            let params = self.params();
            let mut m = s.serialize_map(Some(params.len() + 1))?;
            m.serialize_entry("type", self.tag())?;
            for p in params {
                m.serialize_entry(p.name, &self.get(p.name).expect("listed parameter"))?;
            }
            m.end()
        }
    }

    impl<'de> Deserialize<'de> for Fractal {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = Fractal;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    write!(f, "a fractal table with `type = \"<formula>\"`")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Fractal, A::Error> {
                    let mut tag: Option<String> = None;
                    let mut entries: Vec<(String, ParamValue)> = Vec::new();
                    while let Some(key) = map.next_key::<String>()? {
                        if key == "type" {
                            tag = Some(map.next_value()?);
                        } else {
                            entries.push((key, map.next_value()?));
                        }
                    }
                    let tag = tag.unwrap_or_else(|| Fractal::default().tag().to_owned());
                    let mut fractal = Fractal::from_tag(&tag).ok_or_else(|| {
                        let known: Vec<_> = super::FORMULAS.iter().map(|f| f.tag).collect();
                        de::Error::custom(format!(
                            "fractal.type: unknown formula `{tag}`, expected one of: {}",
                            known.join(", ")
                        ))
                    })?;
                    for (key, value) in &entries {
                        fractal.set(key, value).map_err(|e| {
                            de::Error::custom(format!("fractal.{key}: {e} (type {tag})"))
                        })?;
                    }
                    Ok(fractal)
                }
            }
            d.deserialize_map(V)
        }
    }
}

#[cfg(test)]
mod tests;

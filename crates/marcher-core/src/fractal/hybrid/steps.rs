//! The step library of hybrid chains. Each step is one map of the iterate z (3D, or 4D
//! for the quaternion steps) and of the running derivative dr, written with the same
//! functions as the formula it comes from, so that a chain of one formula's steps has that
//! formula's bits.
//!
//! Adding a step is one `formula_params!` struct, its `map` arm and one line in the
//! [`steps!`] call.

use super::super::escape::{Add, scale_add};
use super::super::{kifs, mandelbox, mandelbulb::Mandelbulb, quat_julia};
use crate::lane::{Real, V3};
use crate::params::{ParamError, ParamInfo, ParamValue, Params};
use crate::quat::Quat;
use crate::rotation::Rotation;

crate::formula_params! {
    /// Mandelbox box fold.
    pub struct BoxFold {
        /// The fold's limit L: coordinates beyond ±L are folded back.
        limit: f32 = 1.0, range(0.01, 10.0);
        /// The fold's value V: a coordinate x beyond L becomes V − x (2L reflects).
        value: f32 = 2.0, range(0.0, 20.0);
    }
}

crate::formula_params! {
    /// Mandelbox sphere fold.
    pub struct SphereFold {
        /// Points nearer the centre than this are scaled up by (fixed/min)².
        min_radius: f32 = 0.5, range(0.0, 10.0);
        /// Points between the radii are inverted in the sphere of this radius.
        fixed_radius: f32 = 1.0, range(0.01, 10.0);
        /// The fold's centre.
        offset: [f32; 3] = [0.0, 0.0, 0.0], range(-4.0, 4.0);
    }
}

crate::formula_params! {
    /// Scaling about a point.
    pub struct Scale {
        /// The factor s: z ← s·(z − q) + q, dr ← |s|·dr.
        scale: f32 = 2.0, range(-10.0, 10.0);
        /// The point q scaled about (the origin by default).
        point: [f32; 3] = [0.0, 0.0, 0.0], range(-10.0, 10.0);
    }
}

crate::formula_params! {
    /// Rotation.
    pub struct Rotate {
        /// Euler angles in degrees about x, then y, then z.
        angles_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
    }
}

crate::formula_params! {
    /// Translation.
    pub struct Translate {
        /// Added to z.
        offset: [f32; 3] = [0.0, 0.0, 0.0], range(-10.0, 10.0);
    }
}

crate::formula_params! {
    /// Absolute value of every coordinate.
    pub struct Abs {}
}

crate::formula_params! {
    /// The tetrahedral fold.
    pub struct TetrahedralFold {}
}

crate::formula_params! {
    /// The octahedral fold.
    pub struct OctahedralFold {}
}

crate::formula_params! {
    /// One Menger sponge iteration.
    pub struct Menger {
        /// The scale s (3 gives the sponge).
        scale: f32 = 3.0, range(1.01, 4.0);
        /// The point c scaled about, z ← s·z − c·(s − 1) ([1, 1, 1] gives the sponge).
        scale_point: [f32; 3] = [1.0, 1.0, 1.0], range(-4.0, 4.0);
    }
}

crate::formula_params! {
    /// The Mandelbulb's power.
    pub struct BulbPower {
        /// The power n (8 is the classic bulb).
        power: f32 = 8.0, range(1.5, 32.0);
        /// Use the polar form θ = acos(z/r) instead of the elevation θ = asin(z/r).
        polar: bool = false, range(0, 1);
        /// Added to θ before it is multiplied by the power, in degrees.
        theta_offset_deg: f32 = 0.0, range(-360.0, 360.0);
        /// Added to φ before it is multiplied by the power, in degrees.
        phi_offset_deg: f32 = 0.0, range(-360.0, 360.0);
    }
}

crate::formula_params! {
    /// Quaternion square.
    pub struct QuatSquare {}
}

crate::formula_params! {
    /// Quaternion cube.
    pub struct QuatCube {}
}

crate::formula_params! {
    /// Adds a constant.
    pub struct AddC {
        /// The constant [x, y, z, w]; 3D chains use the first three.
        c: [f32; 4] = [0.0, 0.0, 0.0, 0.0], range(-10.0, 10.0);
    }
}

crate::formula_params! {
    /// Adds the point.
    pub struct AddPoint {}
}

/// The registry entry of one step, for listings, the panel and the docs.
#[derive(Clone, Copy, Debug)]
pub struct StepInfo {
    /// The step's `type` in a scene file.
    pub tag: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Its parameters.
    pub params: &'static [ParamInfo],
}

/// How a step changes the running derivative, for the chain's choice of estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Derivative {
    /// dr is multiplied by a factor known from |z|² (or a constant): the chain may keep
    /// |z′|² instead, with no square root per iteration.
    Squarable,
    /// dr needs |z| itself (the Mandelbulb's rⁿ⁻¹) or gains 1 (adding the point).
    Plain,
}

macro_rules! steps {
    ($($tag:literal => $ty:ident : $summary:literal),* $(,)?) => {
        /// One step of a hybrid chain, with its parameters.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Step {
            $(
                #[doc = $summary]
                $ty($ty),
            )*
        }

        /// Every step in the library, in the order of the docs and the panel.
        pub const STEPS: &[StepInfo] = &[
            $( StepInfo { tag: $tag, summary: $summary, params: <$ty as Params>::PARAMS }, )*
        ];

        impl Step {
            /// The step with this `type`, with its default parameters.
            pub fn from_tag(tag: &str) -> Option<Self> {
                match tag {
                    $( $tag => Some(Step::$ty(Default::default())), )*
                    _ => None,
                }
            }
            /// The step's `type`.
            pub fn tag(&self) -> &'static str {
                match self {
                    $( Step::$ty(_) => $tag, )*
                }
            }
            /// The parameter descriptions.
            pub fn params(&self) -> &'static [ParamInfo] {
                match self {
                    $( Step::$ty(_) => <$ty as Params>::PARAMS, )*
                }
            }
            /// The value of a parameter.
            pub fn get(&self, name: &str) -> Option<ParamValue> {
                match self {
                    $( Step::$ty(s) => s.get(name), )*
                }
            }
            /// Sets a parameter, checking its shape and range.
            pub fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
                match self {
                    $( Step::$ty(s) => s.set(name, value), )*
                }
            }
        }
    };
}

steps! {
    "box_fold" => BoxFold: "Mandelbox box fold: x ← V − x beyond L, −V − x below −L",
    "sphere_fold" => SphereFold: "Mandelbox sphere fold: scale up inside the minimum radius, invert inside the fixed one",
    "scale" => Scale: "Scale by s about a point",
    "rotation" => Rotate: "Rotate by Euler angles",
    "translation" => Translate: "Translate by an offset",
    "abs" => Abs: "Absolute value of every coordinate",
    "tetrahedral_fold" => TetrahedralFold: "Tetrahedral fold (the Sierpinski tetrahedron's)",
    "octahedral_fold" => OctahedralFold: "Octahedral fold: abs, then sort x ≥ y ≥ z",
    "menger" => Menger: "One Menger sponge iteration: octahedral fold, scale about a point, the edge step",
    "mandelbulb" => BulbPower: "Mandelbulb power: z ← z to the n-th power (triplex, any real n)",
    "quat_square" => QuatSquare: "Quaternion square z ← z² (makes the chain 4D)",
    "quat_cube" => QuatCube: "Quaternion cube z ← z³ (makes the chain 4D)",
    "add_c" => AddC: "Add a constant c (Julia mode)",
    "add_point" => AddPoint: "Add the point (Mandelbrot mode; dr gains 1)",
}

impl BulbPower {
    /// The Mandelbulb whose step this is.
    fn bulb(&self) -> Mandelbulb {
        Mandelbulb {
            power: self.power,
            polar: self.polar,
            theta_offset_deg: self.theta_offset_deg,
            phi_offset_deg: self.phi_offset_deg,
            ..Mandelbulb::default()
        }
    }
}

/// The first three coordinates of `z`.
#[inline(always)]
fn xyz<T: Real>(z: Quat<T>) -> V3<T> {
    V3::new(z.r, z.i, z.j)
}

/// `v` as the first three coordinates, with `z`'s fourth.
#[inline(always)]
fn with_xyz<T: Real>(z: Quat<T>, v: V3<T>) -> Quat<T> {
    Quat::new(v.x, v.y, v.z, z.k)
}

/// |xyz|² of `z`, as `V3::dot` computes it.
#[inline(always)]
pub(super) fn norm3<T: Real>(z: Quat<T>) -> T {
    let v = xyz(z);
    v.dot(v)
}

/// A multiplicative factor g of the derivative: g·dr, or g²·|z′|² where `squared`.
#[inline(always)]
fn grow<T: Real>(g: T, dr: T, squared: bool) -> T {
    if squared { g * g * dr } else { g * dr }
}

impl Step {
    /// Whether this step works on all four coordinates (and so makes its chain 4D).
    pub(super) fn four_d(&self) -> bool {
        matches!(self, Step::QuatSquare(_) | Step::QuatCube(_))
    }

    /// Whether the step reads |z|² (which the chain hands on where it knows it).
    pub(super) fn reads_norm(&self) -> bool {
        matches!(
            self,
            Step::BulbPower(_) | Step::QuatSquare(_) | Step::QuatCube(_)
        )
    }

    /// How the step changes the derivative.
    pub(super) fn derivative(&self) -> Derivative {
        match self {
            Step::BulbPower(_) | Step::AddPoint(_) => Derivative::Plain,
            _ => Derivative::Squarable,
        }
    }

    /// Whether the step is an addition (which the step before may take over).
    pub fn is_addition(&self) -> bool {
        matches!(self, Step::AddC(_) | Step::AddPoint(_))
    }

    /// Whether the step can end with an addition itself, as the formulas it comes from
    /// do (in one multiply-add where they do).
    pub fn takes_addition(&self) -> bool {
        match self {
            Step::Scale(s) => s.point == [0.0; 3],
            Step::BulbPower(_) | Step::QuatSquare(_) | Step::QuatCube(_) => true,
            _ => false,
        }
    }

    /// The step's map of `z` and the derivative `dr` (|z′|² where `squared`), then what
    /// `add` adds. `n2` is |z|² in the chain's dimension (4D where `four`), where the step
    /// reads it.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn map<T: Real>(
        &self,
        z: Quat<T>,
        n2: T,
        dr: T,
        add: Add<Quat<T>>,
        four: bool,
        squared: bool,
    ) -> (Quat<T>, T) {
        match self {
            Step::BoxFold(s) => (
                with_xyz(z, mandelbox::box_fold(xyz(z), s.limit, s.value)),
                dr,
            ),
            Step::SphereFold(s) => {
                let (v, factor_dr) = mandelbox::sphere_fold(
                    xyz(z),
                    T::splat(1.0),
                    s.min_radius,
                    s.fixed_radius,
                    s.offset,
                );
                (with_xyz(z, v), grow(factor_dr, dr, squared))
            }
            Step::Scale(s) => {
                let v = if s.point == [0.0; 3] {
                    scale_add(xyz(z), T::splat(s.scale), add.xyz())
                } else {
                    let offset = s.point.map(|q| q * (s.scale - 1.0));
                    kifs::scale_about(xyz(z), s.scale, offset)
                };
                let g = T::splat(s.scale.abs());
                let dr = if squared {
                    g * g * dr
                } else {
                    add.derivative(g, dr)
                };
                (with_xyz(z, v), dr)
            }
            Step::Rotate(s) => match Rotation::from_euler_deg(s.angles_deg) {
                Some(r) => (with_xyz(z, r.apply(xyz(z))), dr),
                None => (z, dr),
            },
            Step::Translate(s) => (
                with_xyz(z, xyz(z) + V3::splat(glam::Vec3::from(s.offset))),
                dr,
            ),
            Step::Abs(_) => (Quat::new(z.r.abs(), z.i.abs(), z.j.abs(), z.k), dr),
            Step::TetrahedralFold(_) => (with_xyz(z, kifs::fold_tetrahedral(xyz(z))), dr),
            Step::OctahedralFold(_) => (with_xyz(z, kifs::fold_octahedral(xyz(z))), dr),
            Step::Menger(s) => {
                let offset = s.scale_point.map(|c| c * (s.scale - 1.0));
                let v = kifs::scale_about(kifs::fold_octahedral(xyz(z)), s.scale, offset);
                let v = kifs::menger_edge(v, offset[2]);
                (with_xyz(z, v), grow(T::splat(s.scale), dr, squared))
            }
            Step::BulbPower(s) => {
                let r2 = if four { norm3(z) } else { n2 };
                let (v, dr) = s.bulb().step(xyz(z), r2.sqrt(), dr, add.xyz());
                (with_xyz(z, v), dr)
            }
            Step::QuatSquare(_) => {
                let dr = if squared {
                    T::splat(4.0) * n2 * dr
                } else {
                    add.derivative(T::splat(2.0) * n2.sqrt(), dr)
                };
                (quat_julia::power::<T, 2>(z, add), dr)
            }
            Step::QuatCube(_) => {
                let dr = if squared {
                    T::splat(9.0) * (n2 * n2) * dr
                } else {
                    add.derivative(T::splat(3.0) * n2, dr)
                };
                (quat_julia::power::<T, 3>(z, add), dr)
            }
            Step::AddC(s) => {
                let c = Quat::splat(s.c);
                let c = if four {
                    c
                } else {
                    Quat::new(c.r, c.i, c.j, T::splat(0.0))
                };
                (z + c, dr)
            }
            Step::AddPoint(_) => match add {
                // The chain hands the point to this step as its `add`.
                Add::Point(p) => (z + p, dr + T::splat(1.0)),
                _ => (z, dr),
            },
        }
    }
}

//! What the escape-time formulas and the hybrid chains share: the addition that ends an
//! iteration, and the distance estimates made from the escaped orbit.
//!
//! The dedicated formulas and the hybrid's steps call these same functions, so a chain
//! written with one formula's steps computes that formula's bits (`hybrid/tests.rs`).

use crate::lane::{Real, V3};
use crate::quat::Quat;

/// What an iteration adds after its map: nothing, a constant (the Julia constant, which
/// leaves the derivative alone), or the point itself (the derivative gains 1).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Add<V> {
    /// z ← f(z).
    Nothing,
    /// z ← f(z) + c.
    Constant(V),
    /// z ← f(z) + p, dr ← dr + 1.
    Point(V),
}

impl<T: Real> Add<V3<T>> {
    /// The point in Mandelbrot mode, the constant `c` in Julia mode.
    #[inline(always)]
    pub(crate) fn julia_or_point(julia: bool, c: [f32; 3], p: V3<T>) -> Self {
        if julia {
            Add::Constant(V3::splat(glam::Vec3::from(c)))
        } else {
            Add::Point(p)
        }
    }
}

impl<T: Real> Add<Quat<T>> {
    /// The first three coordinates, for a 3D map.
    #[inline(always)]
    pub(crate) fn xyz(self) -> Add<V3<T>> {
        match self {
            Add::Nothing => Add::Nothing,
            Add::Constant(c) => Add::Constant(V3::new(c.r, c.i, c.j)),
            Add::Point(p) => Add::Point(V3::new(p.r, p.i, p.j)),
        }
    }
}

impl<V> Add<V> {
    /// dr·`grow`, plus 1 where the point is added: one multiply-add.
    #[inline(always)]
    pub(crate) fn derivative<T: Real>(&self, grow: T, dr: T) -> T {
        match self {
            Add::Point(_) => grow.mul_add(dr, T::splat(1.0)),
            _ => grow * dr,
        }
    }
}

/// `a·s + add` per coordinate: one multiply-add where something is added.
#[inline(always)]
pub(crate) fn scale_add<T: Real>(z: V3<T>, s: T, add: Add<V3<T>>) -> V3<T> {
    match add {
        Add::Nothing => z * s,
        Add::Constant(c) | Add::Point(c) => V3::new(
            s.mul_add(z.x, c.x),
            s.mul_add(z.y, c.y),
            s.mul_add(z.z, c.z),
        ),
    }
}

/// Hart's potential estimate ½·r·ln r/dr from |z|² and dr, as ¼·ln r²·r/dr; the guard keeps
/// it finite where z vanishes.
#[inline(always)]
pub(crate) fn log_de<T: Real>(r2: T, dr: T) -> T {
    let r2 = r2.max(T::splat(1e-30));
    T::splat(0.25) * r2.ln() * r2.sqrt() / dr
}

/// The same estimate from |z|² and |z′|², as ¼·ln|z|²·√(|z|²/|z′|²): one square root, the
/// logarithm beside the division. Guards keep it finite where z or z′ vanish.
#[inline(always)]
pub(crate) fn log_de_squared<T: Real>(r2: T, dz2: T) -> T {
    let (r2, dz2) = (r2.max(T::splat(1e-30)), dz2.max(T::splat(1e-30)));
    T::splat(0.25) * r2.ln() * (r2 / dz2).sqrt()
}

/// The linear estimate (|z| − `shift`)/dr of folding formulas.
#[inline(always)]
pub(crate) fn linear_de<T: Real>(r2: T, shift: f32, dr: T) -> T {
    (r2.sqrt() - T::splat(shift)) / dr
}

//! The lane type formulas and the marcher are written over.
//!
//! A *lane type* is a number type that may carry several values at once: scalar `f32` (the
//! reference path), `f64` (deep zooms) and, in the SIMD engine, packets of `f32`. Code over
//! lanes uses mask-style control flow — [`Real::select`] instead of `if`, uniform loop counts,
//! and an early exit only when [`Mask::any`] says every lane is done — so one source serves
//! every path and the scalar reference cannot drift from the vector engine.

use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign};

pub mod math;

pub use math::{acos, asin, atan, atan2, cos, exp, pow, sin, sin_cos};

/// A per-lane boolean: `bool` for scalar lanes, a bit mask for packets.
pub trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {
    /// Number of lanes.
    const LANES: usize;
    /// A mask with every lane set to `value`.
    fn splat(value: bool) -> Self;
    /// True when at least one lane is set.
    fn any(self) -> bool;
    /// True when every lane is set.
    fn all(self) -> bool;
    /// Lane `k`.
    fn lane(self, k: usize) -> bool;
}

impl Mask for bool {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(value: bool) -> Self {
        value
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn lane(self, _: usize) -> bool {
        self
    }
}

/// A real number type, possibly holding several lanes.
pub trait Real:
    Copy
    + Send
    + Sync
    + core::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// The per-lane comparison result.
    type Mask: Mask;
    /// Number of values carried at once.
    const LANES: usize;

    /// Every lane set to `v`.
    fn splat(v: f32) -> Self;
    /// Lane `k` set to `f(k)`.
    fn from_lanes(f: impl FnMut(usize) -> f32) -> Self;
    /// Lane `k` (as f32).
    fn lane(self, k: usize) -> f32;
    /// Lane `k` set to `f(k)`, keeping f64 precision where the type has it.
    #[inline(always)]
    fn from_lanes_f64(mut f: impl FnMut(usize) -> f64) -> Self {
        Self::from_lanes(|k| f(k) as f32)
    }
    /// Lane `k` at the lane type's precision, as f64.
    #[inline(always)]
    fn lane_f64(self, k: usize) -> f64 {
        self.lane(k) as f64
    }
    /// Every lane (as f32) into `out[..LANES]`, at once.
    #[inline(always)]
    fn store(self, out: &mut [f32]) {
        for (k, o) in out[..Self::LANES].iter_mut().enumerate() {
            *o = self.lane(k);
        }
    }
    /// Every lane set to `v`, keeping f64 precision where the type has it.
    fn splat_f64(v: f64) -> Self;
    /// True for double-precision lanes: the kernel then builds its rays in f64 too.
    const F64: bool = false;
    /// Square root per lane.
    fn sqrt(self) -> Self;
    /// Natural logarithm per lane, of positive normal numbers. For `f32` lanes it is
    /// [`ln_f32`] and for `f64` lanes [`ln_f64`]: the same arithmetic in every lane width,
    /// so scalar and packet paths agree to the bit.
    fn ln(self) -> Self;
    /// Absolute value per lane.
    fn abs(self) -> Self;
    /// Largest integer not above the value, per lane (floor(-0.5) = -1).
    fn floor(self) -> Self;
    /// Lane-wise minimum, `self < other ? self : other` (so `other` where either is NaN,
    /// as x86's min instructions do).
    fn min(self, other: Self) -> Self;
    /// Lane-wise maximum, `self > other ? self : other` (so `other` where either is NaN).
    fn max(self, other: Self) -> Self;
    /// `self * a + b`. For f32 lanes, scalar and packet, it is fused (rounded once), so
    /// every path gives the same bits and the multiply-add is one instruction.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// Lane-wise `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// Lane-wise `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// Per lane: `a` where `mask` is set, else `b`.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// `mask & self.le(other)`: on AVX-512 one compare under the mask, which keeps the
    /// mask in its register (a loop's escape test is on the loop's critical path).
    #[inline(always)]
    fn le_where(self, other: Self, mask: Self::Mask) -> Self::Mask {
        mask & self.le(other)
    }

    /// Lane-wise `self > other`.
    #[inline(always)]
    fn gt(self, other: Self) -> Self::Mask {
        other.lt(self)
    }
    /// Lane-wise `self >= other`.
    #[inline(always)]
    fn ge(self, other: Self) -> Self::Mask {
        other.le(self)
    }
    /// Clamps every lane into `[lo, hi]`.
    #[inline(always)]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }

    /// 2ⁿ per lane, n the lane's value, for a whole n: exact where 2ⁿ is a normal number
    /// (−126 ≤ n ≤ 127 on f32 lanes, −1022 ≤ n ≤ 1023 on f64 lanes, chosen by
    /// [`Real::F64`]), +∞ above that range, 0 below it (no subnormals), NaN for NaN; a
    /// fractional n counts as ⌊n⌋. The default builds each lane's bits with
    /// [`math::exp2_int_f32`] or [`math::exp2_int_f64`], one lane at a time, so every lane
    /// type gives the same bits; a lane type may override it with vector integer
    /// instructions as long as the bits stay these.
    #[inline(always)]
    fn exp2_int(self) -> Self {
        if Self::F64 {
            Self::from_lanes_f64(|k| math::exp2_int_f64(self.lane_f64(k)))
        } else {
            Self::from_lanes_f64(|k| math::exp2_int_f32(self.lane_f64(k) as f32) as f64)
        }
    }

    // The transcendental functions of [`math`], as methods. On a concrete `f32` or `f64`
    // the standard library's inherent methods of the same names come first (`x.sin()` is
    // libm's); code over `T: Real` gets these, and `Real::sin(x)` names them anywhere.

    /// Sine and cosine at once: [`math::sin_cos`].
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        math::sin_cos(self)
    }
    /// Sine: [`math::sin`].
    #[inline(always)]
    fn sin(self) -> Self {
        math::sin(self)
    }
    /// Cosine: [`math::cos`].
    #[inline(always)]
    fn cos(self) -> Self {
        math::cos(self)
    }
    /// Arctangent: [`math::atan`].
    #[inline(always)]
    fn atan(self) -> Self {
        math::atan(self)
    }
    /// The angle of (x, self) — `self` is y, as in the standard library's `y.atan2(x)`:
    /// [`math::atan2`].
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        math::atan2(self, x)
    }
    /// Arcsine, the input clamped to [−1, 1]: [`math::asin`].
    #[inline(always)]
    fn asin(self) -> Self {
        math::asin(self)
    }
    /// Arccosine, the input clamped to [−1, 1]: [`math::acos`].
    #[inline(always)]
    fn acos(self) -> Self {
        math::acos(self)
    }
    /// The exponential: [`math::exp`].
    #[inline(always)]
    fn exp(self) -> Self {
        math::exp(self)
    }
    /// `self` to the power `y`, for `self` ≥ 0: [`math::pow`].
    #[inline(always)]
    fn pow(self, y: Self) -> Self {
        math::pow(self, y)
    }
}

/// ln x for positive normal `x`, from x = m·2ᵉ with m ∈ [√½, √2): see [`ln_reduced`].
/// Branch-free, from basic operations and fused multiply-adds, so it vectorises and
/// rounds the same everywhere.
#[inline(always)]
pub fn ln_f32(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let big = m > core::f32::consts::SQRT_2;
    let m = if big { 0.5 * m } else { m };
    let e = (e + big as i32) as f32;
    ln_reduced(m, e)
}

/// ln(m·2ᵉ) for m ∈ [√½, √2) and a whole `e`: with t = m − 1,
/// ln m = t − t²/2 + t³·P(t), P of degree 8 (the Cephes `logf` minimax coefficients,
/// relative error below 1e-7), evaluated by Estrin's scheme — no division, and a short
/// dependency chain — and ln 2 split in two so e·ln 2 adds exactly. Every lane type runs
/// these very operations, so scalar and packet paths agree to the bit.
#[inline(always)]
pub fn ln_reduced<T: Real>(m: T, e: T) -> T {
    let c = T::splat;
    let t = m - c(1.0);
    let t2 = t * t;
    let t4 = t2 * t2;
    let q0 = t.mul_add(c(-2.499_999_4e-1), c(3.333_333e-1));
    let q1 = t.mul_add(c(-1.666_805_8e-1), c(2.000_071_4e-1));
    let q2 = t.mul_add(c(-1.242_014_1e-1), c(1.424_932_3e-1));
    let q3 = t.mul_add(c(-1.151_461e-1), c(1.167_699_84e-1));
    let r0 = q1.mul_add(t2, q0);
    let r1 = q3.mul_add(t2, q2);
    let p = (t4 * t4).mul_add(c(7.037_683_6e-2), r1.mul_add(t4, r0));
    let low = e.mul_add(c(-2.121_944_4e-4), t2 * c(-0.5));
    let y = (t * t2).mul_add(p, low);
    // 0.693_359_4 is 355/512 exactly as an f32.
    e.mul_add(c(0.693_359_4), t + y)
}

/// ln x for positive normal `x`, in double precision, from x = m·2ᵉ with m ∈ [√½, √2): see
/// [`ln_reduced_f64`]. Branch-free, from basic operations, so the f64 packets run the same
/// arithmetic and round the same.
#[inline(always)]
pub fn ln_f64(x: f64) -> f64 {
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let big = m > core::f64::consts::SQRT_2;
    let m = if big { 0.5 * m } else { m };
    let e = (e + big as i64) as f64;
    ln_reduced_f64(m, e)
}

/// ln(m·2ᵉ) for m ∈ [√½, √2) and a whole `e`, in double precision: with t = m − 1,
/// ln m = t − t²/2 + t³·P(t)/Q(t), the Cephes `log` rational approximation (P of degree 5,
/// Q monic of degree 5, relative error about 2e-16), both evaluated by Estrin's scheme, and
/// ln 2 split in two so e·ln 2 adds exactly. Multiply-adds on f64 lanes are unfused (see
/// [`Real::mul_add`]); every f64 lane type runs these very operations, so scalar and packet
/// paths agree to the bit.
#[inline(always)]
pub fn ln_reduced_f64<T: Real>(m: T, e: T) -> T {
    let c = T::splat_f64;
    let t = m - c(1.0);
    let t2 = t * t;
    let t4 = t2 * t2;
    // P(t) = p0·t⁵ + p1·t⁴ + p2·t³ + p3·t² + p4·t + p5.
    let pa = t.mul_add(c(17.936_867_850_781_983), c(7.708_387_337_558_854));
    let pb = t.mul_add(c(4.705_791_198_788_817), c(14.498_922_534_161_093));
    let pc = t.mul_add(c(1.018_756_638_045_809_3e-4), c(0.497_494_994_976_747));
    let p = t4.mul_add(pc, t2.mul_add(pb, pa));
    // Q(t) = t⁵ + q1·t⁴ + q2·t³ + q3·t² + q4·t + q5.
    let qa = t.mul_add(c(71.154_475_061_856_39), c(23.125_162_012_676_533));
    let qb = t.mul_add(c(45.227_914_583_753_225), c(82.987_526_691_277_67));
    let qc = t + c(11.287_358_718_916_746);
    let q = t4.mul_add(qc, t2.mul_add(qb, qa));
    let low = e.mul_add(c(-2.121_944_400_546_905_7e-4), t2 * c(-0.5));
    let y = (t * t2 * p / q) + low;
    // 0.693359375 is 355/512, exact in a few bits, so e·0.693359375 is exact.
    e.mul_add(c(0.693_359_375), t + y)
}

trait Ln {
    fn lane_ln(self) -> Self;
}

impl Ln for f32 {
    #[inline(always)]
    fn lane_ln(self) -> Self {
        ln_f32(self)
    }
}

impl Ln for f64 {
    #[inline(always)]
    fn lane_ln(self) -> Self {
        ln_f64(self)
    }
}

trait MulAdd {
    fn lane_mul_add(self, a: Self, b: Self) -> Self;
}

impl MulAdd for f32 {
    /// Fused, rounded once, as the packets' vector FMA instructions do: one instruction
    /// where the code is compiled with FMA (the engine's entry points, see `packet`), else
    /// the C library's correctly rounded `fmaf`, which gives the same bits.
    #[inline(always)]
    fn lane_mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, b)
    }
}

impl MulAdd for f64 {
    /// Unfused, as in the f64 packets (`packet::avx`), so the two agree to the bit: the
    /// scalar f64 path runs outside the FMA entry points (the plane formulas, and
    /// `precision = "f64"` without AVX2), where `f64::mul_add` would be a call.
    #[inline(always)]
    fn lane_mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
}

macro_rules! impl_real_for_float {
    ($t:ty, $wide:expr) => {
        impl Real for $t {
            type Mask = bool;
            const LANES: usize = 1;
            const F64: bool = $wide;
            #[inline(always)]
            fn splat(v: f32) -> Self {
                v as $t
            }
            #[inline(always)]
            fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
                f(0) as $t
            }
            #[inline(always)]
            fn lane(self, _: usize) -> f32 {
                self as f32
            }
            #[inline(always)]
            fn from_lanes_f64(mut f: impl FnMut(usize) -> f64) -> Self {
                f(0) as $t
            }
            #[inline(always)]
            fn lane_f64(self, _: usize) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn splat_f64(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                Ln::lane_ln(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn floor(self) -> Self {
                <$t>::floor(self)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                if self < other { self } else { other }
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                if self > other { self } else { other }
            }
            #[inline(always)]
            fn mul_add(self, a: Self, b: Self) -> Self {
                MulAdd::lane_mul_add(self, a, b)
            }
            #[inline(always)]
            fn lt(self, other: Self) -> bool {
                self < other
            }
            #[inline(always)]
            fn le(self, other: Self) -> bool {
                self <= other
            }
            #[inline(always)]
            fn select(mask: bool, a: Self, b: Self) -> Self {
                if mask { a } else { b }
            }
        }
    };
}

impl_real_for_float!(f32, false);
impl_real_for_float!(f64, true);

/// A 3-vector over a lane type: the points formulas are evaluated at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
    /// z component.
    pub z: T,
}

impl<T: Real> V3<T> {
    /// Builds a vector from its components.
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// Every lane of every component from a scalar vector.
    #[inline(always)]
    pub fn splat(v: glam::Vec3) -> Self {
        Self::new(T::splat(v.x), T::splat(v.y), T::splat(v.z))
    }
    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
    }
    /// Euclidean length.
    #[inline(always)]
    pub fn length(self) -> T {
        self.dot(self).sqrt()
    }
    /// `self + d * t`: the point at parameter `t` along a ray.
    #[inline(always)]
    pub fn along(self, d: Self, t: T) -> Self {
        Self::new(
            d.x.mul_add(t, self.x),
            d.y.mul_add(t, self.y),
            d.z.mul_add(t, self.z),
        )
    }
    /// Per lane: `a` where `mask` is set, else `b`.
    #[inline(always)]
    pub fn select(mask: T::Mask, a: Self, b: Self) -> Self {
        Self::new(
            T::select(mask, a.x, b.x),
            T::select(mask, a.y, b.y),
            T::select(mask, a.z, b.z),
        )
    }
}

impl V3<f32> {
    /// The scalar vector as a glam vector.
    #[inline(always)]
    pub fn to_glam(self) -> glam::Vec3 {
        glam::Vec3::new(self.x, self.y, self.z)
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<T: Real> Mul<T> for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

/// A distance estimate over lanes: what the marcher, normals and shadows evaluate. Closures
/// `Fn(V3<T>) -> T` are fields; the kernel implements it directly so the whole estimate
/// inlines into the SIMD caller (a closure would be compiled on its own, without the
/// caller's vector features).
pub trait Field<T: Real> {
    /// The distance estimate at `p`.
    fn de(&self, p: V3<T>) -> T;
}

impl<T: Real, F: Fn(V3<T>) -> T> Field<T> for F {
    #[inline(always)]
    fn de(&self, p: V3<T>) -> T {
        self(p)
    }
}

/// An inside/outside test over lanes, for marching without a distance estimate.
pub trait Solid<T: Real> {
    /// Lanes whose point is inside.
    fn inside(&self, p: V3<T>) -> T::Mask;
}

impl<T: Real, F: Fn(V3<T>) -> T::Mask> Solid<T> for F {
    #[inline(always)]
    fn inside(&self, p: V3<T>) -> T::Mask {
        self(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn select_picks_per_mask() {
        assert_eq!(<f32 as Real>::select(true, 1.0, 2.0), 1.0);
        assert_eq!(<f32 as Real>::select(false, 1.0, 2.0), 2.0);
        assert!(1.0f32.lt(2.0) && !2.0f32.lt(2.0) && 2.0f32.le(2.0));
    }

    #[test]
    fn the_portable_logarithm_matches_the_library_one() {
        for i in 0..20_000 {
            let x = 1e-20f32 * 1.0037f32.powi(i);
            let (a, b) = (ln_f32(x), x.ln());
            assert!(
                (a - b).abs() <= 2e-7 * b.abs().max(1.0),
                "ln {x}: {a} vs {b}"
            );
        }
        assert_eq!(ln_f32(1.0), 0.0);
    }

    #[test]
    fn the_double_precision_logarithm_matches_the_library_one() {
        let mut worst = 0.0f64;
        // From 1e-300 to 1e300.
        for i in -200_000..200_000 {
            let x = 1.003_46f64.powi(i);
            let (a, b) = (ln_f64(x), x.ln());
            let err = (a - b).abs() / b.abs().max(1.0);
            worst = worst.max(err);
            assert!(err <= 4e-16, "ln {x}: {a} vs {b}");
        }
        // Near 1, where the reduced argument is tiny and ln x ≈ x − 1.
        for k in 1..2000 {
            let x = 1.0 + k as f64 * 1.1e-7;
            let (a, b) = (ln_f64(x), x.ln());
            assert!((a - b).abs() <= 4e-16 * b.abs(), "ln {x}: {a} vs {b}");
        }
        assert_eq!(ln_f64(1.0), 0.0);
        assert!(
            worst > 0.0,
            "a separate implementation, not the library call"
        );
    }

    #[test]
    fn along_walks_the_ray() {
        let o = V3::<f32>::new(1.0, 2.0, 3.0);
        let d = V3::<f32>::new(0.0, 0.0, -1.0);
        assert_eq!(o.along(d, 2.0), V3::new(1.0, 2.0, 1.0));
        assert_eq!(V3::<f32>::new(3.0, 4.0, 0.0).length(), 5.0);
    }
}

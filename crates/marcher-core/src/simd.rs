//! Packets of `N` f32 lanes: the lane type of the SIMD engine.
//!
//! Every operation is a loop over a fixed-size array of plain IEEE arithmetic, which the
//! compiler turns into vector instructions of whatever width the enclosing function is
//! compiled for (see `marcher-render`'s dispatch: 16 lanes under AVX-512, 8 under AVX2,
//! 4 on SSE and NEON). No fused multiply-add is used, so each lane rounds exactly as the
//! scalar `f32` path does: packets and the scalar reference give the same bits.

use crate::lane::{Mask, Real, ln_f32};
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign};

/// The widest packet any path uses.
pub const MAX_LANES: usize = 16;

/// `N` f32 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Pack<const N: usize>(pub [f32; N]);

/// `N` boolean lanes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PackMask<const N: usize>(pub [bool; N]);

macro_rules! lanewise {
    ($n:ident, |$k:ident| $e:expr) => {{
        let mut out = [Default::default(); $n];
        for $k in 0..$n {
            out[$k] = $e;
        }
        out
    }};
}

macro_rules! binary_op {
    ($tr:ident, $f:ident, $op:tt, $atr:ident, $af:ident) => {
        impl<const N: usize> $tr for Pack<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Pack(lanewise!(N, |k| self.0[k] $op o.0[k]))
            }
        }
        impl<const N: usize> $atr for Pack<N> {
            #[inline(always)]
            fn $af(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}

binary_op!(Add, add, +, AddAssign, add_assign);
binary_op!(Sub, sub, -, SubAssign, sub_assign);
binary_op!(Mul, mul, *, MulAssign, mul_assign);

impl<const N: usize> Div for Pack<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k] / o.0[k]))
    }
}

impl<const N: usize> Neg for Pack<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Pack(lanewise!(N, |k| -self.0[k]))
    }
}

impl<const N: usize> BitAnd for PackMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        PackMask(lanewise!(N, |k| self.0[k] & o.0[k]))
    }
}

impl<const N: usize> BitOr for PackMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        PackMask(lanewise!(N, |k| self.0[k] | o.0[k]))
    }
}

impl<const N: usize> Not for PackMask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        PackMask(lanewise!(N, |k| !self.0[k]))
    }
}

impl<const N: usize> Mask for PackMask<N> {
    #[inline(always)]
    fn splat(value: bool) -> Self {
        PackMask([value; N])
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().fold(false, |a, &b| a | b)
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0.iter().fold(true, |a, &b| a & b)
    }
    #[inline(always)]
    fn lane(self, k: usize) -> bool {
        self.0[k]
    }
}

impl<const N: usize> Real for Pack<N> {
    type Mask = PackMask<N>;
    const LANES: usize = N;

    #[inline(always)]
    fn splat(v: f32) -> Self {
        Pack([v; N])
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
        Pack(lanewise!(N, |k| f(k)))
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f32 {
        self.0[k]
    }
    #[inline(always)]
    fn splat_f64(v: f64) -> Self {
        Pack([v as f32; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].sqrt()))
    }
    #[inline(always)]
    fn ln(self) -> Self {
        Pack(lanewise!(N, |k| ln_f32(self.0[k])))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].abs()))
    }
    #[inline(always)]
    fn floor(self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].floor()))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].min(o.0[k])))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].max(o.0[k])))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    #[inline(always)]
    fn lt(self, o: Self) -> PackMask<N> {
        PackMask(lanewise!(N, |k| self.0[k] < o.0[k]))
    }
    #[inline(always)]
    fn le(self, o: Self) -> PackMask<N> {
        PackMask(lanewise!(N, |k| self.0[k] <= o.0[k]))
    }
    #[inline(always)]
    fn select(m: PackMask<N>, a: Self, b: Self) -> Self {
        Pack(lanewise!(N, |k| if m.0[k] { a.0[k] } else { b.0[k] }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Fractal;
    use crate::lane::V3;

    /// Every formula's DE in packets equals the scalar DE lane by lane, bit for bit.
    #[test]
    fn packets_and_scalars_agree_to_the_bit_for_every_formula() {
        for info in crate::FORMULAS {
            let f = Fractal::from_tag(info.tag).unwrap();
            for base in 0..64 {
                let at = |k: usize| {
                    let h = crate::sample::Hash::new(base, k as u32);
                    [h.unit(0), h.unit(1), h.unit(2)].map(|u| 4.0 * u - 2.0)
                };
                let p = V3::new(
                    Pack::<16>::from_lanes(|k| at(k)[0]),
                    Pack::<16>::from_lanes(|k| at(k)[1]),
                    Pack::<16>::from_lanes(|k| at(k)[2]),
                );
                let packed = f.de(p, &mut ());
                let inside = f.inside(p);
                for k in 0..16 {
                    let q = V3::<f32>::new(at(k)[0], at(k)[1], at(k)[2]);
                    assert_eq!(
                        packed.0[k].to_bits(),
                        f.de(q, &mut ()).to_bits(),
                        "{} at {q:?}",
                        info.tag
                    );
                    assert_eq!(inside.0[k], f.inside(q), "{} inside at {q:?}", info.tag);
                }
            }
        }
    }

    #[test]
    fn masks_reduce() {
        let m = PackMask([true, false, false, false]);
        assert!(m.any() && !m.all() && (!m).any());
        assert_eq!(
            Pack::<4>::select(m, Pack::splat(1.0), Pack::splat(2.0)).0,
            [1.0, 2.0, 2.0, 2.0]
        );
    }
}

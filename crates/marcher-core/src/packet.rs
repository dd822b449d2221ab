//! The lanes layer: every lane type the engine runs, and each one's formula evaluation.
//!
//! [`Pack<N>`] is the portable packet: a fixed-size array whose every operation is a lane
//! loop, which the compiler turns into vector instructions of whatever width the enclosing
//! function is compiled for. On x86-64 the engine runs register packets instead (`avx`:
//! one AVX-512 or AVX2 register per packet, intrinsics), two in flight ([`X2`]), reached
//! only through the CPU tokens of [`cpu`]. Multiply-adds are fused in every lane as in the
//! scalar `f32` path ([`Real::mul_add`]), so each lane rounds exactly as the scalar path
//! does: every packet type and the scalar reference give the same bits.
//!
//! [`Lanes`] is a lane type with its distance estimate and inside test compiled once, in
//! an entry point of its own (with FMA, AVX2 or AVX-512 enabled where the type needs
//! them); the pixel kernel (`pixel`) is written over it, and the band layer (`simd`) picks
//! a width at run time. This layer depends only on the lane trait and the formulas.

use crate::Fractal;
use crate::fractal::hybrid::Hybrid;
use crate::lane::{Mask, Real, V3, ln_f32};
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign};

/// The widest packet any path uses.
pub const MAX_LANES: usize = 32;

/// `N` f32 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Pack<const N: usize>(pub [f32; N]);

/// `N` boolean lanes, each all ones (set) or all zeros, as vector compares produce them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PackMask<const N: usize>(pub [u32; N]);

const SET: u32 = !0;

#[inline(always)]
fn bit(b: bool) -> u32 {
    if b { SET } else { 0 }
}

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
    const LANES: usize = N;
    #[inline(always)]
    fn splat(value: bool) -> Self {
        PackMask([bit(value); N])
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().fold(0, |a, &b| a | b) != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0.iter().fold(SET, |a, &b| a & b) == SET
    }
    #[inline(always)]
    fn lane(self, k: usize) -> bool {
        self.0[k] != 0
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
    fn store(self, out: &mut [f32]) {
        out[..N].copy_from_slice(&self.0);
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
        Pack(lanewise!(N, |k| if self.0[k] < o.0[k] {
            self.0[k]
        } else {
            o.0[k]
        }))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| if self.0[k] > o.0[k] {
            self.0[k]
        } else {
            o.0[k]
        }))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].mul_add(a.0[k], b.0[k])))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> PackMask<N> {
        PackMask(lanewise!(N, |k| bit(self.0[k] < o.0[k])))
    }
    #[inline(always)]
    fn le(self, o: Self) -> PackMask<N> {
        PackMask(lanewise!(N, |k| bit(self.0[k] <= o.0[k])))
    }
    #[inline(always)]
    fn select(m: PackMask<N>, a: Self, b: Self) -> Self {
        Pack(lanewise!(N, |k| f32::from_bits(
            (a.0[k].to_bits() & m.0[k]) | (b.0[k].to_bits() & !m.0[k])
        )))
    }
}

/// Two packets evaluated side by side: every operation is two independent instructions,
/// so the processor overlaps their latencies (a distance estimate is one long dependency
/// chain per packet). Its mask is the two masks; a loop ends when both halves are done.
#[derive(Clone, Copy, Debug)]
pub struct X2<P>(pub P, pub P);

/// The mask of [`X2`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct X2Mask<M>(pub M, pub M);

impl<M: Mask> BitAnd for X2Mask<M> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        X2Mask(self.0 & o.0, self.1 & o.1)
    }
}

impl<M: Mask> BitOr for X2Mask<M> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        X2Mask(self.0 | o.0, self.1 | o.1)
    }
}

impl<M: Mask> Not for X2Mask<M> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        X2Mask(!self.0, !self.1)
    }
}

/// Which half lane `k` lies in, and its index there, for halves of `lanes` lanes.
#[inline(always)]
fn half(k: usize, lanes: usize) -> (bool, usize) {
    if k < lanes {
        (false, k)
    } else {
        (true, k - lanes)
    }
}

macro_rules! x2_binary {
    ($tr:ident, $f:ident, $atr:ident, $af:ident) => {
        impl<P: Real> $tr for X2<P> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                X2(self.0.$f(o.0), self.1.$f(o.1))
            }
        }
        impl<P: Real> $atr for X2<P> {
            #[inline(always)]
            fn $af(&mut self, o: Self) {
                *self = (*self).$f(o);
            }
        }
    };
}

x2_binary!(Add, add, AddAssign, add_assign);
x2_binary!(Sub, sub, SubAssign, sub_assign);
x2_binary!(Mul, mul, MulAssign, mul_assign);

impl<P: Real> Div for X2<P> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        X2(self.0 / o.0, self.1 / o.1)
    }
}

impl<P: Real> Neg for X2<P> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        X2(-self.0, -self.1)
    }
}

impl<M: Mask> Mask for X2Mask<M> {
    const LANES: usize = 2 * M::LANES;
    #[inline(always)]
    fn splat(value: bool) -> Self {
        X2Mask(M::splat(value), M::splat(value))
    }
    #[inline(always)]
    fn any(self) -> bool {
        (self.0 | self.1).any()
    }
    #[inline(always)]
    fn all(self) -> bool {
        (self.0 & self.1).all()
    }
    #[inline(always)]
    fn lane(self, k: usize) -> bool {
        match half(k, M::LANES) {
            (false, k) => self.0.lane(k),
            (true, k) => self.1.lane(k),
        }
    }
}

impl<P: Real> Real for X2<P>
where
    P::Mask: Send + Sync + core::fmt::Debug,
{
    type Mask = X2Mask<P::Mask>;
    const LANES: usize = 2 * P::LANES;
    const F64: bool = P::F64;

    #[inline(always)]
    fn splat(v: f32) -> Self {
        X2(P::splat(v), P::splat(v))
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
        let a = P::from_lanes(&mut f);
        X2(a, P::from_lanes(|k| f(k + P::LANES)))
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f32 {
        match half(k, P::LANES) {
            (false, k) => self.0.lane(k),
            (true, k) => self.1.lane(k),
        }
    }
    #[inline(always)]
    fn from_lanes_f64(mut f: impl FnMut(usize) -> f64) -> Self {
        let a = P::from_lanes_f64(&mut f);
        X2(a, P::from_lanes_f64(|k| f(k + P::LANES)))
    }
    #[inline(always)]
    fn lane_f64(self, k: usize) -> f64 {
        match half(k, P::LANES) {
            (false, k) => self.0.lane_f64(k),
            (true, k) => self.1.lane_f64(k),
        }
    }
    #[inline(always)]
    fn store(self, out: &mut [f32]) {
        let (a, b) = out.split_at_mut(P::LANES);
        self.0.store(a);
        self.1.store(b);
    }
    #[inline(always)]
    fn splat_f64(v: f64) -> Self {
        X2(P::splat_f64(v), P::splat_f64(v))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        X2(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn ln(self) -> Self {
        X2(self.0.ln(), self.1.ln())
    }
    #[inline(always)]
    fn abs(self) -> Self {
        X2(self.0.abs(), self.1.abs())
    }
    #[inline(always)]
    fn floor(self) -> Self {
        X2(self.0.floor(), self.1.floor())
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        X2(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        X2(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        X2(self.0.mul_add(a.0, b.0), self.1.mul_add(a.1, b.1))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        X2Mask(self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self::Mask {
        X2Mask(self.0.le(o.0), self.1.le(o.1))
    }
    #[inline(always)]
    fn le_where(self, o: Self, m: Self::Mask) -> Self::Mask {
        X2Mask(self.0.le_where(o.0, m.0), self.1.le_where(o.1, m.1))
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        X2(P::select(m.0, a.0, b.0), P::select(m.1, a.1, b.1))
    }
}

/// Lane types the kernel runs on, with the formula evaluation compiled once per width and
/// instruction set: the formulas are inlined into one function per lane type (with FMA,
/// AVX2 or AVX-512 enabled when the CPU has them), which the kernel calls, rather than into
/// every call site — that keeps the build fast and the code small.
pub trait Lanes: Real {
    /// The fractal's distance estimate over these lanes.
    fn fractal_de(f: &Fractal, p: V3<Self>) -> Self;
    /// The fractal's inside test over these lanes.
    fn fractal_inside(f: &Fractal, p: V3<Self>) -> Self::Mask;
}

/// The orbit receiver of the entry points: it records nothing, and evaluates a
/// combination's members at the lane type's entry point again (see
/// [`Orbit::member_de`](crate::fractal::Orbit::member_de)), so they run in its instructions.
pub(crate) struct AtEntry;

impl<T: Lanes> crate::fractal::Orbit<T> for AtEntry {
    #[inline(always)]
    fn visit(&mut self, _: crate::quat::Quat<T>, _: T::Mask) {}
    #[inline(always)]
    fn member_de(&mut self, f: &Fractal, p: V3<T>) -> T {
        T::fractal_de(f, p)
    }
}

/// The entry points of one lane type: its distance estimate `$de` and inside test
/// `$inside`, each one function with the formulas inlined into it, compiled with the
/// attributes given (a `target_feature`, or none for the baseline).
macro_rules! evaluation {
    ($(#[$feature:meta])* $t:ty => $de:ident, $inside:ident) => {
        #[inline(never)]
        $(#[$feature])*
        fn $de(f: &Fractal, p: V3<$t>) -> $t {
            // A hybrid runs in an entry point of its own, with the same instructions: in
            // this one its chain's dispatch would make the function too large to compile
            // in reasonable time (`Hybrid::de`).
            #[inline(never)]
            $(#[$feature])*
            fn hybrid(h: &Hybrid, p: V3<$t>) -> $t {
                h.de_inline(p, &mut ())
            }
            match f {
                Fractal::Hybrid(h) => hybrid(h, p),
                _ => f.de(p, &mut AtEntry),
            }
        }
        #[inline(never)]
        $(#[$feature])*
        fn $inside(f: &Fractal, p: V3<$t>) -> <$t as Real>::Mask {
            #[inline(never)]
            $(#[$feature])*
            fn hybrid(h: &Hybrid, p: V3<$t>) -> <$t as Real>::Mask {
                h.inside_inline(p)
            }
            match f {
                Fractal::Hybrid(h) => hybrid(h, p),
                _ => f.inside(p),
            }
        }
    };
}

evaluation!(f32 => de_f32, inside_f32);
evaluation!(Pack<4> => de_4, inside_4);
evaluation!(Pack<8> => de_8, inside_8);
evaluation!(Pack<16> => de_16, inside_16);
evaluation!(f64 => de_f64, inside_f64);

/// Double precision, one ray at a time (`precision = "f64"` at the scalar and 4-lane
/// widths, or without AVX2): f64 multiply-adds are not fused, so no entry point needs FMA.
impl Lanes for f64 {
    #[inline(always)]
    fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
        de_f64(f, p)
    }
    #[inline(always)]
    fn fractal_inside(f: &Fractal, p: V3<Self>) -> bool {
        inside_f64(f, p)
    }
}

/// Lane types that run on every CPU, with a second pair of entry points compiled with FMA
/// on x86-64, used where the CPU has it (the scalar reference, the 4-lane packets, and the
/// portable 8- and 16-lane packets that run where the CPU lacks AVX2 or AVX-512).
macro_rules! fma_dispatched_lanes {
    ($t:ty, $de:ident, $inside:ident, $de_fma:ident, $inside_fma:ident) => {
        #[cfg(target_arch = "x86_64")]
        evaluation!(#[target_feature(enable = "fma")] $t => $de_fma, $inside_fma);

        impl Lanes for $t {
            #[inline(always)]
            fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
                #[cfg(target_arch = "x86_64")]
                if cpu::Fma::detect().is_some() {
                    // SAFETY: the CPU has FMA, checked just above.
                    return unsafe { $de_fma(f, p) };
                }
                $de(f, p)
            }
            #[inline(always)]
            fn fractal_inside(f: &Fractal, p: V3<Self>) -> <Self as Real>::Mask {
                #[cfg(target_arch = "x86_64")]
                if cpu::Fma::detect().is_some() {
                    // SAFETY: the CPU has FMA, checked just above.
                    return unsafe { $inside_fma(f, p) };
                }
                $inside(f, p)
            }
        }
    };
}

fma_dispatched_lanes!(f32, de_f32, inside_f32, de_f32_fma, inside_f32_fma);
fma_dispatched_lanes!(Pack<4>, de_4, inside_4, de_4_fma, inside_4_fma);
fma_dispatched_lanes!(Pack<8>, de_8, inside_8, de_8_fma, inside_8_fma);
fma_dispatched_lanes!(Pack<16>, de_16, inside_16, de_16_fma, inside_16_fma);

/// What the x86-64 CPU has, as values: a token exists only where detection found the
/// instructions, so code holding one may run them. The register packets are named only
/// through a token's [`Registers`](cpu::Registers), and the band layer's entry points for
/// them take the token.
#[cfg(target_arch = "x86_64")]
pub mod cpu {
    use super::Lanes;

    /// The register packets a CPU token gives access to (implemented in `avx`).
    pub(crate) trait Registers {
        /// One register of f32 lanes.
        type F32: Lanes;
        /// Two registers of f32 lanes in flight: the engine's f32 packet.
        type F32Pair: Lanes;
        /// Two registers of f64 lanes in flight: the engine's f64 packet.
        type F64Pair: Lanes;
    }

    /// The CPU has fused multiply-add instructions. Without them the fused multiply-adds
    /// are C library calls: the same bits, slowly.
    #[derive(Clone, Copy, Debug)]
    pub struct Fma(());

    /// The CPU runs the 8-lane registers: AVX2 with FMA.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx2(());

    /// The CPU runs the 16-lane registers: AVX-512 F, VL and DQ, with AVX2 and FMA.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx512(());

    impl Fma {
        /// The token where the CPU has FMA (checked once, then a relaxed load).
        #[inline(always)]
        pub fn detect() -> Option<Fma> {
            std::arch::is_x86_feature_detected!("fma").then_some(Fma(()))
        }
    }

    impl Avx2 {
        /// The token where the CPU has AVX2 and FMA.
        #[inline(always)]
        pub fn detect() -> Option<Avx2> {
            let avx2 = std::arch::is_x86_feature_detected!("avx2");
            (avx2 && Fma::detect().is_some()).then_some(Avx2(()))
        }
    }

    impl Avx512 {
        /// The token where the CPU has AVX-512 F, VL and DQ, AVX2 and FMA.
        #[inline(always)]
        pub fn detect() -> Option<Avx512> {
            let avx512 = std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx512dq");
            (avx512 && Avx2::detect().is_some()).then_some(Avx512(()))
        }
    }

    /// Whether the CPU has FMA.
    pub fn has_fma() -> bool {
        Fma::detect().is_some()
    }

    /// Whether the CPU runs the 8-lane registers.
    pub fn has_avx2() -> bool {
        Avx2::detect().is_some()
    }

    /// Whether the CPU runs the 16-lane registers.
    pub fn has_avx512() -> bool {
        Avx512::detect().is_some()
    }
}

#[cfg(target_arch = "x86_64")]
mod avx;

#[cfg(test)]
mod tests {
    use super::*;

    /// Says on the test's output which register packets `test` could not check on this CPU
    /// (it checks the others), so that a pass on a CPU without them is not read as theirs.
    pub(super) fn report_skips(test: &str) {
        #[cfg(target_arch = "x86_64")]
        {
            if !cpu::has_avx512() {
                eprintln!(
                    "{test}: skipped the AVX-512 packets: this CPU lacks AVX-512 F, VL or DQ"
                );
            }
            if !cpu::has_avx2() {
                eprintln!("{test}: skipped the AVX2 packets: this CPU lacks AVX2 or FMA");
            }
            if !cpu::has_fma() {
                eprintln!("{test}: the FMA entry points ran as the portable code: no FMA here");
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        eprintln!("{test}: skipped the AVX2 and AVX-512 packets: not an x86-64 CPU");
    }

    /// Every formula's DE in packets equals the scalar DE lane by lane, bit for bit.
    #[test]
    fn packets_and_scalars_agree_to_the_bit_for_every_formula() {
        report_skips("packets_and_scalars_agree_to_the_bit_for_every_formula");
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
                // The portable packets' entry point (with FMA where the CPU has it).
                let entry = <Pack<16> as Lanes>::fractal_de(&f, p);
                assert_eq!(
                    entry.0.map(f32::to_bits),
                    packed.0.map(f32::to_bits),
                    "{}",
                    info.tag
                );
                #[cfg(target_arch = "x86_64")]
                let registers = (
                    avx::tests::de16(&f, core::array::from_fn(at)),
                    avx::tests::de8(&f, core::array::from_fn(at)),
                );
                // The engine's pairs of packets: 32 points, the second 16 new ones.
                #[cfg(target_arch = "x86_64")]
                for (d, is_in, n) in [
                    avx::tests::de_x2::<32>(&f, at).map(|(d, m)| (d.to_vec(), m.to_vec(), 32)),
                    avx::tests::de_x2::<16>(&f, at).map(|(d, m)| (d.to_vec(), m.to_vec(), 16)),
                ]
                .into_iter()
                .flatten()
                {
                    for k in 0..n {
                        let q = V3::<f32>::new(at(k)[0], at(k)[1], at(k)[2]);
                        let tag = info.tag;
                        assert_eq!(
                            d[k].to_bits(),
                            f.de(q, &mut ()).to_bits(),
                            "{tag} ×{n} at {q:?}"
                        );
                        assert_eq!(is_in[k], f.inside(q), "{tag} ×{n} inside at {q:?}");
                    }
                }
                for k in 0..16 {
                    let q = V3::<f32>::new(at(k)[0], at(k)[1], at(k)[2]);
                    let (d, is_in) = (f.de(q, &mut ()), f.inside(q));
                    let tag = info.tag;
                    assert_eq!(packed.0[k].to_bits(), d.to_bits(), "{tag} at {q:?}");
                    assert_eq!(inside.lane(k), is_in, "{tag} inside at {q:?}");
                    let lanes = <f32 as Lanes>::fractal_de(&f, q);
                    assert_eq!(lanes.to_bits(), d.to_bits(), "{tag} (FMA entry) at {q:?}");
                    #[cfg(target_arch = "x86_64")]
                    {
                        if let Some((d16, in16)) = registers.0 {
                            assert_eq!(d16[k].to_bits(), d.to_bits(), "{tag} AVX-512 at {q:?}");
                            assert_eq!(in16[k], is_in, "{tag} AVX-512 inside at {q:?}");
                        }
                        if let Some((d8, in8)) = registers.1.filter(|_| k < 8) {
                            assert_eq!(d8[k].to_bits(), d.to_bits(), "{tag} AVX2 at {q:?}");
                            assert_eq!(in8[k], is_in, "{tag} AVX2 inside at {q:?}");
                        }
                    }
                }
            }
        }
    }

    /// Every formula's DE in f64 register packets equals the scalar f64 DE lane by lane, bit
    /// for bit, as does the inside test.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn f64_packets_and_f64_scalars_agree_to_the_bit_for_every_formula() {
        report_skips("f64_packets_and_f64_scalars_agree_to_the_bit_for_every_formula");
        let mut checked = 0;
        for info in crate::FORMULAS {
            let f = Fractal::from_tag(info.tag).unwrap();
            for base in 0..64 {
                let at = |k: usize| {
                    let h = crate::sample::Hash::new(base, k as u32);
                    // Points in f64 that no f32 holds: a unit of f32 noise, then f64 detail.
                    [0, 1, 2].map(|c| {
                        let u = 4.0 * h.unit(c) as f64 - 2.0;
                        u + 1e-9 * h.unit(c + 3) as f64
                    })
                };
                for (n, got) in [
                    (16, avx::tests::de_f64_x2::<16>(&f, at)),
                    (8, avx::tests::de_f64_x2::<8>(&f, at)),
                ] {
                    let Some((d, is_in)) = got else { continue };
                    for k in 0..n {
                        let q = V3::<f64>::new(at(k)[0], at(k)[1], at(k)[2]);
                        let tag = info.tag;
                        let want = <f64 as Lanes>::fractal_de(&f, q);
                        assert_eq!(d[k].to_bits(), want.to_bits(), "{tag} f64 ×{n} at {q:?}");
                        let inside = <f64 as Lanes>::fractal_inside(&f, q);
                        assert_eq!(is_in[k], inside, "{tag} f64 ×{n} inside at {q:?}");
                        checked += 1;
                    }
                }
            }
        }
        if cpu::has_avx2() {
            assert!(checked > 0);
        }
    }

    #[test]
    fn masks_reduce() {
        let m = PackMask([SET, 0, 0, 0]);
        assert!(m.any() && !m.all() && (!m).any());
        assert_eq!(
            Pack::<4>::select(m, Pack::splat(1.0), Pack::splat(2.0)).0,
            [1.0, 2.0, 2.0, 2.0]
        );
    }
}

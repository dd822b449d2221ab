//! Packets in native x86-64 vectors: [`F32x16`] in one AVX-512 register with a `k` mask,
//! [`F32x8`] in one AVX2 register with a lane mask, and for `precision = "f64"` [`F64x8`]
//! and [`F64x4`] likewise. Each operation is one or a few
//! instructions, spelled out with intrinsics, so every formula compiles to whole-register
//! arithmetic (left to itself the compiler vectorises the array packets across a
//! quaternion's components and shuffles in every iteration).
//!
//! Each operation rounds exactly as the scalar `f32` path: IEEE add, subtract, multiply,
//! divide and square root, fused multiply-add, min/max as `a < b ? a : b`, and the same
//! sequence of operations as [`ln_f32`](crate::lane::ln_f32). The f64 packets round as the
//! scalar `f64` path: the same, with unfused multiply-adds and
//! [`ln_f64`](crate::lane::ln_f64).
//!
//! # Safety
//!
//! Running these instructions is sound only where the CPU has them. The types are named
//! outside this module only through a CPU token's [`Registers`] ([`Avx2`], [`Avx512`]),
//! and values of them are made only inside the band layer's entry points, which take the
//! token (and in the tests' helpers, after detection). The lane trait's constructors
//! (`Real::splat`) take no token, so that last step is this rule, which every `unsafe`
//! block here relies on.

use super::cpu::{Avx2, Avx512, Registers};
use super::{AtEntry, Lanes, X2};
use crate::Fractal;
use crate::fractal::hybrid::Hybrid;
use crate::lane::{Mask, Real, V3};
use core::arch::x86_64::*;
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign};

/// 16 f32 lanes in an AVX-512 register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x16(__m512);

/// 16 boolean lanes in an AVX-512 mask register.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct M16(__mmask16);

/// 8 f32 lanes in an AVX register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x8(__m256);

/// 8 boolean lanes, each all ones or all zeros, in an AVX register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M8(__m256);

/// 8 f64 lanes in an AVX-512 register (`precision = "f64"`).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F64x8(__m512d);

/// 8 boolean lanes in an AVX-512 mask register, for [`F64x8`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct K8(__mmask8);

/// 4 f64 lanes in an AVX register (`precision = "f64"`).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F64x4(__m256d);

/// 4 boolean lanes, each all ones or all zeros, in an AVX register, for [`F64x4`].
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M4(__m256d);

/// The operations of a mask held in an AVX-512 `k` register of `$n` bits.
macro_rules! k_mask {
    ($m:ident, $n:literal) => {
        impl BitAnd for $m {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, o: Self) -> Self {
                $m(self.0 & o.0)
            }
        }

        impl BitOr for $m {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, o: Self) -> Self {
                $m(self.0 | o.0)
            }
        }

        impl Not for $m {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                $m(!self.0)
            }
        }

        impl Mask for $m {
            const LANES: usize = $n;
            #[inline(always)]
            fn splat(value: bool) -> Self {
                $m(if value { !0 } else { 0 })
            }
            #[inline(always)]
            fn any(self) -> bool {
                self.0 != 0
            }
            #[inline(always)]
            fn all(self) -> bool {
                self.0 == !0
            }
            #[inline(always)]
            fn lane(self, k: usize) -> bool {
                (self.0 >> k) & 1 != 0
            }
        }
    };
}

k_mask!(M16, 16);
k_mask!(K8, 8);

/// The operations of a mask held in an AVX register of `$n` lanes, each all ones or all
/// zeros, from its intrinsics.
macro_rules! vector_mask {
    (
        $m:ident, $n:literal, and = $and:ident, or = $or:ident, xor = $xor:ident,
        movemask = $movemask:ident, set1 = $set1:ident, cast = $cast:ident,
    ) => {
        impl BitAnd for $m {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, o: Self) -> Self {
                // SAFETY: see the module's safety note.
                $m(unsafe { $and(self.0, o.0) })
            }
        }

        impl BitOr for $m {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, o: Self) -> Self {
                // SAFETY: see the module's safety note.
                $m(unsafe { $or(self.0, o.0) })
            }
        }

        impl Not for $m {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                // SAFETY: see the module's safety note.
                $m(unsafe { $xor(self.0, $cast($set1(-1))) })
            }
        }

        impl $m {
            #[inline(always)]
            fn bits(self) -> i32 {
                // SAFETY: see the module's safety note.
                unsafe { $movemask(self.0) }
            }
        }

        impl Mask for $m {
            const LANES: usize = $n;
            #[inline(always)]
            fn splat(value: bool) -> Self {
                // SAFETY: see the module's safety note.
                $m(unsafe { $cast($set1(if value { -1 } else { 0 })) })
            }
            #[inline(always)]
            fn any(self) -> bool {
                self.bits() != 0
            }
            #[inline(always)]
            fn all(self) -> bool {
                self.bits() == (1 << $n) - 1
            }
            #[inline(always)]
            fn lane(self, k: usize) -> bool {
                (self.bits() >> k) & 1 != 0
            }
        }
    };
}

vector_mask!(
    M8,
    8,
    and = _mm256_and_ps,
    or = _mm256_or_ps,
    xor = _mm256_xor_ps,
    movemask = _mm256_movemask_ps,
    set1 = _mm256_set1_epi32,
    cast = _mm256_castsi256_ps,
);
vector_mask!(
    M4,
    4,
    and = _mm256_and_pd,
    or = _mm256_or_pd,
    xor = _mm256_xor_pd,
    movemask = _mm256_movemask_pd,
    set1 = _mm256_set1_epi64x,
    cast = _mm256_castsi256_pd,
);

/// The arithmetic operators of a packet type, from its intrinsics (IEEE in every lane).
macro_rules! arithmetic {
    (
        $t:ident, add = $add:ident, sub = $sub:ident, mul = $mul:ident, div = $div:ident,
        xor = $xor:ident, set1 = $set1:ident
    ) => {
        impl Add for $t {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $add(self.0, o.0) })
            }
        }
        impl Sub for $t {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $sub(self.0, o.0) })
            }
        }
        impl Mul for $t {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $mul(self.0, o.0) })
            }
        }
        impl Div for $t {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $div(self.0, o.0) })
            }
        }
        impl Neg for $t {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $xor(self.0, $set1(-0.0)) })
            }
        }
        impl AddAssign for $t {
            #[inline(always)]
            fn add_assign(&mut self, o: Self) {
                *self = *self + o;
            }
        }
        impl SubAssign for $t {
            #[inline(always)]
            fn sub_assign(&mut self, o: Self) {
                *self = *self - o;
            }
        }
        impl MulAssign for $t {
            #[inline(always)]
            fn mul_assign(&mut self, o: Self) {
                *self = *self * o;
            }
        }
    };
}

/// A register packet type's operators, its lanes as an array (`$e`, `$n` of them) and a
/// splat of its integer lanes (`$i`): what the f32 and f64 packets share.
macro_rules! register_type {
    (
        $t:ident, $n:literal, $v:ty, $vi:ty, $e:ty, $i:ty, set1i = $set1i:ident,
        add = $add:ident, sub = $sub:ident, mul = $mul:ident, div = $div:ident,
        xor = $xor:ident, set1 = $set1:ident,
    ) => {
        arithmetic!(
            $t,
            add = $add,
            sub = $sub,
            mul = $mul,
            div = $div,
            xor = $xor,
            set1 = $set1
        );

        impl $t {
            #[inline(always)]
            fn to_array(self) -> [$e; $n] {
                // SAFETY: a vector of $n lanes of $e has the layout of the array.
                unsafe { core::mem::transmute::<$v, [$e; $n]>(self.0) }
            }
            #[inline(always)]
            fn int(v: $i) -> $vi {
                // SAFETY: see the module's safety note.
                unsafe { $set1i(v) }
            }
        }
    };
}

/// The `Real` methods the f32 and f64 register packets share: square root, floor, min and
/// max, the compares and the select (expanded inside each type's `impl Real`).
macro_rules! register_ops {
    ($t:ident, $mask:ident, sqrt = $sqrt:ident, min = $min:ident, max = $max:ident) => {
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: see the module's safety note.
            $t(unsafe { $sqrt(self.0) })
        }
        #[inline(always)]
        fn floor(self) -> Self {
            $t(floor(self.0))
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // SAFETY: see the module's safety note. `min(a, b)` is `a < b ? a : b`.
            $t(unsafe { $min(self.0, o.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // SAFETY: see the module's safety note. `max(a, b)` is `a > b ? a : b`.
            $t(unsafe { $max(self.0, o.0) })
        }
        #[inline(always)]
        fn lt(self, o: Self) -> $mask {
            self.0.cmp_v::<_CMP_LT_OQ>(o.0)
        }
        #[inline(always)]
        fn le(self, o: Self) -> $mask {
            self.0.cmp_v::<_CMP_LE_OQ>(o.0)
        }
        #[inline(always)]
        fn le_where(self, o: Self, m: $mask) -> $mask {
            self.0.cmp_where_v::<_CMP_LE_OQ>(o.0, m)
        }
        #[inline(always)]
        fn select(m: $mask, a: Self, b: Self) -> Self {
            $t(blend(m, a.0, b.0))
        }
    };
}

/// The arithmetic both packet types share, from their intrinsics: `$p` names the
/// intrinsics' prefix and `$ps`/`$si` the float and integer register types.
macro_rules! packet {
    (
        $t:ident, $mask:ident, $n:literal, $v:ty, $vi:ty,
        add = $add:ident, sub = $sub:ident, mul = $mul:ident, div = $div:ident,
        sqrt = $sqrt:ident, min = $min:ident, max = $max:ident, fma = $fma:ident,
        set1 = $set1:ident, loadu = $loadu:ident, xor = $xor:ident, and = $and:ident,
        set1i = $set1i:ident, andi = $andi:ident, ori = $ori:ident, subi = $subi:ident,
        srli = $srli:ident, cvt = $cvt:ident, casti = $casti:ident, castf = $castf:ident,
    ) => {
        register_type!(
            $t,
            $n,
            $v,
            $vi,
            f32,
            i32,
            set1i = $set1i,
            add = $add,
            sub = $sub,
            mul = $mul,
            div = $div,
            xor = $xor,
            set1 = $set1,
        );

        impl Real for $t {
            type Mask = $mask;
            const LANES: usize = $n;

            #[inline(always)]
            fn splat(v: f32) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $set1(v) })
            }
            #[inline(always)]
            fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
                let a: [f32; $n] = core::array::from_fn(|k| f(k));
                // SAFETY: see the module's safety note; `a` holds $n floats.
                $t(unsafe { $loadu(a.as_ptr()) })
            }
            #[inline(always)]
            fn lane(self, k: usize) -> f32 {
                self.to_array()[k]
            }
            #[inline(always)]
            fn store(self, out: &mut [f32]) {
                out[..$n].copy_from_slice(&self.to_array());
            }
            #[inline(always)]
            fn splat_f64(v: f64) -> Self {
                Self::splat(v as f32)
            }
            register_ops!($t, $mask, sqrt = $sqrt, min = $min, max = $max);
            #[inline(always)]
            fn ln(self) -> Self {
                // ln_f32 step by step (see lane.rs), with the same plain operations.
                // SAFETY: see the module's safety note.
                unsafe {
                    let bits = $casti(self.0);
                    let e = $subi($andi($srli::<23>(bits), Self::int(0xff)), Self::int(127));
                    let m = $t($castf($ori(
                        $andi(bits, Self::int(0x007f_ffff)),
                        Self::int(0x3f80_0000),
                    )));
                    let big = m.gt(Self::splat(core::f32::consts::SQRT_2));
                    let m = Self::select(big, Self::splat(0.5) * m, m);
                    let e = $t($cvt(e)) + Self::select(big, Self::splat(1.0), Self::splat(0.0));
                    crate::lane::ln_reduced(m, e)
                }
            }
            #[inline(always)]
            fn abs(self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $and(self.0, $castf(Self::int(0x7fff_ffff))) })
            }
            #[inline(always)]
            fn mul_add(self, a: Self, b: Self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $fma(self.0, a.0, b.0) })
            }
        }
    };
}

packet!(
    F32x16,
    M16,
    16,
    __m512,
    __m512i,
    add = _mm512_add_ps,
    sub = _mm512_sub_ps,
    mul = _mm512_mul_ps,
    div = _mm512_div_ps,
    sqrt = _mm512_sqrt_ps,
    min = _mm512_min_ps,
    max = _mm512_max_ps,
    fma = _mm512_fmadd_ps,
    set1 = _mm512_set1_ps,
    loadu = _mm512_loadu_ps,
    xor = xor512,
    and = and512,
    set1i = _mm512_set1_epi32,
    andi = _mm512_and_si512,
    ori = _mm512_or_si512,
    subi = _mm512_sub_epi32,
    srli = _mm512_srli_epi32,
    cvt = _mm512_cvtepi32_ps,
    casti = _mm512_castps_si512,
    castf = _mm512_castsi512_ps,
);

packet!(
    F32x8,
    M8,
    8,
    __m256,
    __m256i,
    add = _mm256_add_ps,
    sub = _mm256_sub_ps,
    mul = _mm256_mul_ps,
    div = _mm256_div_ps,
    sqrt = _mm256_sqrt_ps,
    min = _mm256_min_ps,
    max = _mm256_max_ps,
    fma = _mm256_fmadd_ps,
    set1 = _mm256_set1_ps,
    loadu = _mm256_loadu_ps,
    xor = _mm256_xor_ps,
    and = _mm256_and_ps,
    set1i = _mm256_set1_epi32,
    andi = _mm256_and_si256,
    ori = _mm256_or_si256,
    subi = _mm256_sub_epi32,
    srli = _mm256_srli_epi32,
    cvt = _mm256_cvtepi32_ps,
    casti = _mm256_castps_si256,
    castf = _mm256_castsi256_ps,
);

/// The f64 packets' arithmetic, as [`packet!`] for f32: IEEE operations, and multiply-adds
/// unfused (a product, then a sum) as on the scalar f64 path.
macro_rules! packet64 {
    (
        $t:ident, $mask:ident, $n:literal, $v:ty, $vi:ty,
        add = $add:ident, sub = $sub:ident, mul = $mul:ident, div = $div:ident,
        sqrt = $sqrt:ident, min = $min:ident, max = $max:ident,
        set1 = $set1:ident, loadu = $loadu:ident, xor = $xor:ident, and = $and:ident,
        set1i = $set1i:ident, andi = $andi:ident, ori = $ori:ident, srli = $srli:ident,
        casti = $casti:ident, castf = $castf:ident,
    ) => {
        register_type!(
            $t,
            $n,
            $v,
            $vi,
            f64,
            i64,
            set1i = $set1i,
            add = $add,
            sub = $sub,
            mul = $mul,
            div = $div,
            xor = $xor,
            set1 = $set1,
        );

        impl Real for $t {
            type Mask = $mask;
            const LANES: usize = $n;
            const F64: bool = true;

            #[inline(always)]
            fn splat(v: f32) -> Self {
                Self::splat_f64(v as f64)
            }
            #[inline(always)]
            fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
                Self::from_lanes_f64(|k| f(k) as f64)
            }
            #[inline(always)]
            fn from_lanes_f64(mut f: impl FnMut(usize) -> f64) -> Self {
                let a: [f64; $n] = core::array::from_fn(|k| f(k));
                // SAFETY: see the module's safety note; `a` holds $n doubles.
                $t(unsafe { $loadu(a.as_ptr()) })
            }
            #[inline(always)]
            fn lane(self, k: usize) -> f32 {
                self.to_array()[k] as f32
            }
            #[inline(always)]
            fn lane_f64(self, k: usize) -> f64 {
                self.to_array()[k]
            }
            #[inline(always)]
            fn store(self, out: &mut [f32]) {
                for (o, v) in out[..$n].iter_mut().zip(self.to_array()) {
                    *o = v as f32;
                }
            }
            #[inline(always)]
            fn splat_f64(v: f64) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $set1(v) })
            }
            register_ops!($t, $mask, sqrt = $sqrt, min = $min, max = $max);
            #[inline(always)]
            fn ln(self) -> Self {
                // ln_f64 step by step (see lane.rs), with the same plain operations; the
                // exponent field becomes a double exactly as (2⁵² + field) − (2⁵² + 1023).
                // SAFETY: see the module's safety note.
                unsafe {
                    let bits = $casti(self.0);
                    let field = $andi($srli::<52>(bits), Self::int(0x7ff));
                    let e = $t($castf($ori(field, Self::int(0x4330_0000_0000_0000))))
                        - Self::splat_f64(4_503_599_627_371_519.0);
                    let m = $t($castf($ori(
                        $andi(bits, Self::int(0x000f_ffff_ffff_ffff)),
                        Self::int(0x3ff0_0000_0000_0000),
                    )));
                    let big = m.gt(Self::splat_f64(core::f64::consts::SQRT_2));
                    let m = Self::select(big, Self::splat_f64(0.5) * m, m);
                    let e = e + Self::select(big, Self::splat_f64(1.0), Self::splat_f64(0.0));
                    crate::lane::ln_reduced_f64(m, e)
                }
            }
            #[inline(always)]
            fn abs(self) -> Self {
                // SAFETY: see the module's safety note.
                $t(unsafe { $and(self.0, $castf(Self::int(0x7fff_ffff_ffff_ffff))) })
            }
            #[inline(always)]
            fn mul_add(self, a: Self, b: Self) -> Self {
                self * a + b
            }
        }
    };
}

packet64!(
    F64x8,
    K8,
    8,
    __m512d,
    __m512i,
    add = _mm512_add_pd,
    sub = _mm512_sub_pd,
    mul = _mm512_mul_pd,
    div = _mm512_div_pd,
    sqrt = _mm512_sqrt_pd,
    min = _mm512_min_pd,
    max = _mm512_max_pd,
    set1 = _mm512_set1_pd,
    loadu = _mm512_loadu_pd,
    xor = xor512d,
    and = and512d,
    set1i = _mm512_set1_epi64,
    andi = _mm512_and_si512,
    ori = _mm512_or_si512,
    srli = _mm512_srli_epi64,
    casti = _mm512_castpd_si512,
    castf = _mm512_castsi512_pd,
);

packet64!(
    F64x4,
    M4,
    4,
    __m256d,
    __m256i,
    add = _mm256_add_pd,
    sub = _mm256_sub_pd,
    mul = _mm256_mul_pd,
    div = _mm256_div_pd,
    sqrt = _mm256_sqrt_pd,
    min = _mm256_min_pd,
    max = _mm256_max_pd,
    set1 = _mm256_set1_pd,
    loadu = _mm256_loadu_pd,
    xor = _mm256_xor_pd,
    and = _mm256_and_pd,
    set1i = _mm256_set1_epi64x,
    andi = _mm256_and_si256,
    ori = _mm256_or_si256,
    srli = _mm256_srli_epi64,
    casti = _mm256_castpd_si256,
    castf = _mm256_castsi256_pd,
);

#[inline(always)]
unsafe fn xor512d(a: __m512d, b: __m512d) -> __m512d {
    // SAFETY: the caller runs on AVX-512 (the module's safety note).
    unsafe {
        _mm512_castsi512_pd(_mm512_xor_si512(
            _mm512_castpd_si512(a),
            _mm512_castpd_si512(b),
        ))
    }
}

#[inline(always)]
unsafe fn and512d(a: __m512d, b: __m512d) -> __m512d {
    // SAFETY: the caller runs on AVX-512 (the module's safety note).
    unsafe {
        _mm512_castsi512_pd(_mm512_and_si512(
            _mm512_castpd_si512(a),
            _mm512_castpd_si512(b),
        ))
    }
}

// Float xor and and of 512-bit registers through the integer forms (AVX-512F alone).
#[inline(always)]
unsafe fn xor512(a: __m512, b: __m512) -> __m512 {
    // SAFETY: the caller runs on AVX-512 (the module's safety note).
    unsafe {
        _mm512_castsi512_ps(_mm512_xor_si512(
            _mm512_castps_si512(a),
            _mm512_castps_si512(b),
        ))
    }
}

#[inline(always)]
unsafe fn and512(a: __m512, b: __m512) -> __m512 {
    // SAFETY: the caller runs on AVX-512 (the module's safety note).
    unsafe {
        _mm512_castsi512_ps(_mm512_and_si512(
            _mm512_castps_si512(a),
            _mm512_castps_si512(b),
        ))
    }
}

/// Width-specific pieces the macro cannot name generically.
trait Ops: Sized {
    type M;
    fn floor_v(self) -> Self;
    fn cmp_v<const P: i32>(self, o: Self) -> Self::M;
    /// `m & self.cmp_v::<P>(o)`.
    fn cmp_where_v<const P: i32>(self, o: Self, m: Self::M) -> Self::M;
    fn blend_v(m: Self::M, a: Self, b: Self) -> Self;
}

/// The `Ops` of an AVX-512 register, whose masks are `k` registers: `$round` floors,
/// `$cmp` and `$cmp_where` compare (the second under a mask), `$blend` selects.
macro_rules! k_register_ops {
    ($v:ty, $m:ident, $round:ident, $cmp:ident, $cmp_where:ident, $blend:ident) => {
        impl Ops for $v {
            type M = $m;
            #[inline(always)]
            fn floor_v(self) -> Self {
                // SAFETY: see the module's safety note.
                unsafe { $round::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(self) }
            }
            #[inline(always)]
            fn cmp_v<const P: i32>(self, o: Self) -> $m {
                // SAFETY: see the module's safety note.
                $m(unsafe { $cmp::<P>(self, o) })
            }
            #[inline(always)]
            fn cmp_where_v<const P: i32>(self, o: Self, m: $m) -> $m {
                // SAFETY: see the module's safety note.
                $m(unsafe { $cmp_where::<P>(m.0, self, o) })
            }
            #[inline(always)]
            fn blend_v(m: $m, a: Self, b: Self) -> Self {
                // SAFETY: see the module's safety note. Set mask bits take the second
                // operand.
                unsafe { $blend(m.0, b, a) }
            }
        }
    };
}

/// The `Ops` of an AVX2 register, whose masks are vectors of all-ones or zero lanes.
macro_rules! vector_register_ops {
    ($v:ty, $m:ident, $floor:ident, $cmp:ident, $blend:ident) => {
        impl Ops for $v {
            type M = $m;
            #[inline(always)]
            fn floor_v(self) -> Self {
                // SAFETY: see the module's safety note.
                unsafe { $floor(self) }
            }
            #[inline(always)]
            fn cmp_v<const P: i32>(self, o: Self) -> $m {
                // SAFETY: see the module's safety note.
                $m(unsafe { $cmp::<P>(self, o) })
            }
            #[inline(always)]
            fn cmp_where_v<const P: i32>(self, o: Self, m: $m) -> $m {
                m & self.cmp_v::<P>(o)
            }
            #[inline(always)]
            fn blend_v(m: $m, a: Self, b: Self) -> Self {
                // SAFETY: see the module's safety note. Set mask lanes take the second
                // operand.
                unsafe { $blend(b, a, m.0) }
            }
        }
    };
}

k_register_ops!(
    __m512,
    M16,
    _mm512_roundscale_ps,
    _mm512_cmp_ps_mask,
    _mm512_mask_cmp_ps_mask,
    _mm512_mask_blend_ps
);
vector_register_ops!(__m256, M8, _mm256_floor_ps, _mm256_cmp_ps, _mm256_blendv_ps);
k_register_ops!(
    __m512d,
    K8,
    _mm512_roundscale_pd,
    _mm512_cmp_pd_mask,
    _mm512_mask_cmp_pd_mask,
    _mm512_mask_blend_pd
);
vector_register_ops!(
    __m256d,
    M4,
    _mm256_floor_pd,
    _mm256_cmp_pd,
    _mm256_blendv_pd
);

#[inline(always)]
fn floor<V: Ops>(v: V) -> V {
    v.floor_v()
}

#[inline(always)]
fn blend<V: Ops>(m: V::M, a: V, b: V) -> V {
    V::blend_v(m, a, b)
}

impl Registers for Avx512 {
    type F32 = F32x16;
    type F32Pair = X2<F32x16>;
    type F64Pair = X2<F64x8>;
}

impl Registers for Avx2 {
    type F32 = F32x8;
    type F32Pair = X2<F32x8>;
    type F64Pair = X2<F64x4>;
}

/// `Lanes` for a register packet type, with its DE and inside test compiled once for the
/// instructions `$features` names.
macro_rules! register_lanes {
    ($t:ty, $features:literal, $de:ident, $inside:ident) => {
        evaluation!(#[target_feature(enable = $features)] $t => $de, $inside);

        impl Lanes for $t {
            #[inline(always)]
            fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
                // SAFETY: see the module's safety note.
                unsafe { $de(f, p) }
            }
            #[inline(always)]
            fn fractal_inside(f: &Fractal, p: V3<Self>) -> <Self as Real>::Mask {
                // SAFETY: see the module's safety note.
                unsafe { $inside(f, p) }
            }
        }
    };
}

register_lanes!(
    F32x16,
    "avx512f,avx512vl,avx512dq,avx2,fma",
    de_16,
    inside_16
);
register_lanes!(
    X2<F32x16>,
    "avx512f,avx512vl,avx512dq,avx2,fma",
    de_16x2,
    inside_16x2
);
register_lanes!(
    X2<F64x8>,
    "avx512f,avx512vl,avx512dq,avx2,fma",
    de_f64x8x2,
    inside_f64x8x2
);
register_lanes!(F32x8, "avx2,fma", de_8, inside_8);
register_lanes!(X2<F32x8>, "avx2,fma", de_8x2, inside_8x2);
register_lanes!(X2<F64x4>, "avx2,fma", de_f64x4x2, inside_f64x4x2);

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// Evaluates formula `f` at 16 points in AVX-512 registers, or `None` without AVX-512.
    pub(crate) fn de16(f: &Fractal, p: [[f32; 3]; 16]) -> Option<([f32; 16], [bool; 16])> {
        if !super::super::cpu::has_avx512() {
            return None;
        }
        let v = V3::new(
            F32x16::from_lanes(|k| p[k][0]),
            F32x16::from_lanes(|k| p[k][1]),
            F32x16::from_lanes(|k| p[k][2]),
        );
        let d = <F32x16 as Lanes>::fractal_de(f, v);
        let m = <F32x16 as Lanes>::fractal_inside(f, v);
        Some((d.to_array(), core::array::from_fn(|k| m.lane(k))))
    }

    /// Evaluates formula `f` at `N` points as the engine does, two register packets in
    /// flight (`N` = 32: AVX-512, 16: AVX2), or `None` without the instructions.
    pub(crate) fn de_x2<const N: usize>(
        f: &Fractal,
        p: impl Fn(usize) -> [f32; 3],
    ) -> Option<([f32; N], [bool; N])> {
        fn eval<P: Real>(f: &Fractal, p: &impl Fn(usize) -> [f32; 3]) -> (Vec<f32>, Vec<bool>)
        where
            X2<P>: Lanes,
        {
            let v = V3::new(
                X2::<P>::from_lanes(|k| p(k)[0]),
                X2::<P>::from_lanes(|k| p(k)[1]),
                X2::<P>::from_lanes(|k| p(k)[2]),
            );
            let d = <X2<P> as Lanes>::fractal_de(f, v);
            let m = <X2<P> as Lanes>::fractal_inside(f, v);
            let n = 2 * P::LANES;
            (
                (0..n).map(|k| d.lane(k)).collect(),
                (0..n).map(|k| m.lane(k)).collect(),
            )
        }
        let (d, m) = match N {
            32 if super::super::cpu::has_avx512() => eval::<F32x16>(f, &p),
            16 if super::super::cpu::has_avx2() => eval::<F32x8>(f, &p),
            _ => return None,
        };
        Some((d.try_into().ok()?, m.try_into().ok()?))
    }

    /// Evaluates formula `f` in double precision at `N` points as the engine does, two f64
    /// register packets in flight (`N` = 16: AVX-512, 8: AVX2), or `None` without the
    /// instructions.
    pub(crate) fn de_f64_x2<const N: usize>(
        f: &Fractal,
        p: impl Fn(usize) -> [f64; 3],
    ) -> Option<(Vec<f64>, Vec<bool>)> {
        fn eval<P: Real>(f: &Fractal, p: &impl Fn(usize) -> [f64; 3]) -> (Vec<f64>, Vec<bool>)
        where
            X2<P>: Lanes,
        {
            let n = 2 * P::LANES;
            let v = V3::new(
                X2::<P>::from_lanes_f64(|k| p(k)[0]),
                X2::<P>::from_lanes_f64(|k| p(k)[1]),
                X2::<P>::from_lanes_f64(|k| p(k)[2]),
            );
            let d = <X2<P> as Lanes>::fractal_de(f, v);
            let m = <X2<P> as Lanes>::fractal_inside(f, v);
            (
                (0..n).map(|k| d.lane_f64(k)).collect(),
                (0..n).map(|k| m.lane(k)).collect(),
            )
        }
        match N {
            16 if super::super::cpu::has_avx512() => Some(eval::<F64x8>(f, &p)),
            8 if super::super::cpu::has_avx2() => Some(eval::<F64x4>(f, &p)),
            _ => None,
        }
    }

    /// `le_where` is the mask and the compare, in every packet type the CPU runs: set lanes
    /// of the mask keep `a ≤ b` (false where either is NaN), clear ones stay clear.
    #[test]
    fn a_masked_compare_is_the_mask_and_the_compare() {
        fn check<P: Real>() {
            let a = |k: usize| [1.0, 2.0, f64::NAN, -0.0, 3.0, 0.0][k % 6] - (k / 6) as f64;
            let b = |k: usize| [1.0, 1.5, 0.0, 0.0, f64::NAN, 1.0][k % 6];
            for pattern in [0u32, !0, 0x5555_5555, 0xf0f0_f0f0, 1] {
                let on = |k: usize| (pattern >> (k % 32)) & 1 == 1;
                let m = P::from_lanes(|k| if on(k) { 1.0 } else { 0.0 }).gt(P::splat(0.5));
                let (pa, pb) = (P::from_lanes_f64(a), P::from_lanes_f64(b));
                let got = pa.le_where(pb, m);
                for k in 0..P::LANES {
                    assert_eq!(
                        got.lane(k),
                        on(k) && a(k) <= b(k),
                        "lane {k} of {pattern:#x}"
                    );
                }
            }
        }
        super::super::tests::report_skips("a_masked_compare_is_the_mask_and_the_compare");
        if super::super::cpu::has_avx512() {
            check::<F32x16>();
            check::<F64x8>();
            check::<X2<F32x16>>();
        }
        if super::super::cpu::has_avx2() {
            check::<F32x8>();
            check::<F64x4>();
            check::<X2<F32x8>>();
        }
    }

    /// Evaluates formula `f` at 8 points in AVX2 registers, or `None` without AVX2.
    pub(crate) fn de8(f: &Fractal, p: [[f32; 3]; 8]) -> Option<([f32; 8], [bool; 8])> {
        if !super::super::cpu::has_avx2() {
            return None;
        }
        let v = V3::new(
            F32x8::from_lanes(|k| p[k][0]),
            F32x8::from_lanes(|k| p[k][1]),
            F32x8::from_lanes(|k| p[k][2]),
        );
        let d = <F32x8 as Lanes>::fractal_de(f, v);
        let m = <F32x8 as Lanes>::fractal_inside(f, v);
        Some((d.to_array(), core::array::from_fn(|k| m.lane(k))))
    }
}

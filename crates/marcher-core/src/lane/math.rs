//! Transcendental functions over lane types: sine and cosine, arctangent, arcsine and
//! arccosine, the exponential and powers.
//!
//! Each is written once over [`Real`] from the trait's own operations — sums, products,
//! quotients, [`Real::mul_add`], [`Real::floor`], [`Real::sqrt`], [`Real::exp2_int`],
//! comparisons and [`Real::select`] — without branches, so it vectorises and every lane
//! width rounds alike: scalar `f32` and the f32 packets give the same bits, and so do scalar
//! `f64` and the f64 packets. The precision follows [`Real::F64`]: f32 lanes run the Cephes
//! single-precision approximations (`sinf`, `cosf`, `atanf`, `asinf`, `expf`), f64 lanes
//! the Cephes double-precision ones (`sin`, `cos`, `atan`, `asin`, `exp`), each with a
//! branch-free range reduction.
//!
//! The error figures in the documentation are the largest seen by the sweeps in this
//! module's tests (run them with `--nocapture` to print them), in ulps against the
//! standard library: for f32 lanes the distance from the f64 library result in units of
//! the f32 spacing there (so a correctly rounded result is within 0.5); for f64 lanes the
//! distance in representable doubles from the f64 library result (0 when they agree).
//!
//! Signed zeros are not kept apart: `-0.0` counts as `+0.0` in every comparison here, so
//! for instance `atan2(-0.0, -1.0)` is `+π` where the standard library gives `-π`.

use super::Real;

/// The constant `single` on f32 lanes and `double` on f64 lanes.
#[inline(always)]
fn k<T: Real>(single: f32, double: f64) -> T {
    if T::F64 {
        T::splat_f64(double)
    } else {
        T::splat(single)
    }
}

/// 2ⁿ as an f32, for the default [`Real::exp2_int`] of f32 lanes: ⌊n⌋ is the exponent,
/// exact for −126 ≤ ⌊n⌋ ≤ 127, +∞ above, 0 below (no subnormals), NaN for NaN.
#[inline(always)]
pub fn exp2_int_f32(n: f32) -> f32 {
    if n.is_nan() {
        return n;
    }
    let biased = (n.floor() + 127.0).clamp(0.0, 255.0) as u32;
    f32::from_bits(biased << 23)
}

/// 2ⁿ as an f64, for the default [`Real::exp2_int`] of f64 lanes: ⌊n⌋ is the exponent,
/// exact for −1022 ≤ ⌊n⌋ ≤ 1023, +∞ above, 0 below (no subnormals), NaN for NaN.
#[inline(always)]
pub fn exp2_int_f64(n: f64) -> f64 {
    if n.is_nan() {
        return n;
    }
    let biased = (n.floor() + 1023.0).clamp(0.0, 2047.0) as u64;
    f64::from_bits(biased << 52)
}

/// π/4 in two parts, `hi + lo`, for [`quarter_turns`]: `hi` has 22 significant bits on
/// f32 lanes and 48 on f64 lanes, so m·hi is exact for whole |m| ≤ 4.
const PIO4_HI_F32: f32 = f32::from_bits(0x3f49_0fdc);
const PIO4_LO_F32: f32 = f32::from_bits(0xb3ae_ef4c);
const PIO4_HI_F64: f64 = f64::from_bits(0x3fe9_21fb_5444_2d20);
const PIO4_LO_F64: f64 = -8.575_622_497_214_414e-16;

/// m·π/4 + c·(u + w) for whole m with |m| ≤ 4 and c ∈ {±1, ±2}, where `u` is the large
/// part of the value (|c·u| ≤ |m·π/4| wherever m ≠ 0) and `w` a small correction. m·hi + c·u
/// is summed with its rounding error recovered (Dekker's fast two-sum, exact under that
/// ordering), the error joins π/4's low part and c·w, and the whole rounds once more at
/// the end.
#[inline(always)]
fn quarter_turns<T: Real>(m: T, c: T, u: T, w: T) -> T {
    let hi = m * k::<T>(PIO4_HI_F32, PIO4_HI_F64);
    let cu = c * u;
    let s = hi + cu;
    let err = cu - (s - hi);
    s + (err + m.mul_add(k::<T>(PIO4_LO_F32, PIO4_LO_F64), c * w))
}

/// `-v` where `mask` is set, else `v`.
#[inline(always)]
fn negate_where<T: Real>(mask: T::Mask, v: T) -> T {
    T::select(mask, -v, v)
}

/// `x` clamped into `[lo, hi]`, NaN staying NaN ([`Real::max`] and [`Real::min`] give
/// their second operand where either is NaN).
#[inline(always)]
fn clamp_keep_nan<T: Real>(x: T, lo: T, hi: T) -> T {
    hi.min(lo.max(x))
}

/// Sine and cosine of `x` (radians), at once.
///
/// Method: k = round(x·2/π) (as ⌊x·2/π + ½⌋), then Cody–Waite reduction
/// r = x − k·π/2 with π/2 in three parts (on f32 lanes the three f32 nearest to the
/// successive remainders, subtracted by fused multiply-adds, the first exactly; on f64
/// lanes two 33-bit parts, so k·part is exact for |k| < 2²⁰, and a full 53-bit third), so
/// r ∈ [−π/4, π/4]. Then sin r = r + r·z·S(z) and cos r = 1 + z·(−½ + z·C(z)) with z = r²:
/// the Cephes `sinf`/`cosf` minimax coefficients (S, C of degree 2) on f32 lanes, the
/// Cephes `sin`/`cos` ones (degree 5) on f64 lanes. The quadrant k mod 4 (from floors of
/// k/2 and k/4, exact for whole k) swaps and negates the two through selects.
///
/// Measured error for |x| ≤ 10⁴ (a dense uniform sweep, every exponent down to 10⁻³⁰ or
/// 10⁻³⁰⁰, and the floats nearest to each multiple of π/2 with their neighbours), and the
/// same in a lighter sweep of |x| ≤ 10⁵: f32 at most 1.52 ulp (sin and cos alike), f64 at
/// most 2 ulp; on [−π/4, π/4], where no reduction happens, 0.87 ulp (f32) and 1 ulp (f64).
/// Up to |x| = 10⁶ a sampled sweep stayed within 1.8 ulp (f32) and 2 ulp (f64); past a few
/// 10⁶ the reduction loses accuracy quickly (k·π/2 is no longer exact), and past about 10⁷
/// the result is meaningless (it need not even lie in [−1, 1]). ±∞ and NaN give NaN.
#[inline(always)]
pub fn sin_cos<T: Real>(x: T) -> (T, T) {
    let kq = x
        .mul_add(
            k::<T>(f32::from_bits(0x3f22_f983), core::f64::consts::FRAC_2_PI),
            T::splat(0.5),
        )
        .floor();
    let r = kq.mul_add(
        k::<T>(-f32::from_bits(0x3fc9_0fdb), -1.570_796_326_734_125_6),
        x,
    );
    let r = kq.mul_add(
        k::<T>(-f32::from_bits(0xb33b_bd2e), -6.077_100_506_303_966e-11),
        r,
    );
    let r = kq.mul_add(
        k::<T>(-f32::from_bits(0xa6f7_2ced), -2.022_266_248_795_950_6e-21),
        r,
    );
    let z = r * r;
    let (s, c) = if T::F64 {
        let d = T::splat_f64;
        let sp = z.mul_add(
            d(1.589_623_015_765_465_6e-10),
            d(-2.505_074_776_285_780_7e-8),
        );
        let sp = z.mul_add(sp, d(2.755_731_362_138_572_2e-6));
        let sp = z.mul_add(sp, d(-1.984_126_982_958_954e-4));
        let sp = z.mul_add(sp, d(8.333_333_333_322_118e-3));
        let sp = z.mul_add(sp, d(-1.666_666_666_666_663e-1));
        let cp = z.mul_add(d(-1.135_853_652_138_768_2e-11), d(2.087_570_084_197_473e-9));
        let cp = z.mul_add(cp, d(-2.755_731_417_929_674e-7));
        let cp = z.mul_add(cp, d(2.480_158_728_885_170_4e-5));
        let cp = z.mul_add(cp, d(-1.388_888_888_887_305_6e-3));
        let cp = z.mul_add(cp, d(4.166_666_666_666_659_5e-2));
        let cp = z.mul_add(cp, d(-0.5));
        ((r * z).mul_add(sp, r), z.mul_add(cp, d(1.0)))
    } else {
        let c = T::splat;
        let sp = z.mul_add(c(-1.951_529_6e-4), c(8.332_161e-3));
        let sp = z.mul_add(sp, c(-1.666_665_5e-1));
        let cp = z.mul_add(c(2.443_315_7e-5), c(-1.388_731_6e-3));
        let cp = z.mul_add(cp, c(4.166_664_6e-2));
        let cp = z.mul_add(cp, c(-0.5));
        ((r * z).mul_add(sp, r), z.mul_add(cp, c(1.0)))
    };
    // Quadrant q = k mod 4: odd q swaps sine and cosine; q ∈ {2, 3} negates the sine and
    // q ∈ {1, 2} the cosine.
    let half = (kq * T::splat(0.5)).floor();
    let quarter = (kq * T::splat(0.25)).floor();
    let odd = half.mul_add(T::splat(-2.0), kq);
    let q = quarter.mul_add(T::splat(-4.0), kq);
    let swap = odd.gt(T::splat(0.5));
    let sin = T::select(swap, c, s);
    let cos = T::select(swap, s, c);
    let sin = negate_where(q.gt(T::splat(1.5)), sin);
    let cos = negate_where(q.gt(T::splat(0.5)) & q.lt(T::splat(2.5)), cos);
    (sin, cos)
}

/// Sine of `x` (radians): the first half of [`sin_cos`], with its method and error.
#[inline(always)]
pub fn sin<T: Real>(x: T) -> T {
    sin_cos(x).0
}

/// Cosine of `x` (radians): the second half of [`sin_cos`], with its method and error.
#[inline(always)]
pub fn cos<T: Real>(x: T) -> T {
    sin_cos(x).1
}

/// atan(num/den) for 0 ≤ num ≤ den, den > 0, as (m, u, w) with
/// atan(num/den) = m·π/4 + u + w, m ∈ {0, 1}, `u` the reduced argument and `w` the rest of
/// the series. The reduction is Cephes': t = num/den below tan π/8 (f32 lanes) or 0.66
/// (f64 lanes), else t = (num − den)/(num + den) and m = 1 — one quotient either way, the
/// terms halved when den > 1 so their sum cannot overflow (exactly: there num > 0.4·den,
/// far from the subnormals).
#[inline(always)]
fn atan_octant<T: Real>(num: T, den: T) -> (T, T, T) {
    let one = T::splat(1.0);
    let mid = num.gt(den * k::<T>(0.414_213_57, 0.66));
    let h = T::select(den.gt(one), T::splat(0.5), one);
    let (nh, dh) = (num * h, den * h);
    let t = T::select(mid, nh - dh, num) / T::select(mid, nh + dh, den);
    let m = T::select(mid, one, T::splat(0.0));
    let z = t * t;
    let w = if T::F64 {
        let d = T::splat_f64;
        // Cephes atan: t + t·z·P(z)/Q(z), P of degree 4, Q monic of degree 5.
        let p = z.mul_add(d(-8.750_608_600_031_904e-1), d(-1.615_753_718_733_365_2e1));
        let p = z.mul_add(p, d(-7.500_855_792_314_705e1));
        let p = z.mul_add(p, d(-1.228_866_684_490_136_1e2));
        let p = z.mul_add(p, d(-6.485_021_904_942_025e1));
        let q = z + d(2.485_846_490_142_306_2e1);
        let q = z.mul_add(q, d(1.650_270_098_316_988_5e2));
        let q = z.mul_add(q, d(4.328_810_604_912_902_7e2));
        let q = z.mul_add(q, d(4.853_903_996_359_137e2));
        let q = z.mul_add(q, d(1.945_506_571_482_614e2));
        t * (z * p / q)
    } else {
        let c = T::splat;
        // Cephes atanf: t + t·z·P(z), P of degree 3.
        let p = z.mul_add(c(8.053_744_6e-2), c(-1.387_768_5e-1));
        let p = z.mul_add(p, c(1.997_771_1e-1));
        let p = z.mul_add(p, c(-3.333_295e-1));
        (t * z) * p
    };
    (m, t, w)
}

/// Arctangent of `x`, in [−π/2, π/2].
///
/// Method: |x| > 1 is reflected, atan|x| = π/2 − atan(1/|x|), then the reduction of
/// Cephes `atanf` (f32 lanes: t = x below tan π/8, else (x − 1)/(x + 1) and π/4 added) or
/// `atan` (f64 lanes: the same about 0.66) and its coefficients: a degree-3 polynomial in
/// t² (f32), a degree 4/5 rational (f64); the multiples of π/4 are added in two parts.
///
/// Measured error over all magnitudes (every exponent, both signs, and densely over
/// [0.3, 3]): f32 at most 2.04 ulp (just above tan π/8, from the rounding of x − 1 and
/// x + 1 in the reduced argument), f64 at most 1 ulp. atan(±∞) = ±π/2, NaN gives NaN.
#[inline(always)]
pub fn atan<T: Real>(x: T) -> T {
    let one = T::splat(1.0);
    let ax = x.abs();
    let swap = ax.gt(one);
    let (m, u, w) = atan_octant(T::select(swap, one, ax), T::select(swap, ax, one));
    let m = T::select(swap, T::splat(2.0) - m, m);
    let c = T::select(swap, -one, one);
    let neg = x.lt(T::splat(0.0));
    quarter_turns(negate_where(neg, m), negate_where(neg, c), u, w)
}

/// The angle of the point (x, y) from the positive x axis, in [−π, π]: the arctangent of
/// y/x in the right quadrant.
///
/// Method: the smaller of |x|, |y| over the larger (no overflow, any finite magnitudes)
/// goes through the first-octant arctangent of [`atan`]; the octant is then reflected —
/// π/2 − a where |y| > |x|, π − a where x < 0, −a where y < 0 — by adjusting a count of
/// quarter turns, which is added with π/4 in two parts at the end.
///
/// Measured error over a grid of both signs and magnitudes from 10⁻³⁰ to 10³⁰ (f32) or
/// 10⁻³⁰⁰ to 10³⁰⁰ (f64), ratios near 1, axes and diagonals included, and a million
/// scattered points: f32 at most 1.95 ulp, f64 at most 1 ulp. atan2(0, 0) = 0 (also for
/// −0), atan2(±0, x < 0) = π, atan2(y, 0) = ±π/2; every finite input gives a finite result.
/// Both infinite, or NaN, gives NaN.
#[inline(always)]
pub fn atan2<T: Real>(y: T, x: T) -> T {
    let zero = T::splat(0.0);
    let one = T::splat(1.0);
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ax.lt(ay);
    let num = T::select(swap, ax, ay);
    let den = T::select(swap, ay, ax);
    let (m, u, w) = atan_octant(num, T::select(den.le(zero), one, den));
    let m = T::select(swap, T::splat(2.0) - m, m);
    let c = T::select(swap, -one, one);
    let left = x.lt(zero);
    let m = T::select(left, T::splat(4.0) - m, m);
    let c = negate_where(left, c);
    let below = y.lt(zero);
    quarter_turns(negate_where(below, m), negate_where(below, c), u, w)
}

/// asin|x| for the already clamped `x`, as (m, c, u, w) with
/// asin|x| = m·π/4 + c·(u + w); see [`asin`].
#[inline(always)]
fn asin_parts<T: Real>(x: T) -> (T, T, T, T) {
    let one = T::splat(1.0);
    let zero = T::splat(0.0);
    let a = x.abs();
    if T::F64 {
        let d = T::splat_f64;
        // Cephes asin: for a ≤ 0.625, a + a·z·P(z)/Q(z) with z = a²; above,
        // π/2 − √(2z)·(1 + z·R(z)/S(z)) with z = 1 − a (exact). One rational serves
        // both: its coefficients are selected per lane (R and S padded with zeros).
        let big = a.gt(d(0.625));
        let z = T::select(big, one - a, a * a);
        let num = z.mul_add(
            pick::<T>(big, 0.0, 4.253_011_369_004_428e-3),
            pick::<T>(big, 2.967_721_961_301_243e-3, -6.019_598_008_014_124e-1),
        );
        let num = z.mul_add(
            num,
            pick::<T>(big, -5.634_242_780_008_963e-1, 5.444_622_390_564_711),
        );
        let num = z.mul_add(
            num,
            pick::<T>(big, 6.968_710_824_104_713, -1.626_247_967_210_700_2e1),
        );
        let num = z.mul_add(
            num,
            pick::<T>(big, -2.556_901_049_652_825e1, 1.956_261_983_317_594_8e1),
        );
        let num = z.mul_add(
            num,
            pick::<T>(big, 2.853_665_548_261_061_6e1, -8.198_089_802_484_825),
        );
        let den = z.mul_add(
            pick::<T>(big, 0.0, 1.0),
            pick::<T>(big, 1.0, -1.474_091_372_988_853_8e1),
        );
        let den = z.mul_add(
            den,
            pick::<T>(big, -2.194_779_531_642_920_7e1, 7.049_610_280_856_842e1),
        );
        let den = z.mul_add(
            den,
            pick::<T>(big, 1.470_656_354_026_815e2, -1.471_791_292_232_726e2),
        );
        let den = z.mul_add(
            den,
            pick::<T>(big, -3.838_770_957_603_691e2, 1.395_105_614_657_485_7e2),
        );
        let den = z.mul_add(
            den,
            pick::<T>(big, 3.424_398_657_913_078_5e2, -4.918_853_881_490_881e1),
        );
        let ratio = z * num / den;
        let u = T::select(big, (z + z).sqrt(), a);
        let m = T::select(big, d(2.0), zero);
        let c = T::select(big, -one, one);
        (m, c, u, u * ratio)
    } else {
        let f = T::splat;
        // Cephes asinf: for a ≤ ½, s + s·z·P(z) with s = a, z = a²; above,
        // π/2 − 2·(s + s·z·P(z)) with z = (1 − a)/2 (exact) and s = √z.
        let big = a.gt(f(0.5));
        let z = T::select(big, (one - a) * f(0.5), a * a);
        let s = T::select(big, z.sqrt(), a);
        let p = z.mul_add(f(4.216_32e-2), f(2.418_131_2e-2));
        let p = z.mul_add(p, f(4.547_002_5e-2));
        let p = z.mul_add(p, f(7.495_300_5e-2));
        let p = z.mul_add(p, f(1.666_675_2e-1));
        let m = T::select(big, f(2.0), zero);
        let c = T::select(big, f(-2.0), one);
        (m, c, s, (s * z) * p)
    }
}

/// Arcsine of `x`, in [−π/2, π/2]. Inputs outside [−1, 1] are clamped to ±1 first, so a
/// ratio such as z/r that rounds a little above 1 gives ±π/2; NaN gives NaN.
///
/// Method: Cephes `asinf` on f32 lanes — for |x| ≤ ½ a degree-4 polynomial in x², above it
/// asin|x| = π/2 − 2·asin√((1 − |x|)/2) through the same polynomial; Cephes `asin` on f64
/// lanes — a degree 5/5 rational in x² for |x| ≤ 0.625, above it
/// π/2 − √(2(1 − |x|))·(1 + R/S), a degree 4/4 rational in 1 − |x|, both evaluated as one
/// rational whose coefficients are selected per lane. Multiples of π/4 are added in two
/// parts.
///
/// Measured error on [−1, 1] (every exponent, both signs, dense over [0.45, 0.75] and near
/// 1): f32 at most 1.18 ulp, f64 at most 1 ulp. asin(±1) = ±π/2 rounded.
#[inline(always)]
pub fn asin<T: Real>(x: T) -> T {
    let x = clamp_keep_nan(x, T::splat(-1.0), T::splat(1.0));
    let (m, c, u, w) = asin_parts(x);
    let neg = x.lt(T::splat(0.0));
    quarter_turns(negate_where(neg, m), negate_where(neg, c), u, w)
}

/// Arccosine of `x`, in [0, π]: π/2 − asin x, with [`asin`]'s clamping of the input and
/// its reduction, so that near x = ±1 it is 2·asin√((1 ∓ x)/2) (f32) or √(2(1 ∓ x))·(1 + R/S)
/// (f64) with no cancellation.
///
/// Measured error on [−1, 1] (every exponent, both signs, dense over ±[0.45, 0.75] and near
/// ±1): f32 at most 1.15 ulp, f64 at most 1 ulp. acos(1) = 0, acos(−1) = π rounded.
#[inline(always)]
pub fn acos<T: Real>(x: T) -> T {
    let x = clamp_keep_nan(x, T::splat(-1.0), T::splat(1.0));
    let (m, c, u, w) = asin_parts(x);
    let neg = x.lt(T::splat(0.0));
    // π/2 − (±(m·π/4 + c·v)) = (2 ∓ m)·π/4 ∓ c·v.
    let m = T::splat(2.0) - negate_where(neg, m);
    quarter_turns(m, negate_where(!neg, c), u, w)
}

/// e^(x + tail) for a small `tail` (|tail| ≪ 1, folded in after the reduction; 0 for
/// plain [`exp`]).
#[inline(always)]
fn exp_with_tail<T: Real>(x: T, tail: T) -> T {
    let x = clamp_keep_nan(x, k::<T>(-104.0, -746.0), k::<T>(89.0, 710.0));
    let n = x
        .mul_add(
            k::<T>(core::f32::consts::LOG2_E, core::f64::consts::LOG2_E),
            T::splat(0.5),
        )
        .floor();
    // ln 2 = hi + lo with a short hi, so n·hi and x − n·hi are exact.
    let r = n.mul_add(k::<T>(-0.693_359_4, -0.693_145_751_953_125), x);
    let r = n.mul_add(k::<T>(2.121_944_4e-4, -1.428_606_820_309_417_3e-6), r) + tail;
    let y = if T::F64 {
        let d = T::splat_f64;
        // Cephes exp: e^r = 1 + 2·r·P(r²)/(Q(r²) − r·P(r²)), Padé of degree 2/3.
        let rr = r * r;
        let p = rr.mul_add(d(1.261_771_930_748_105_8e-4), d(3.029_944_077_074_419_5e-2));
        let p = r * rr.mul_add(p, d(1.0));
        let q = rr.mul_add(d(3.001_985_051_386_644_6e-6), d(2.524_483_403_496_841e-3));
        let q = rr.mul_add(q, d(2.272_655_482_081_550_3e-1));
        let q = rr.mul_add(q, d(2.0));
        d(2.0).mul_add(p / (q - p), d(1.0))
    } else {
        let c = T::splat;
        // Cephes expf: e^r = 1 + r + r²·P(r), P of degree 5.
        let p = r.mul_add(c(1.987_569_1e-4), c(1.398_199_9e-3));
        let p = r.mul_add(p, c(8.333_452e-3));
        let p = r.mul_add(p, c(4.166_579_6e-2));
        let p = r.mul_add(p, c(1.666_666_6e-1));
        let p = r.mul_add(p, c(0.5));
        p.mul_add(r * r, r) + c(1.0)
    };
    // y·2ⁿ in two steps, y·2^(n − s) exactly and then ·2ˢ, so that 2^(n − s) stays normal
    // while the one rounding happens where the result overflows or becomes subnormal.
    let (step, far, near) = if T::F64 {
        (
            T::splat_f64(512.0),
            T::splat_f64(f64::from_bits(0x5ff0_0000_0000_0000)),
            T::splat_f64(f64::from_bits(0x1ff0_0000_0000_0000)),
        )
    } else {
        (
            T::splat(64.0),
            T::splat(f32::from_bits(0x5f80_0000)),
            T::splat(f32::from_bits(0x1f80_0000)),
        )
    };
    let up = n.ge(step);
    let down = n.le(-step);
    let zero = T::splat(0.0);
    let s = T::select(up, step, T::select(down, -step, zero));
    let scale = T::select(up, far, T::select(down, near, T::splat(1.0)));
    (y * (n - s).exp2_int()) * scale
}

/// The exponential e^x.
///
/// Method: n = round(x·log₂e) (as ⌊x·log₂e + ½⌋), r = x − n·ln 2 with ln 2 in two parts
/// (Cody–Waite; the Cephes constants), e^r from Cephes — `expf`'s degree-5 polynomial on
/// f32 lanes, `exp`'s degree 2/3 Padé form on f64 lanes — and then ·2ⁿ, built with
/// [`Real::exp2_int`] in two exact steps so that the only rounding is the final one.
///
/// x is first clamped to [−104, 89] (f32) or [−746, 710] (f64): beyond those e^x rounds to
/// 0 or overflows to +∞, which is what comes out; results between the normal range and 0
/// are subnormal, correctly scaled. NaN gives NaN, −∞ gives 0, +∞ gives +∞.
///
/// Measured error over the whole range (every exponent of x, both signs, and a dense
/// uniform sweep up to the underflow limit, subnormal results included): f32 at most
/// 0.99 ulp, f64 at most 2 ulp.
#[inline(always)]
pub fn exp<T: Real>(x: T) -> T {
    exp_with_tail(x, T::splat(0.0))
}

/// `r` where `big` is set, else `p`, as f64 lanes. A function, not a closure: a closure
/// would be compiled on its own, without the entry point's vector instructions.
#[inline(always)]
fn pick<T: Real>(big: T::Mask, r: f64, p: f64) -> T {
    T::select(big, T::splat_f64(r), T::splat_f64(p))
}

/// Veltkamp's split of an f64 lane into a high half of 26 bits and the rest.
#[inline(always)]
fn veltkamp<T: Real>(v: T) -> (T, T) {
    let t = v * T::splat_f64(134_217_729.0);
    let hi = t - (t - v);
    (hi, v - hi)
}

/// a·b − p exactly, for p the rounded a·b, |a| and |b| far below the overflow range:
/// one fused multiply-add on f32 lanes, Dekker's product by Veltkamp splitting on f64
/// lanes (whose multiply-add is unfused).
#[inline(always)]
fn product_error<T: Real>(a: T, b: T, p: T) -> T {
    if T::F64 {
        let (ah, al) = veltkamp(a);
        let (bh, bl) = veltkamp(b);
        ((ah.mul_add(bh, -p) + ah * bl) + al * bh) + al * bl
    } else {
        a.mul_add(b, -p)
    }
}

/// x^y for x ≥ 0: e^(y·ln x).
///
/// Method: ln x from [`Real::ln`] (subnormal x scaled by 2²⁴ or 2⁵⁴ first, and the scale's
/// logarithm subtracted), the product y·ln x together with its rounding error (which is
/// folded into [`exp`]'s reduction), then [`exp`]. pow(0, y) is 0 for y > 0, +∞ for y < 0
/// and 1 for y = 0; pow(+∞, y) is +∞, 0 or 1 likewise; pow(x, 0) = 1; NaN in either gives
/// NaN, except pow(NaN, 0) = 1. A negative x is outside the domain: it gives pow(|x|, y).
///
/// The error grows with |y·ln x|, as the logarithm's error (an ulp or so of ln x) is
/// multiplied by y and becomes a relative error of the result. Measured over x of every
/// exponent and y up to overflow: f32 at most 1.56 ulp where |y·ln x| ≤ 1 and at most
/// 1.4·(1 + |y·ln x|) ulp anywhere; f64 at most 2 ulp and 1.04·(1 + |y·ln x|) ulp. For
/// r^p with r ∈ [½, 2] and p ∈ [2, 16], as in a Mandelbulb: 9.5 ulp (f32), 10 ulp (f64).
/// pow(2, 10) is 1024 exactly on f32 lanes and one ulp below it on f64 lanes (ln 2
/// rounded to a double, times 10).
#[inline(always)]
pub fn pow<T: Real>(x: T, y: T) -> T {
    let zero = T::splat(0.0);
    let one = T::splat(1.0);
    let ax = x.abs();
    let tiny = ax.lt(k::<T>(f32::MIN_POSITIVE, f64::MIN_POSITIVE));
    let xs = T::select(
        tiny,
        ax * k::<T>(16_777_216.0, 18_014_398_509_481_984.0),
        ax,
    );
    let e = T::select(tiny, k::<T>(-24.0, -54.0), zero);
    let l = e.mul_add(
        k::<T>(0.693_359_4, 0.693_359_375),
        e.mul_add(
            k::<T>(-2.121_944_4e-4, -2.121_944_400_546_905_8e-4),
            xs.ln(),
        ),
    );
    let p = y * l;
    // The product's rounding error, wherever the product is in exp's range and y can be
    // split without overflow (elsewhere exp saturates and the error does not matter).
    let splittable = p.abs().le(T::splat(2048.0)) & y.abs().le(k::<T>(1e30, 1e300));
    let tail = T::select(splittable, product_error(y, l, p), zero);
    let r = exp_with_tail(p, tail);
    // 0, +∞ and NaN bases.
    let regular = zero.lt(ax) & ax.le(k::<T>(f32::MAX, f64::MAX));
    let inf = k::<T>(f32::INFINITY, f64::INFINITY);
    let inv = T::select(ax.le(zero), inf, T::select(ax.ge(inf), zero, ax));
    let special = T::select(
        y.gt(zero),
        ax,
        T::select(y.lt(zero), inv, y.mul_add(zero, one)),
    );
    T::select(regular, r, special)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::Mask;
    use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign};

    // ---- Error measures ----------------------------------------------------------------

    /// The f32 spacing at |v| (subnormal spacing below the normal range).
    fn spacing_f32(v: f64) -> f64 {
        let a = v.abs().min(f32::MAX as f64);
        let e = if a == 0.0 {
            -126
        } else {
            (a.log2().floor() as i32).max(-126)
        };
        // log2 may land one off at exact powers of two; correct it.
        let e = if 2f64.powi(e) > a && e > -126 {
            e - 1
        } else {
            e
        };
        2f64.powi(e - 23)
    }

    /// Error of an f32 result against the f64 reference, in f32 ulps at the reference.
    fn ulps_f32(got: f32, want: f64) -> f64 {
        if got.is_nan() || want.is_nan() {
            return if got.is_nan() && want.is_nan() {
                0.0
            } else {
                f64::INFINITY
            };
        }
        let rounded = want as f32;
        if rounded.is_infinite() || got.is_infinite() {
            return if got == rounded { 0.0 } else { f64::INFINITY };
        }
        (got as f64 - want).abs() / spacing_f32(want)
    }

    /// Distance in representable doubles between `got` and `want` (±0 equal).
    fn ulps_f64(got: f64, want: f64) -> f64 {
        if got.is_nan() || want.is_nan() {
            return if got.is_nan() && want.is_nan() {
                0.0
            } else {
                f64::INFINITY
            };
        }
        if got == want {
            return 0.0;
        }
        let ordered = |v: f64| {
            let b = v.to_bits() as i64;
            if b < 0 { i64::MIN - b } else { b }
        };
        (ordered(got) as i128 - ordered(want) as i128).unsigned_abs() as f64
    }

    /// The largest error seen and where.
    #[derive(Clone, Copy, Debug)]
    struct Worst {
        ulps: f64,
        at: f64,
        at2: f64,
    }

    impl Worst {
        fn new() -> Self {
            Self {
                ulps: 0.0,
                at: 0.0,
                at2: 0.0,
            }
        }
        fn see(&mut self, ulps: f64, at: f64, at2: f64) {
            if ulps > self.ulps || ulps.is_nan() {
                *self = Self { ulps, at, at2 };
            }
        }
    }

    /// Slack added to the f64 bounds, which count doubles from the platform library's
    /// result: that library may itself round the other way in the last bit elsewhere. The
    /// figures in the documentation are the measured ones (glibc), without it.
    const LIBM: f64 = 1.0;

    /// Prints the largest error and checks it against the bound measured.
    fn report(name: &str, w: Worst, bound: f64, points: usize) {
        println!(
            "{name}: max {:.3} ulp over {points} points (at {:e}, {:e}); bound {bound}",
            w.ulps, w.at, w.at2
        );
        assert!(
            w.ulps <= bound,
            "{name}: {:.3} ulp at {:e}, {:e}",
            w.ulps,
            w.at,
            w.at2
        );
    }

    // ---- Argument sets -----------------------------------------------------------------

    /// f32 values in [lo, hi] (both > 0) spaced evenly in bit pattern: every exponent,
    /// `count` points in all.
    fn f32_by_bits(lo: f32, hi: f32, count: u32) -> impl Iterator<Item = f32> {
        let (a, b) = (lo.to_bits(), hi.to_bits());
        let step = ((b - a) / count).max(1);
        (a..=b).step_by(step as usize).map(f32::from_bits)
    }

    /// f64 values in [lo, hi] (both > 0) spaced evenly in bit pattern.
    fn f64_by_bits(lo: f64, hi: f64, count: u64) -> impl Iterator<Item = f64> {
        let (a, b) = (lo.to_bits(), hi.to_bits());
        let step = ((b - a) / count).max(1);
        (a..=b).step_by(step as usize).map(f64::from_bits)
    }

    /// `count` evenly spaced values over [−span, span].
    fn uniform(span: f64, count: usize) -> impl Iterator<Item = f64> {
        (0..=count).map(move |i| -span + 2.0 * span * i as f64 / count as f64)
    }

    /// A small deterministic generator (SplitMix64) for scattered samples.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        /// Uniform in [0, 1).
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Floats nearest to k·π/2 for 1 ≤ k ≤ kmax, and `around` neighbours each side: the
    /// arguments where the reduction cancels most.
    fn near_pio2_f32(kmax: u32, around: i32) -> Vec<f32> {
        let mut v = Vec::new();
        for kk in 1..=kmax {
            let c = (kk as f64 * core::f64::consts::FRAC_PI_2) as f32;
            for d in -around..=around {
                let x = f32::from_bits((c.to_bits() as i32 + d) as u32);
                v.push(x);
                v.push(-x);
            }
        }
        v
    }

    /// Doubles nearest to k·π/2 (from π/2 in two parts) for 1 ≤ k ≤ kmax, with neighbours.
    fn near_pio2_f64(kmax: u32, around: i64) -> Vec<f64> {
        let hi = core::f64::consts::FRAC_PI_2;
        let lo = 6.123_233_995_736_766e-17;
        let mut v = Vec::new();
        for kk in 1..=kmax {
            let kf = kk as f64;
            // k·hi exactly as hi_p + err, then add k·lo.
            let p = kf * hi;
            let err = product_error(kf, hi, p);
            let c = p + (err + kf * lo);
            for d in -around..=around {
                let x = f64::from_bits((c.to_bits() as i64 + d) as u64);
                v.push(x);
                v.push(-x);
            }
        }
        v
    }

    // ---- exp2_int --------------------------------------------------------------------------

    #[test]
    fn exp2_int_is_exact_in_range_and_saturates_outside() {
        for n in -126..=127 {
            assert_eq!(<f32 as Real>::exp2_int(n as f32), 2f32.powi(n), "2^{n}");
        }
        for n in -1022..=1023 {
            assert_eq!(<f64 as Real>::exp2_int(n as f64), 2f64.powi(n), "2^{n}");
        }
        assert_eq!(<f32 as Real>::exp2_int(128.0), f32::INFINITY);
        assert_eq!(<f32 as Real>::exp2_int(1e30), f32::INFINITY);
        assert_eq!(<f32 as Real>::exp2_int(-127.0), 0.0);
        assert_eq!(<f32 as Real>::exp2_int(f32::NEG_INFINITY), 0.0);
        assert_eq!(<f32 as Real>::exp2_int(3.7), 8.0);
        assert!(<f32 as Real>::exp2_int(f32::NAN).is_nan());
        assert_eq!(<f64 as Real>::exp2_int(1024.0), f64::INFINITY);
        assert_eq!(<f64 as Real>::exp2_int(-1023.0), 0.0);
        assert_eq!(<f64 as Real>::exp2_int(-2.5), 0.125);
        assert!(<f64 as Real>::exp2_int(f64::NAN).is_nan());
        // Through a many-lane type, lane by lane.
        let n = Lanes::<f32, 4>::from_lanes(|k| [-126.0, 0.0, 127.0, 200.0][k]);
        let p = n.exp2_int();
        assert_eq!(
            [p.0[0], p.0[1], p.0[2], p.0[3]],
            [2f32.powi(-126), 1.0, 2f32.powi(127), f32::INFINITY]
        );
        let n = Lanes::<f64, 4>::from_lanes_f64(|k| [-1022.0, -1.0, 1023.0, -5000.0][k]);
        let p = n.exp2_int();
        assert_eq!(
            [p.0[0], p.0[1], p.0[2], p.0[3]],
            [2f64.powi(-1022), 0.5, 2f64.powi(1023), 0.0]
        );
    }

    // ---- sin, cos --------------------------------------------------------------------------

    fn sin_cos_sweep_f32(span: f64, count: usize) -> (Worst, Worst, usize) {
        let (mut ws, mut wc) = (Worst::new(), Worst::new());
        let mut n = 0;
        let mut check = |x: f32| {
            let (s, c) = sin_cos(x);
            let xd = x as f64;
            ws.see(ulps_f32(s, xd.sin()), xd, 0.0);
            wc.see(ulps_f32(c, xd.cos()), xd, 0.0);
            n += 1;
        };
        for x in uniform(span, count) {
            check(x as f32);
        }
        // Every exponent from 1e-30 up to the span, both signs.
        for x in f32_by_bits(1e-30, span as f32, (count / 4) as u32) {
            check(x);
            check(-x);
        }
        let kmax = (span / core::f64::consts::FRAC_PI_2) as u32;
        for x in near_pio2_f32(kmax, 3) {
            check(x);
        }
        check(0.0);
        check(-0.0);
        (ws, wc, n)
    }

    #[test]
    fn sin_cos_f32_error_against_std() {
        let (ws, wc, n) = sin_cos_sweep_f32(1e4, 2_000_000);
        report("sin f32, |x| <= 1e4", ws, 1.52, n);
        report("cos f32, |x| <= 1e4", wc, 1.53, n);
        let (ws, wc, n) = sin_cos_sweep_f32(1e5, 400_000);
        report("sin f32, |x| <= 1e5", ws, 1.52, n);
        report("cos f32, |x| <= 1e5", wc, 1.53, n);
    }

    fn sin_cos_sweep_f64(span: f64, count: usize) -> (Worst, Worst, usize) {
        let (mut ws, mut wc) = (Worst::new(), Worst::new());
        let mut n = 0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            ws.see(ulps_f64(s, x.sin()), x, 0.0);
            wc.see(ulps_f64(c, x.cos()), x, 0.0);
            n += 1;
        };
        for x in uniform(span, count) {
            check(x);
        }
        for x in f64_by_bits(1e-300, span, (count / 4) as u64) {
            check(x);
            check(-x);
        }
        let kmax = (span / core::f64::consts::FRAC_PI_2) as u32;
        for x in near_pio2_f64(kmax, 3) {
            check(x);
        }
        check(0.0);
        check(-0.0);
        (ws, wc, n)
    }

    #[test]
    fn sin_cos_f64_error_against_std() {
        let (ws, wc, n) = sin_cos_sweep_f64(1e4, 2_000_000);
        report("sin f64, |x| <= 1e4", ws, 2.0 + LIBM, n);
        report("cos f64, |x| <= 1e4", wc, 2.0 + LIBM, n);
        let (ws, wc, n) = sin_cos_sweep_f64(1e5, 400_000);
        report("sin f64, |x| <= 1e5", ws, 2.0 + LIBM, n);
        report("cos f64, |x| <= 1e5", wc, 2.0 + LIBM, n);
    }

    #[test]
    fn sin_cos_identities() {
        let mut rng = Rng(7);
        for _ in 0..100_000 {
            let x = (rng.unit() * 2.0 - 1.0) * 1e4;
            let (s, c) = sin_cos(x as f32);
            assert!(
                (s.mul_add(s, c * c) - 1.0).abs() <= 3e-7,
                "f32 sin²+cos² at {x}"
            );
            let (s, c) = sin_cos(x);
            assert!(
                (s.mul_add(s, c * c) - 1.0).abs() <= 5e-16,
                "f64 sin²+cos² at {x}"
            );
            // Odd and even.
            assert_eq!(sin(-x), -sin(x));
            assert_eq!(cos(-x), cos(x));
        }
        assert_eq!(sin_cos(0.0f32), (0.0, 1.0));
        assert_eq!(sin_cos(0.0f64), (0.0, 1.0));
        assert_eq!(sin(1e-30f32), 1e-30);
        assert_eq!(sin(1e-300f64), 1e-300);
        assert_eq!(sin(core::f32::consts::FRAC_PI_2), 1.0);
        assert_eq!(sin(core::f64::consts::FRAC_PI_2), 1.0);
        assert_eq!(cos(core::f64::consts::PI), -1.0);
        assert!(sin(f32::INFINITY).is_nan() && cos(f64::NAN).is_nan());
    }

    // ---- atan, atan2 ----------------------------------------------------------------------

    #[test]
    fn atan_error_against_std() {
        let mut w32 = Worst::new();
        let mut n32 = 0;
        for x in f32_by_bits(1e-38, 3e38, 2_000_000) {
            for x in [x, -x] {
                w32.see(ulps_f32(atan(x), (x as f64).atan()), x as f64, 0.0);
                n32 += 1;
            }
        }
        for x in f32_by_bits(0.3, 3.0, 1_000_000) {
            w32.see(ulps_f32(atan(x), (x as f64).atan()), x as f64, 0.0);
            n32 += 1;
        }
        report("atan f32", w32, 2.05, n32);
        let mut w64 = Worst::new();
        let mut n64 = 0;
        for x in f64_by_bits(1e-300, 1e300, 2_000_000) {
            for x in [x, -x] {
                w64.see(ulps_f64(atan(x), x.atan()), x, 0.0);
                n64 += 1;
            }
        }
        for x in f64_by_bits(0.3, 3.0, 1_000_000) {
            w64.see(ulps_f64(atan(x), x.atan()), x, 0.0);
            n64 += 1;
        }
        report("atan f64", w64, 1.0 + LIBM, n64);
        assert_eq!(atan(f32::INFINITY), core::f32::consts::FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -core::f64::consts::FRAC_PI_2);
        assert_eq!(atan(1.0f64), core::f64::consts::FRAC_PI_4);
        assert!(atan(f32::NAN).is_nan());
    }

    /// Magnitudes for the atan2 grid: every decade, ratios near 1, and simple values.
    fn grid_magnitudes(decades: i32) -> Vec<f64> {
        let mut m = vec![1.0, 2.0, 0.5, 3.0, 1.0 + 1e-7, 1.0 - 1e-7];
        for e in -decades..=decades {
            for f in [1.0, 1.7, 2.9, 4.1, 6.3, 8.8] {
                m.push(f * 10f64.powi(e));
            }
        }
        m
    }

    #[test]
    fn atan2_error_against_std() {
        let mut rng = Rng(11);
        // f32: a grid over magnitudes and signs, axes and zeros, and a scatter.
        let mags = grid_magnitudes(30);
        let mut w32 = Worst::new();
        let mut n32 = 0;
        let mut check32 = |y: f32, x: f32, w: &mut Worst| {
            let want = (y as f64).atan2(x as f64);
            // −0 counts as +0 (documented): compare against the +0 reference.
            let want = if y == 0.0 { 0f64.atan2(x as f64) } else { want };
            let want = if y == 0.0 && x == 0.0 { 0.0 } else { want };
            w.see(ulps_f32(atan2(y, x), want), y as f64, x as f64);
            n32 += 1;
        };
        let mut vals: Vec<f32> = mags.iter().map(|&m| m as f32).collect();
        vals.push(0.0);
        for &a in &vals {
            for &b in &vals {
                for (sy, sx) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                    check32(sy * a, sx * b, &mut w32);
                }
            }
        }
        for _ in 0..1_000_000 {
            let y = ((rng.unit() * 2.0 - 1.0) * 10f64.powf(rng.unit() * 8.0 - 4.0)) as f32;
            let x = ((rng.unit() * 2.0 - 1.0) * 10f64.powf(rng.unit() * 8.0 - 4.0)) as f32;
            check32(y, x, &mut w32);
        }
        report("atan2 f32", w32, 1.95, n32);
        let mags = grid_magnitudes(300);
        let mut w64 = Worst::new();
        let mut n64 = 0;
        let mut check64 = |y: f64, x: f64, w: &mut Worst| {
            let want = if y == 0.0 { 0f64.atan2(x) } else { y.atan2(x) };
            let want = if y == 0.0 && x == 0.0 { 0.0 } else { want };
            w.see(ulps_f64(atan2(y, x), want), y, x);
            n64 += 1;
        };
        let mut vals = mags.clone();
        vals.push(0.0);
        let stride = vals.len() / 400 + 1;
        for &a in vals.iter().step_by(stride) {
            for &b in &vals {
                for (sy, sx) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                    check64(sy * a, sx * b, &mut w64);
                    check64(sy * b, sx * a, &mut w64);
                }
            }
        }
        for _ in 0..1_000_000 {
            let y = (rng.unit() * 2.0 - 1.0) * 10f64.powf(rng.unit() * 8.0 - 4.0);
            let x = (rng.unit() * 2.0 - 1.0) * 10f64.powf(rng.unit() * 8.0 - 4.0);
            check64(y, x, &mut w64);
        }
        report("atan2 f64", w64, 1.0 + LIBM, n64);
    }

    #[test]
    fn atan2_quadrants_signs_and_specials() {
        use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};
        assert_eq!(atan2(0.0f32, 0.0), 0.0);
        assert_eq!(atan2(-0.0f32, -0.0), 0.0);
        assert_eq!(atan2(0.0f64, 0.0), 0.0);
        assert_eq!(atan2(1.0f32, 0.0), FRAC_PI_2);
        assert_eq!(atan2(-1.0f32, 0.0), -FRAC_PI_2);
        assert_eq!(atan2(0.0f32, -1.0), PI);
        assert_eq!(atan2(0.0f32, 1.0), 0.0);
        assert_eq!(atan2(1.0f32, 1.0), FRAC_PI_4);
        assert_eq!(atan2(1.0f32, -1.0), 3.0 * FRAC_PI_4);
        assert_eq!(atan2(-1.0f32, -1.0), -3.0 * FRAC_PI_4);
        assert_eq!(atan2(-1.0f64, 1.0), -core::f64::consts::FRAC_PI_4);
        assert_eq!(atan2(1.0f64, -1e-300), core::f64::consts::FRAC_PI_2);
        for (y, x, lo, hi) in [
            (1.0, 2.0, 0.0, FRAC_PI_2),
            (1.0, -2.0, FRAC_PI_2, PI),
            (-1.0, -2.0, -PI, -FRAC_PI_2),
            (-1.0, 2.0, -FRAC_PI_2, 0.0),
        ] {
            let a = atan2(y, x);
            assert!(lo < a && a < hi, "atan2({y}, {x}) = {a}");
            assert!(
                lo < atan2(y as f64, x as f64) as f32 && (atan2(y as f64, x as f64) as f32) < hi
            );
        }
        // Finite for every finite input, extremes included.
        for y in [f32::MAX, -f32::MAX, f32::MIN_POSITIVE, 1e-45, 0.0, 1.0] {
            for x in [f32::MAX, -f32::MAX, f32::MIN_POSITIVE, -1e-45, 0.0, 1.0] {
                assert!(atan2(y, x).is_finite(), "atan2({y}, {x})");
                assert!(atan2(y as f64, x as f64).is_finite());
            }
        }
        assert!((atan2(f32::MAX, f32::MAX) - FRAC_PI_4).abs() <= 0.0);
        assert!((atan2(f64::MAX, 0.5 * f64::MAX) - 2f64.atan()).abs() <= 2e-16);
        assert!(atan2(f32::NAN, 1.0).is_nan() && atan2(1.0f64, f64::NAN).is_nan());
    }

    // ---- asin, acos -----------------------------------------------------------------------

    #[test]
    fn asin_acos_error_against_std() {
        let (mut ws, mut wc) = (Worst::new(), Worst::new());
        let mut n32 = 0;
        let mut check32 = |x: f32, ws: &mut Worst, wc: &mut Worst| {
            ws.see(ulps_f32(asin(x), (x as f64).asin()), x as f64, 0.0);
            wc.see(ulps_f32(acos(x), (x as f64).acos()), x as f64, 0.0);
            n32 += 1;
        };
        for x in f32_by_bits(1e-38, 1.0, 1_000_000) {
            check32(x, &mut ws, &mut wc);
            check32(-x, &mut ws, &mut wc);
        }
        // Around ½ (the switch of reduction) and near 1, densely.
        for x in f32_by_bits(0.45, 0.75, 1_000_000).chain(f32_by_bits(0.99, 1.0, 300_000)) {
            check32(x, &mut ws, &mut wc);
            check32(-x, &mut ws, &mut wc);
        }
        check32(0.0, &mut ws, &mut wc);
        report("asin f32", ws, 1.18, n32);
        report("acos f32", wc, 1.15, n32);
        let (mut ws, mut wc) = (Worst::new(), Worst::new());
        let mut n64 = 0;
        let mut check64 = |x: f64, ws: &mut Worst, wc: &mut Worst| {
            ws.see(ulps_f64(asin(x), x.asin()), x, 0.0);
            wc.see(ulps_f64(acos(x), x.acos()), x, 0.0);
            n64 += 1;
        };
        for x in f64_by_bits(1e-300, 1.0, 1_000_000) {
            check64(x, &mut ws, &mut wc);
            check64(-x, &mut ws, &mut wc);
        }
        for x in f64_by_bits(0.45, 0.75, 1_000_000).chain(f64_by_bits(0.99, 1.0, 300_000)) {
            check64(x, &mut ws, &mut wc);
            check64(-x, &mut ws, &mut wc);
        }
        check64(0.0, &mut ws, &mut wc);
        report("asin f64", ws, 1.0 + LIBM, n64);
        report("acos f64", wc, 1.0 + LIBM, n64);
    }

    #[test]
    fn asin_acos_ends_and_clamping() {
        use core::f32::consts::{FRAC_PI_2, PI};
        assert_eq!(asin(1.0f32), FRAC_PI_2);
        assert_eq!(asin(-1.0f32), -FRAC_PI_2);
        assert_eq!(asin(1.0f64), core::f64::consts::FRAC_PI_2);
        assert_eq!(asin(-1.0f64), -core::f64::consts::FRAC_PI_2);
        assert_eq!(acos(1.0f32), 0.0);
        assert_eq!(acos(-1.0f32), PI);
        assert_eq!(acos(-1.0f64), core::f64::consts::PI);
        assert_eq!(acos(0.0f64), core::f64::consts::FRAC_PI_2);
        assert_eq!(asin(0.0f32), 0.0);
        // Slightly outside [−1, 1], as z/r may round: the ends.
        assert_eq!(asin(1.000_000_1f32), FRAC_PI_2);
        assert_eq!(acos(-1.000_000_1f32), PI);
        assert_eq!(acos(1.0 + f64::EPSILON), 0.0);
        assert_eq!(asin(-3.0f64), -core::f64::consts::FRAC_PI_2);
        assert!(asin(f32::NAN).is_nan() && acos(f64::NAN).is_nan());
        // asin and acos add up to π/2.
        let mut rng = Rng(5);
        for _ in 0..100_000 {
            let x = rng.unit() * 2.0 - 1.0;
            assert!((asin(x) + acos(x) - core::f64::consts::FRAC_PI_2).abs() <= 4.5e-16);
            let x = x as f32;
            let sum = asin(x) as f64 + acos(x) as f64;
            assert!(
                (sum - core::f64::consts::FRAC_PI_2).abs() <= 2.4e-7,
                "f32 at {x}"
            );
        }
    }

    // ---- exp -------------------------------------------------------------------------------

    #[test]
    fn exp_error_against_std() {
        let mut w32 = Worst::new();
        let mut n32 = 0;
        for x in f32_by_bits(1e-30, 110.0, 2_000_000) {
            for x in [x, -x] {
                w32.see(ulps_f32(exp(x), (x as f64).exp()), x as f64, 0.0);
                n32 += 1;
            }
        }
        for x in uniform(104.0, 1_000_000) {
            let x = x as f32;
            w32.see(ulps_f32(exp(x), (x as f64).exp()), x as f64, 0.0);
            n32 += 1;
        }
        report("exp f32", w32, 0.99, n32);
        let mut w64 = Worst::new();
        let mut n64 = 0;
        for x in f64_by_bits(1e-300, 750.0, 2_000_000) {
            for x in [x, -x] {
                w64.see(ulps_f64(exp(x), x.exp()), x, 0.0);
                n64 += 1;
            }
        }
        for x in uniform(745.0, 1_000_000) {
            w64.see(ulps_f64(exp(x), x.exp()), x, 0.0);
            n64 += 1;
        }
        report("exp f64", w64, 2.0 + LIBM, n64);
    }

    #[test]
    fn exp_ends_and_identities() {
        assert_eq!(exp(0.0f32), 1.0);
        assert_eq!(exp(0.0f64), 1.0);
        assert_eq!(exp(-0.0f64), 1.0);
        assert!(ulps_f64(exp(1.0f64), core::f64::consts::E) <= 1.0);
        assert!(ulps_f32(exp(1.0f32), core::f64::consts::E) <= 1.0);
        assert_eq!(exp(89.0f32), f32::INFINITY);
        assert_eq!(exp(1e30f32), f32::INFINITY);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(-104.0f32), 0.0);
        assert_eq!(exp(f32::NEG_INFINITY), 0.0);
        assert_eq!(exp(-1e300f64), 0.0);
        assert!(exp(f32::NAN).is_nan() && exp(f64::NAN).is_nan());
        // The largest finite results and the smallest subnormal ones.
        assert_eq!(exp(88.72283f32), (88.72283f32 as f64).exp() as f32);
        assert!(exp(709.78f64).is_finite());
        assert!(ulps_f32(exp(-103.0f32), (-103.0f64).exp()) <= 0.5);
        assert!(exp(-745.0f64) > 0.0);
        // e^a·e^b ≈ e^(a+b).
        let mut rng = Rng(3);
        for _ in 0..100_000 {
            let (a, b) = (rng.unit() * 40.0 - 20.0, rng.unit() * 40.0 - 20.0);
            let rel = (exp(a) * exp(b) / exp(a + b) - 1.0).abs();
            assert!(rel <= 1e-14, "exp({a})·exp({b})");
        }
    }

    // ---- pow -------------------------------------------------------------------------------

    #[test]
    fn pow_error_against_std() {
        let mut rng = Rng(17);
        // The error grows with |y·ln x|: kept are the largest error where |y·ln x| ≤ 1,
        // the largest ulps/(1 + |y·ln x|) anywhere, and the largest error in the
        // Mandelbulb's use, r^p for r in [0.5, 2] and p in [2, 16].
        let (mut near32, mut rate32, mut bulb32) = (Worst::new(), Worst::new(), Worst::new());
        let (mut near64, mut rate64, mut bulb64) = (Worst::new(), Worst::new(), Worst::new());
        let mut n = 0;
        for _ in 0..600_000 {
            // x over every exponent, subnormals included; y so the result stays finite.
            let x = 2f64.powf(rng.unit() * 300.0 - 170.0);
            let limit = 87.0 / x.ln().abs().max(1e-3);
            let y = (rng.unit() * 2.0 - 1.0) * limit.min(64.0) * rng.unit();
            let (x32, y32) = (x as f32, y as f32);
            if x32 > 0.0 {
                let want = (x32 as f64).powf(y32 as f64);
                let t = (y32 as f64 * (x32 as f64).ln()).abs();
                let e = ulps_f32(pow(x32, y32), want);
                if t <= 1.0 {
                    near32.see(e, x32 as f64, y32 as f64);
                }
                rate32.see(e / (1.0 + t), x32 as f64, y32 as f64);
            }
            let x = 2f64.powf(rng.unit() * 2090.0 - 1070.0);
            let limit = 700.0 / x.ln().abs().max(1e-3);
            let y = (rng.unit() * 2.0 - 1.0) * limit.min(512.0) * rng.unit();
            let t = (y * x.ln()).abs();
            let e = ulps_f64(pow(x, y), x.powf(y));
            if t <= 1.0 {
                near64.see(e, x, y);
            }
            rate64.see(e / (1.0 + t), x, y);
            n += 1;
        }
        for _ in 0..200_000 {
            let r = 0.5 + rng.unit() * 1.5;
            let p = 2.0 + rng.unit() * 14.0;
            let (r32, p32) = (r as f32, p as f32);
            let want = (r32 as f64).powf(p32 as f64);
            bulb32.see(ulps_f32(pow(r32, p32), want), r32 as f64, p32 as f64);
            bulb64.see(ulps_f64(pow(r, p), r.powf(p)), r, p);
        }
        report("pow f32, |y ln x| <= 1", near32, 1.56, n);
        report("pow f32, ulps / (1 + |y ln x|)", rate32, 1.4, n);
        report(
            "pow f32, r^p, r in [0.5, 2], p in [2, 16]",
            bulb32,
            9.5,
            200_000,
        );
        report("pow f64, |y ln x| <= 1", near64, 2.0 + LIBM, n);
        report("pow f64, ulps / (1 + |y ln x|)", rate64, 1.04, n);
        report(
            "pow f64, r^p, r in [0.5, 2], p in [2, 16]",
            bulb64,
            10.0 + LIBM,
            200_000,
        );
    }

    #[test]
    fn pow_identities_and_specials() {
        assert_eq!(pow(2.0f32, 10.0), 1024.0);
        // One ulp of 1024 below it (two doubles, as their spacing halves below 1024): ln 2
        // rounded to a double, times 10.
        assert!(ulps_f64(pow(2.0f64, 10.0), 1024.0) <= 2.0);
        assert_eq!(pow(2.0f64, -3.0), 0.125);
        assert!(ulps_f64(pow(10.0f64, 2.0), 100.0) <= 4.0);
        assert!(ulps_f32(pow(10.0f32, 2.0), 100.0) <= 2.0);
        assert_eq!(pow(0.0f32, 2.5), 0.0);
        assert_eq!(pow(0.0f64, 8.0), 0.0);
        assert_eq!(pow(0.0f32, 0.0), 1.0);
        assert_eq!(pow(0.0f64, -1.0), f64::INFINITY);
        assert_eq!(pow(f32::INFINITY, 2.0), f32::INFINITY);
        assert_eq!(pow(f64::INFINITY, -2.0), 0.0);
        assert_eq!(pow(7.0f32, 0.0), 1.0);
        assert_eq!(pow(1.0f64, 1e300), 1.0);
        assert!(pow(f32::NAN, 2.0).is_nan() && pow(2.0f64, f64::NAN).is_nan());
        assert_eq!(pow(f64::NAN, 0.0), 1.0);
        assert_eq!(pow(10.0f32, 50.0), f32::INFINITY);
        assert_eq!(pow(10.0f32, -50.0), 0.0);
        // pow(x, 1) ≈ x and pow(x, ½) ≈ √x over every exponent (subnormal x included),
        // within the error bound of pow: the logarithm's error grows with |ln x|.
        let (mut one32, mut half32, mut one64, mut half64) = (0f64, 0f64, 0f64, 0f64);
        for x in f32_by_bits(1e-44, 3e38, 200_000) {
            let l = (x as f64).ln().abs();
            one32 = one32.max(ulps_f32(pow(x, 1.0), x as f64) / (1.0 + l));
            half32 = half32.max(ulps_f32(pow(x, 0.5), (x as f64).sqrt()) / (1.0 + 0.5 * l));
        }
        for x in f64_by_bits(1e-320, 1e308, 200_000) {
            let l = x.ln().abs();
            one64 = one64.max(ulps_f64(pow(x, 1.0), x) / (1.0 + l));
            half64 = half64.max(ulps_f64(pow(x, 0.5), x.sqrt()) / (1.0 + 0.5 * l));
        }
        println!(
            "pow(x, 1) vs x: {one32:.3} (f32), {one64:.3} (f64) ulp per 1 + |ln x|; \
             pow(x, 1/2) vs sqrt: {half32:.3} (f32), {half64:.3} (f64) per 1 + |ln x|/2"
        );
        assert!(one32 <= 1.4 && half32 <= 1.4 && one64 <= 1.1 && half64 <= 1.1);
        assert_eq!(pow(4.0f32, 0.5), 2.0);
        assert_eq!(pow(1.0f32, 7.3), 1.0);
    }

    // ---- Many lanes give the bits of one ----------------------------------------------------

    /// N lanes of a scalar lane type, each operation lane by lane: the default
    /// [`Real::exp2_int`] and everything generic run on it as on a packet.
    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Lanes<S, const N: usize>([S; N]);

    #[derive(Clone, Copy, Debug)]
    struct LaneMask<const N: usize>([bool; N]);

    impl<const N: usize> BitAnd for LaneMask<N> {
        type Output = Self;
        fn bitand(self, o: Self) -> Self {
            LaneMask(core::array::from_fn(|k| self.0[k] & o.0[k]))
        }
    }
    impl<const N: usize> BitOr for LaneMask<N> {
        type Output = Self;
        fn bitor(self, o: Self) -> Self {
            LaneMask(core::array::from_fn(|k| self.0[k] | o.0[k]))
        }
    }
    impl<const N: usize> Not for LaneMask<N> {
        type Output = Self;
        fn not(self) -> Self {
            LaneMask(core::array::from_fn(|k| !self.0[k]))
        }
    }
    impl<const N: usize> Mask for LaneMask<N> {
        const LANES: usize = N;
        fn splat(value: bool) -> Self {
            LaneMask([value; N])
        }
        fn any(self) -> bool {
            self.0.iter().any(|&b| b)
        }
        fn all(self) -> bool {
            self.0.iter().all(|&b| b)
        }
        fn lane(self, k: usize) -> bool {
            self.0[k]
        }
    }

    macro_rules! lanewise_op {
        ($tr:ident, $f:ident, $assign:ident, $fa:ident) => {
            impl<S: Real<Mask = bool>, const N: usize> $tr for Lanes<S, N> {
                type Output = Self;
                fn $f(self, o: Self) -> Self {
                    Lanes(core::array::from_fn(|k| self.0[k].$f(o.0[k])))
                }
            }
            impl<S: Real<Mask = bool>, const N: usize> $assign for Lanes<S, N> {
                fn $fa(&mut self, o: Self) {
                    *self = $tr::$f(*self, o);
                }
            }
        };
    }
    lanewise_op!(Add, add, AddAssign, add_assign);
    lanewise_op!(Sub, sub, SubAssign, sub_assign);
    lanewise_op!(Mul, mul, MulAssign, mul_assign);

    impl<S: Real<Mask = bool>, const N: usize> Div for Lanes<S, N> {
        type Output = Self;
        fn div(self, o: Self) -> Self {
            Lanes(core::array::from_fn(|k| self.0[k] / o.0[k]))
        }
    }
    impl<S: Real<Mask = bool>, const N: usize> Neg for Lanes<S, N> {
        type Output = Self;
        fn neg(self) -> Self {
            Lanes(core::array::from_fn(|k| -self.0[k]))
        }
    }

    impl<S: Real<Mask = bool>, const N: usize> Real for Lanes<S, N> {
        type Mask = LaneMask<N>;
        const LANES: usize = N;
        const F64: bool = S::F64;
        fn splat(v: f32) -> Self {
            Lanes([S::splat(v); N])
        }
        fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
            Lanes(core::array::from_fn(|k| S::splat(f(k))))
        }
        fn lane(self, k: usize) -> f32 {
            self.0[k].lane(0)
        }
        fn from_lanes_f64(mut f: impl FnMut(usize) -> f64) -> Self {
            Lanes(core::array::from_fn(|k| S::splat_f64(f(k))))
        }
        fn lane_f64(self, k: usize) -> f64 {
            self.0[k].lane_f64(0)
        }
        fn splat_f64(v: f64) -> Self {
            Lanes([S::splat_f64(v); N])
        }
        fn sqrt(self) -> Self {
            Lanes(self.0.map(S::sqrt))
        }
        fn ln(self) -> Self {
            Lanes(self.0.map(S::ln))
        }
        fn abs(self) -> Self {
            Lanes(self.0.map(S::abs))
        }
        fn floor(self) -> Self {
            Lanes(self.0.map(S::floor))
        }
        fn min(self, o: Self) -> Self {
            Lanes(core::array::from_fn(|k| self.0[k].min(o.0[k])))
        }
        fn max(self, o: Self) -> Self {
            Lanes(core::array::from_fn(|k| self.0[k].max(o.0[k])))
        }
        fn mul_add(self, a: Self, b: Self) -> Self {
            Lanes(core::array::from_fn(|k| self.0[k].mul_add(a.0[k], b.0[k])))
        }
        fn lt(self, o: Self) -> LaneMask<N> {
            LaneMask(core::array::from_fn(|k| self.0[k].lt(o.0[k])))
        }
        fn le(self, o: Self) -> LaneMask<N> {
            LaneMask(core::array::from_fn(|k| self.0[k].le(o.0[k])))
        }
        fn select(m: LaneMask<N>, a: Self, b: Self) -> Self {
            Lanes(core::array::from_fn(|k| S::select(m.0[k], a.0[k], b.0[k])))
        }
    }

    /// A function's name, its result on the lanes, and its scalar form.
    type Check<P, F> = (&'static str, P, F);
    /// A function of one lane value.
    type Unary<S> = fn(S) -> S;
    /// A function of two lane values.
    type Binary<S> = fn(S, S) -> S;

    /// Every function on the lane type `P` gives, lane for lane, the bits of the scalar
    /// lane type `S` (compared through `lane_f64`, exact for both precisions).
    fn lanes_match_scalar<S: Real<Mask = bool>, P: Real>(args: &[S]) {
        let n = P::LANES;
        for chunk in args.chunks_exact(n) {
            let v = P::from_lanes_f64(|k| chunk[k].lane_f64(0));
            let w = P::from_lanes_f64(|k| chunk[n - 1 - k].lane_f64(0));
            let one_arg: [Check<P, Unary<S>>; 8] = [
                ("sin", sin(v), sin),
                ("cos", cos(v), cos),
                ("atan", atan(v), atan),
                ("asin", asin(v), asin),
                ("acos", acos(v), acos),
                ("exp", exp(v), exp),
                ("exp2_int", v.floor().exp2_int(), |x| x.floor().exp2_int()),
                ("ln", v.abs().ln(), |x| x.abs().ln()),
            ];
            for (name, packed, scalar) in one_arg {
                for (k, &a) in chunk.iter().enumerate() {
                    let want = scalar(a).lane_f64(0).to_bits();
                    assert_eq!(packed.lane_f64(k).to_bits(), want, "{name}({a:?})");
                }
            }
            let two_arg: [Check<P, Binary<S>>; 2] =
                [("atan2", atan2(v, w), atan2), ("pow", pow(v, w), pow)];
            for (name, packed, scalar) in two_arg {
                for (k, (&a, &b)) in chunk.iter().zip(chunk.iter().rev()).enumerate() {
                    let want = scalar(a, b).lane_f64(0).to_bits();
                    assert_eq!(packed.lane_f64(k).to_bits(), want, "{name}({a:?}, {b:?})");
                }
            }
        }
    }

    #[test]
    fn many_lanes_give_the_scalar_bits() {
        let mut rng = Rng(23);
        let mut args32 = vec![
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1.5,
            f32::MAX,
            f32::MIN_POSITIVE,
            1e-45,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            88.7,
            -103.5,
            1.000_000_1,
            core::f32::consts::FRAC_PI_2,
        ];
        let mut args64 = vec![
            0.0f64,
            -0.0,
            1.0,
            -1.0,
            0.625,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            709.7,
            -745.0,
            1.0 + f64::EPSILON,
            core::f64::consts::PI,
            2.0,
        ];
        for _ in 0..4_000 {
            let v = (rng.unit() * 2.0 - 1.0) * 10f64.powf(rng.unit() * 12.0 - 6.0);
            args32.push(v as f32);
            args64.push(v);
        }
        // The test lane type above, which runs the default `exp2_int` with many lanes.
        lanes_match_scalar::<f32, Lanes<f32, 8>>(&args32);
        lanes_match_scalar::<f32, Lanes<f32, 16>>(&args32);
        lanes_match_scalar::<f64, Lanes<f64, 4>>(&args64);
        lanes_match_scalar::<f64, Lanes<f64, 8>>(&args64);
        // The engine's portable packets.
        use crate::packet::{Pack, X2};
        lanes_match_scalar::<f32, Pack<4>>(&args32);
        lanes_match_scalar::<f32, Pack<8>>(&args32);
        lanes_match_scalar::<f32, Pack<16>>(&args32);
        lanes_match_scalar::<f32, X2<Pack<8>>>(&args32);
        lanes_match_scalar::<f64, X2<f64>>(&args64);
    }
}

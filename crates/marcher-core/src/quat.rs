//! Quaternions and complex numbers over a lane type.
//!
//! A quaternion is `r + i·x + j·y + k·z` with Hamilton's rules
//! i² = j² = k² = ijk = −1, so ij = k, jk = i, ki = j and ji = −k, kj = −i, ik = −j.
//! Complex numbers are the 2D case (`j = k = 0`), and share the same product.

use crate::lane::Real;
use core::ops::{Add, Mul, Neg, Sub};

/// A quaternion `r + i·i + j·j + k·k` (the real part first).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat<T> {
    /// Real part.
    pub r: T,
    /// Coefficient of i.
    pub i: T,
    /// Coefficient of j.
    pub j: T,
    /// Coefficient of k.
    pub k: T,
}

impl<T: Real> Quat<T> {
    /// Builds a quaternion from real, i, j and k parts.
    #[inline(always)]
    pub fn new(r: T, i: T, j: T, k: T) -> Self {
        Self { r, i, j, k }
    }
    /// Every lane set to the scalar quaternion `q = [r, i, j, k]`.
    #[inline(always)]
    pub fn splat(q: [f32; 4]) -> Self {
        Self::new(
            T::splat(q[0]),
            T::splat(q[1]),
            T::splat(q[2]),
            T::splat(q[3]),
        )
    }
    /// The conjugate `r − i·i − j·j − k·k`.
    #[inline(always)]
    pub fn conj(self) -> Self {
        Self::new(self.r, -self.i, -self.j, -self.k)
    }
    /// The squared norm |q|² = q·q̄.
    #[inline(always)]
    pub fn norm2(self) -> T {
        self.r.mul_add(
            self.r,
            self.i
                .mul_add(self.i, self.j.mul_add(self.j, self.k * self.k)),
        )
    }
    /// The norm |q|.
    #[inline(always)]
    pub fn norm(self) -> T {
        self.norm2().sqrt()
    }
    /// q², written out: the cross terms cancel, so
    /// q² = (r² − i² − j² − k², 2ri, 2rj, 2rk).
    #[inline(always)]
    pub fn square(self) -> Self {
        let two_r = self.r + self.r;
        Self::new(
            self.r.mul_add(
                self.r,
                -self
                    .i
                    .mul_add(self.i, self.j.mul_add(self.j, self.k * self.k)),
            ),
            two_r * self.i,
            two_r * self.j,
            two_r * self.k,
        )
    }
    /// q² + c, grouped for a short dependency chain (each part is one or two fused
    /// multiply-adds deep): (r² + c_r − k²) − (i² + j²) and 2r·(i, j, k) + (c_i, c_j, c_k).
    #[inline(always)]
    pub fn square_add(self, c: Self) -> Self {
        let two_r = self.r + self.r;
        let a = (-self.k).mul_add(self.k, self.r.mul_add(self.r, c.r));
        let b = self.i.mul_add(self.i, self.j * self.j);
        Self::new(
            a - b,
            two_r.mul_add(self.i, c.i),
            two_r.mul_add(self.j, c.j),
            two_r.mul_add(self.k, c.k),
        )
    }
    /// Per lane: `a` where `mask` is set, else `b`.
    #[inline(always)]
    pub fn select(mask: T::Mask, a: Self, b: Self) -> Self {
        Self::new(
            T::select(mask, a.r, b.r),
            T::select(mask, a.i, b.i),
            T::select(mask, a.j, b.j),
            T::select(mask, a.k, b.k),
        )
    }
}

impl<T: Real> Add for Quat<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.r + o.r, self.i + o.i, self.j + o.j, self.k + o.k)
    }
}

impl<T: Real> Sub for Quat<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.r - o.r, self.i - o.i, self.j - o.j, self.k - o.k)
    }
}

impl<T: Real> Neg for Quat<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.r, -self.i, -self.j, -self.k)
    }
}

/// The Hamilton product (not commutative: `a * b ≠ b * a` in general).
impl<T: Real> Mul for Quat<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let (a, b) = (self, o);
        Self::new(
            a.r * b.r - a.i * b.i - a.j * b.j - a.k * b.k,
            a.r * b.i + a.i * b.r + a.j * b.k - a.k * b.j,
            a.r * b.j - a.i * b.k + a.j * b.r + a.k * b.i,
            a.r * b.k + a.i * b.j - a.j * b.i + a.k * b.r,
        )
    }
}

/// A complex number `re + i·im`: the 2D case of [`Quat`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Complex<T> {
    /// Real part.
    pub re: T,
    /// Imaginary part.
    pub im: T,
}

impl<T: Real> Complex<T> {
    /// Builds `re + i·im`.
    #[inline(always)]
    pub fn new(re: T, im: T) -> Self {
        Self { re, im }
    }
    /// The squared modulus |z|².
    #[inline(always)]
    pub fn norm2(self) -> T {
        self.re.mul_add(self.re, self.im * self.im)
    }
    /// This number as a quaternion with `j = k = 0`.
    #[inline(always)]
    pub fn to_quat(self) -> Quat<T> {
        Quat::new(self.re, self.im, T::splat(0.0), T::splat(0.0))
    }
}

impl<T: Real> Add for Complex<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}

/// (a + bi)(c + di) = (ac − bd) + (ad + bc)i, since i² = −1.
impl<T: Real> Mul for Complex<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Q = Quat<f64>;
    const ONE: Q = Q {
        r: 1.0,
        i: 0.0,
        j: 0.0,
        k: 0.0,
    };
    const I: Q = Q {
        r: 0.0,
        i: 1.0,
        j: 0.0,
        k: 0.0,
    };
    const J: Q = Q {
        r: 0.0,
        i: 0.0,
        j: 1.0,
        k: 0.0,
    };
    const K: Q = Q {
        r: 0.0,
        i: 0.0,
        j: 0.0,
        k: 1.0,
    };

    #[test]
    fn units_square_to_minus_one() {
        for u in [I, J, K] {
            assert_eq!(u * u, -ONE);
        }
        assert_eq!(I * J * K, -ONE);
    }

    #[test]
    fn hamilton_rules_of_the_seed() {
        assert_eq!(I * J, K);
        assert_eq!(J * K, I);
        assert_eq!(K * I, J);
        assert_eq!(J * I, -K);
        assert_eq!(K * J, -I);
        assert_eq!(I * K, -J);
    }

    #[test]
    fn the_seeds_worked_complex_example() {
        // (2 + i)(1 + 3i) = 2 + 6i + i + 3i² = −1 + 7i
        let z = Complex::new(2.0f64, 1.0) * Complex::new(1.0, 3.0);
        assert_eq!(z, Complex::new(-1.0, 7.0));
    }

    #[test]
    fn complex_product_is_the_quaternion_product_in_the_plane() {
        let (a, b) = (Complex::new(0.3f64, -1.7), Complex::new(-2.2, 0.9));
        assert_eq!((a * b).to_quat(), a.to_quat() * b.to_quat());
    }

    #[test]
    fn square_matches_the_hamilton_product_and_the_norm_is_multiplicative() {
        let q = Q::new(0.5, -1.25, 0.75, 2.0);
        let p = Q::new(-0.3, 0.2, 1.1, -0.6);
        let (s, m) = (q.square(), q * q);
        for (x, y) in [(s.r, m.r), (s.i, m.i), (s.j, m.j), (s.k, m.k)] {
            assert!((x - y).abs() < 1e-12);
        }
        assert!(((q * p).norm() - q.norm() * p.norm()).abs() < 1e-12);
        assert!(((q * q.conj()).r - q.norm2()).abs() < 1e-12);
        assert!((q * q.conj()).i.abs() < 1e-12);
    }

    /// q² + c in its regrouped form is the Hamilton product plus c: exactly for values
    /// whose products are exact, and to rounding over a spread of others, in f32 and f64.
    #[test]
    fn square_add_is_the_square_plus_c() {
        let q = Q::new(0.5, -1.25, 0.75, 2.0);
        let c = Q::new(-0.25, 0.5, 0.125, -1.0);
        let want = q * q + c;
        assert_eq!(q.square_add(c), want, "dyadic values are exact");
        let mut x = 0.37f32;
        for _ in 0..1000 {
            let mut next = || {
                x = (x * 3.7 + 0.11).fract() * 4.0 - 2.0;
                x
            };
            let (q, c) = (
                Quat::new(next(), next(), next(), next()),
                Quat::new(next(), next(), next(), next()),
            );
            let (got, want) = (q.square_add(c), q * q + c);
            let scale = q.norm2() + c.norm();
            for (g, w) in [
                (got.r, want.r),
                (got.i, want.i),
                (got.j, want.j),
                (got.k, want.k),
            ] {
                assert!(
                    (g - w).abs() <= 4.0 * f32::EPSILON * scale,
                    "{q:?}² + {c:?}: {g} vs {w}"
                );
            }
        }
    }

    #[test]
    fn product_does_not_commute() {
        let (a, b) = (Q::new(1.0, 2.0, 3.0, 4.0), Q::new(-1.0, 0.5, 2.0, 1.0));
        assert_ne!(a * b, b * a);
        // but the conjugate reverses the order: (ab)* = b* a*
        assert_eq!((a * b).conj(), b.conj() * a.conj());
    }
}

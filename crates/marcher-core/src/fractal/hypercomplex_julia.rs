//! The commutative hypercomplex Julia set z ← z² + c (as POV-Ray's `julia_fractal
//! hypercomplex`), sliced to 3D.
//!
//! Hypercomplex numbers x + y·i + z·j + w·k with i² = j² = −1, k² = 1, ij = ji = k
//! multiply commutatively, and split into two independent complex numbers:
//! a = (x − w) + i·(y + z) and b = (x + w) + i·(y − z), with h² + c ↦ (a² + c_a, b² + c_b).
//! The 4D set is the product of two complex Julia sets in those coordinates, which are
//! √2 times an orthonormal frame: |h|² = (|a|² + |b|²)/2. So its distance is at least
//! max(d_a, d_b)/√2, with d_a, d_b each plane's lower bound ½·|aₙ|·ln|aₙ|/|a′ₙ| (0 while
//! that orbit has not escaped). The orbit starts at the scene point's 4D point on the
//! slice ([`Slice`]).

use super::slice::Slice;
use super::{DeKind, Formula, Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};
use crate::quat::Quat;

crate::formula_params! {
    /// Parameters of the hypercomplex Julia set.
    pub struct HypercomplexJulia {
        /// The constant c = [x, y, z, w] (real, i, j, k). The set is connected where both
        /// c_a = (x − w) + i·(y + z) and c_b = (x + w) + i·(y − z) lie in the Mandelbrot
        /// set: the preset has Douady's rabbit (−0.123 + 0.745i) and the basilica (−1).
        c: [f32; 4] = [-0.5615, 0.3725, 0.3725, -0.4385], range(-4.0, 4.0);
        /// Maximum iterations; 8–16 is typical.
        iterations: u32 = 12, range(1, 10_000);
        /// Escape radius of each of the two complex orbits (2 or more).
        escape_radius: f32 = 4.0, range(2.0, 1.0e6);
        /// The fourth coordinate of the 3D slice through the 4D set.
        slice_w: f32 = 0.0, range(-4.0, 4.0);
        /// The slice's turn in 4D: angles in degrees in the xw, yw and zw planes.
        slice_rotation_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
    }
}

/// One complex orbit: its value, |·|², and |derivative|² while it has not escaped.
#[derive(Clone, Copy)]
struct Plane<T: Real> {
    re: T,
    im: T,
    r2: T,
    d2: T,
    alive: T::Mask,
}

impl<T: Real> Plane<T> {
    fn start(re: T, im: T) -> Self {
        Plane { re, im, r2: re.mul_add(re, im * im), d2: T::splat(1.0), alive: all_lanes() }
    }

    /// a ← a² + c, |a′|² ← 4·|a|²·|a′|², frozen once |a|² exceeds `bail2`.
    #[inline(always)]
    fn step(&mut self, c: (T, T), bail2: T) {
        let two = self.re + self.re;
        let re = self.re.mul_add(self.re, c.0) - self.im * self.im;
        let im = two.mul_add(self.im, c.1);
        let r2 = re.mul_add(re, im * im);
        self.d2 = T::select(self.alive, T::splat(4.0) * self.r2 * self.d2, self.d2);
        self.re = T::select(self.alive, re, self.re);
        self.im = T::select(self.alive, im, self.im);
        self.r2 = T::select(self.alive, r2, self.r2);
        self.alive = r2.le_where(bail2, self.alive);
    }

    /// ½·|a|·ln|a|/|a′| where the orbit escaped, else 0.
    #[inline(always)]
    fn distance(&self) -> T {
        let (r2, d2) = (self.r2.max(T::splat(1e-30)), self.d2.max(T::splat(1e-30)));
        let d = T::splat(0.25) * r2.ln() * (r2 / d2).sqrt();
        T::select(self.alive, T::splat(0.0), d.max(T::splat(0.0)))
    }
}

impl HypercomplexJulia {
    fn slice(&self) -> Slice {
        Slice::new(self.slice_w, self.slice_rotation_deg)
    }

    /// The two planes' constants, c_a and c_b.
    fn constants(&self) -> ([f32; 2], [f32; 2]) {
        let [x, y, z, w] = self.c;
        ([x - w, y + z], [x + w, y - z])
    }

    /// Both orbits from scene point `p`, after the iterations (or once both escaped).
    #[inline(always)]
    fn orbits<T: Real, O: Orbit<T>>(&self, p: V3<T>, bail: f32, orbit: &mut O) -> [Plane<T>; 2] {
        let q = self.slice().point(p);
        let (ca, cb) = self.constants();
        let (ca, cb) = ((T::splat(ca[0]), T::splat(ca[1])), (T::splat(cb[0]), T::splat(cb[1])));
        let mut a = Plane::start(q.r - q.k, q.i + q.j);
        let mut b = Plane::start(q.r + q.k, q.i - q.j);
        let bail2 = T::splat(bail * bail);
        for _ in 0..self.iterations {
            a.step(ca, bail2);
            b.step(cb, bail2);
            let half = T::splat(0.5);
            let h = Quat::new(
                half * (a.re + b.re),
                half * (a.im + b.im),
                half * (a.im - b.im),
                half * (b.re - a.re),
            );
            orbit.visit(h, a.alive & b.alive);
            // Both orbits run to the end: one may escape after the other.
            if !(a.alive | b.alive).any() {
                break;
            }
        }
        [a, b]
    }

    /// Each plane's Julia set lies within R = (1 + √(1 + 4|c|))/2 of its origin.
    fn plane_radii(&self) -> [f32; 2] {
        let (ca, cb) = self.constants();
        [ca, cb].map(|c| 0.5 * (1.0 + (1.0 + 4.0 * (c[0] * c[0] + c[1] * c[1]).sqrt()).sqrt()))
    }
}

impl Formula for HypercomplexJulia {
    const SUMMARY: &'static str =
        "Commutative hypercomplex Julia set z ← z² + c (POV-Ray's), a turnable 3D slice";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let [a, b] = self.orbits(p, self.escape_radius, orbit);
        a.distance().max(b.distance()) * T::splat(core::f32::consts::FRAC_1_SQRT_2)
    }

    /// Inside when both complex orbits stay within their sets' radii.
    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let r = self.plane_radii();
        let [a, b] = self.orbits(p, r[0].max(r[1]).min(self.escape_radius), &mut ());
        let (ra, rb) = (T::splat(r[0] * r[0]), T::splat(r[1] * r[1]));
        a.alive & b.alive & a.r2.le(ra) & b.r2.le(rb)
    }

    /// The 4D set lies within √((R_a² + R_b²)/2) of the origin.
    fn bounding_radius(&self) -> f32 {
        let [ra, rb] = self.plane_radii();
        self.slice().radius((0.5 * (ra * ra + rb * rb)).sqrt()) + 1e-3
    }
}

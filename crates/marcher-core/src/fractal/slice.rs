//! The 3D slice through a 4D set that a 4D formula draws: the hyperplane w = `slice_w`,
//! turned in 4D by angles in the xw, yw and zw planes, so the cut can be swept and turned
//! through the set (and animated).
//!
//! A point p = (x, y, z) of the scene maps to q = R·(x, y, z, w₀), R = R_zw·R_yw·R_xw with
//! R_xw turning x towards w by its angle (x′ = x·cos a − w·sin a, w′ = x·sin a + w·cos a),
//! and likewise for the others. R keeps lengths, so |q|² = |p|² + w₀², and a 4D set within
//! radius R₄ meets the slice within √(R₄² − w₀²) of the scene's origin.

use crate::lane::{Real, V3};
use crate::quat::Quat;

/// A prepared slice: the offset and, unless every angle is 0, the 4×4 rotation.
#[derive(Clone, Copy, Debug)]
pub struct Slice {
    w: f32,
    rotation: Option<[[f32; 4]; 4]>,
}

impl Slice {
    /// The slice at `w` turned by `angles_deg` (xw, yw, zw planes, degrees).
    pub fn new(w: f32, angles_deg: [f32; 3]) -> Self {
        if angles_deg == [0.0; 3] {
            return Slice { w, rotation: None };
        }
        let mut m = [[0.0f64; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        // R = R_zw·R_yw·R_xw: apply R_xw first, then R_yw, then R_zw (left-multiply).
        for (axis, a) in angles_deg.iter().enumerate() {
            let (s, c) = (*a as f64).to_radians().sin_cos();
            let (u, v) = (m[axis], m[3]);
            m[axis] = core::array::from_fn(|col| c * u[col] - s * v[col]);
            m[3] = core::array::from_fn(|col| s * u[col] + c * v[col]);
        }
        Slice {
            w,
            rotation: Some(m.map(|row| row.map(|x| x as f32))),
        }
    }

    /// The 4D point of scene point `p`, as a quaternion (x, y, z, w) = (r, i, j, k).
    #[inline(always)]
    pub fn point<T: Real>(&self, p: V3<T>) -> Quat<T> {
        let w = T::splat(self.w);
        match &self.rotation {
            None => Quat::new(p.x, p.y, p.z, w),
            Some(m) => Quat::new(
                row(m[0], p, w),
                row(m[1], p, w),
                row(m[2], p, w),
                row(m[3], p, w),
            ),
        }
    }

    /// The radius within which the slice meets a 4D set of radius `r4` about the origin.
    pub fn radius(&self, r4: f32) -> f32 {
        (r4 * r4 - self.w * self.w).max(0.0).sqrt()
    }
}

/// One row of the rotation applied to (p, w). A function, not a closure: a closure would be
/// compiled on its own, without the entry point's vector instructions.
#[inline(always)]
fn row<T: Real>(r: [f32; 4], p: V3<T>, w: T) -> T {
    let c = T::splat;
    c(r[0]).mul_add(p.x, c(r[1]).mul_add(p.y, c(r[2]).mul_add(p.z, c(r[3]) * w)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_angles_is_the_plain_slice_and_a_turn_keeps_lengths() {
        let p = V3::<f32>::new(0.3, -0.7, 1.1);
        assert_eq!(
            Slice::new(0.25, [0.0; 3]).point(p),
            Quat::new(0.3, -0.7, 1.1, 0.25)
        );
        let s = Slice::new(0.25, [30.0, -45.0, 100.0]);
        let q = s.point(p);
        let want = p.dot(p) + 0.25 * 0.25;
        assert!((q.norm2() - want).abs() < 1e-5, "{q:?}");
        // A quarter turn in the xw plane swaps x into w: (x, y, z, w) → (−w, y, z, x).
        let q = Slice::new(0.5, [90.0, 0.0, 0.0]).point(p);
        assert!((q.r + 0.5).abs() < 1e-6 && (q.k - 0.3).abs() < 1e-6 && q.i == -0.7);
    }
}

//! Rotations from Euler angles, applied to lane vectors.

use crate::lane::{Real, V3};

/// A 3×3 rotation matrix, rows first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation(pub [[f32; 3]; 3]);

impl Rotation {
    /// R = R_z·R_y·R_x from Euler angles in degrees; `None` for no rotation.
    pub fn from_euler_deg(angles: [f32; 3]) -> Option<Self> {
        if angles == [0.0; 3] {
            return None;
        }
        let [(sx, cx), (sy, cy), (sz, cz)] = angles.map(|a| (a as f64).to_radians().sin_cos());
        let m = [
            [cy * cz, sx * sy * cz - cx * sz, cx * sy * cz + sx * sz],
            [cy * sz, sx * sy * sz + cx * cz, cx * sy * sz - sx * cz],
            [-sy, sx * cy, cx * cy],
        ];
        Some(Rotation(m.map(|row| row.map(|x| x as f32))))
    }

    /// The rotated vector R·p.
    #[inline(always)]
    pub fn apply<T: Real>(&self, p: V3<T>) -> V3<T> {
        let row = |r: [f32; 3]| {
            T::splat(r[0]).mul_add(p.x, T::splat(r[1]).mul_add(p.y, T::splat(r[2]) * p.z))
        };
        V3::new(row(self.0[0]), row(self.0[1]), row(self.0[2]))
    }
}

impl Rotation {
    /// The inverse rotation (the transpose).
    pub fn inverse(&self) -> Self {
        let m = self.0;
        Rotation([0, 1, 2].map(|i| [m[0][i], m[1][i], m[2][i]]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_undoes_the_rotation() {
        let r = Rotation::from_euler_deg([30.0, -45.0, 110.0]).unwrap();
        let p = V3::<f32>::new(0.3, -1.2, 2.0);
        let q = r.inverse().apply(r.apply(p));
        assert!((q - p).length() < 1e-5, "{q:?}");
        assert!((r.apply(p).length() - p.length()).abs() < 1e-5);
    }
}

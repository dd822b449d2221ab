//! Volumetric glow: light gathered by a ray while it passes near the surface. Each
//! marching step adds e^(−d/r) ([`crate::march::glow_step`], summed by the march), d the
//! distance estimate there and r the glowing shell's width at the step's distance, so steps
//! far from the surface add nothing and every step taken close to it (a grazing ray takes
//! many) adds up to 1. The sum G becomes the share 1 − e^(−G/10) of a full glow.

use crate::lane::{Real, V3};

/// How many steps taken at the surface make 1 − 1/e of a full glow.
pub const GLOW_STEPS: f32 = 10.0;

/// `color` with the glow of sum `sum` added: `intensity`·`glow`·(1 − e^(−sum/10)).
#[inline(always)]
pub fn add_glow<T: Real>(color: V3<T>, sum: T, glow: glam::Vec3, intensity: f32) -> V3<T> {
    let share = T::splat(1.0) - (-(sum * T::splat(1.0 / GLOW_STEPS))).exp();
    let a = share * T::splat(intensity);
    V3::new(
        a.mul_add(T::splat(glow.x), color.x),
        a.mul_add(T::splat(glow.y), color.y),
        a.mul_add(T::splat(glow.z), color.z),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::march::glow_step;

    #[test]
    fn steps_at_the_surface_add_one_and_far_ones_nothing() {
        assert_eq!(glow_step(0.0f32, 1.0, 0.01), 1.0);
        assert!(glow_step(1.0f32, 1.0, 0.01) < 1e-30);
        let half = glow_step(0.01f32 * core::f32::consts::LN_2, 1.0, 0.01);
        assert!((half - 0.5).abs() < 1e-5, "{half}");
        let c = add_glow(V3::splat(glam::Vec3::ZERO), 1e9f32, glam::Vec3::ONE, 2.0);
        assert!((c.x - 2.0).abs() < 1e-6);
        assert_eq!(
            add_glow(V3::splat(glam::Vec3::ONE), 0.0f32, glam::Vec3::ONE, 2.0).y,
            1.0
        );
    }
}

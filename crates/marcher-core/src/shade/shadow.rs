//! Shadows by marching from the surface towards the light, over lanes.

use crate::lane::{Field, Mask, Real, V3};
use crate::march::parked;

/// Hard shadow per lane: 0 if the ray from `ro` along `rd` meets the surface before
/// `t_max`, else 1; lanes outside `active` give 0. `eps` is the hit threshold of the
/// primary hit; the march starts `eps` away so the surface the point lies on does not
/// shadow it.
#[inline(always)]
pub fn hard_shadow<T: Real>(
    de: &impl Field<T>,
    ro: V3<T>,
    rd: V3<T>,
    t_max: T,
    eps: T,
    max_steps: u32,
    active: T::Mask,
) -> T {
    let mut t = eps;
    let mut blocked = T::Mask::splat(false);
    let mut going = active & t.lt(t_max);
    for _ in 0..max_steps {
        if !going.any() {
            break;
        }
        let h = de.de(parked(going, ro.along(rd, t)));
        let hit = going & h.lt(eps);
        blocked = blocked | hit;
        going = going & !hit;
        t = T::select(going, t + h, t);
        going = going & t.lt(t_max);
    }
    T::select(active & !blocked, T::splat(1.0), T::splat(0.0))
}

/// Soft shadow factor per lane in [0, 1] along `rd` from `ro` (1 = fully lit), for a light
/// that a cone of half-angle θ covers, given as `k` = 1/tan θ. Penumbra from the closest
/// approach ratio h/t (Quilez, "penumbra shadows in raymarched SDFs"): the light is covered
/// by a fraction of k·h/t, smoothed so the penumbra has no visible edge. Lanes outside
/// `active` give 0.
#[allow(clippy::too_many_arguments)] // the hard shadow's arguments plus the cone
#[inline(always)]
pub fn soft_shadow<T: Real>(
    de: &impl Field<T>,
    ro: V3<T>,
    rd: V3<T>,
    t_max: T,
    eps: T,
    k: T,
    max_steps: u32,
    active: T::Mask,
) -> T {
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let mut lit = one;
    let mut t = eps;
    let mut blocked = T::Mask::splat(false);
    let mut going = active & t.lt(t_max);
    for _ in 0..max_steps {
        if !going.any() {
            break;
        }
        let h = de.de(parked(going, ro.along(rd, t)));
        let hit = going & h.lt(eps);
        blocked = blocked | hit;
        going = going & !hit;
        lit = T::select(going, lit.min(k * h / t), lit);
        t = T::select(going, t + h, t);
        going = going & t.lt(t_max);
    }
    let s = lit.clamp(zero, one);
    let smooth = s * s * (T::splat(3.0) - T::splat(2.0) * s);
    T::select(active & !blocked, smooth, zero)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn ball(p: V3<f32>) -> f32 {
        (p - V3::new(0.0, 1.0, 0.0)).length() - 0.5
    }

    fn v(p: Vec3) -> V3<f32> {
        V3::splat(p)
    }

    #[test]
    fn a_ball_above_shadows_the_point_below_but_not_its_neighbour() {
        let up = v(Vec3::Y);
        assert_eq!(
            hard_shadow(&ball, v(Vec3::ZERO), up, 10.0, 1e-4, 200, true),
            0.0
        );
        assert_eq!(
            hard_shadow(&ball, v(Vec3::X), up, 10.0, 1e-4, 200, true),
            1.0
        );
        assert_eq!(
            hard_shadow(&ball, v(Vec3::X), up, 10.0, 1e-4, 200, false),
            0.0,
            "inactive"
        );
    }

    /// A ball of radius ½ floating at height 1 over the ground plane y = 0, lit from a
    /// direction: a ground point is in shadow exactly when the ray from it towards the light
    /// passes through the ball — except within a hair of the shadow's edge.
    #[test]
    fn a_balls_hard_shadow_on_a_plane_falls_where_geometry_says() {
        let scene = |p: V3<f32>| ball(p).min(p.y);
        let l = Vec3::new(0.6, 1.0, -0.3).normalize();
        let centre = Vec3::new(0.0, 1.0, 0.0);
        let eps = 1e-4;
        let (mut checked, mut shadowed) = (0, 0);
        for i in 0..80 {
            for k in 0..80 {
                let ground = Vec3::new(-2.0 + 0.05 * i as f32, 0.0, -2.0 + 0.05 * k as f32);
                // Distance from the ball's centre to the ray ground + t·l, t ≥ 0.
                let t_closest = (centre - ground).dot(l).max(0.0);
                let miss_by = (ground + l * t_closest - centre).length() - 0.5;
                if miss_by.abs() < 0.01 {
                    continue;
                }
                // Start where a refined hit would be: at the epsilon level above the ground.
                let lit = hard_shadow(
                    &scene,
                    v(ground + Vec3::Y * eps),
                    v(l),
                    10.0,
                    eps,
                    500,
                    true,
                );
                assert_eq!(lit == 0.0, miss_by < 0.0, "ground point {ground}");
                checked += 1;
                shadowed += (lit == 0.0) as u32;
            }
        }
        assert!(
            checked > 6000 && shadowed > 100,
            "{checked} checked, {shadowed} in shadow"
        );
    }

    #[test]
    fn soft_shadow_has_a_penumbra() {
        let k = 1.0 / 0.1f32.tan();
        let up = v(Vec3::Y);
        let umbra = soft_shadow(&ball, v(Vec3::ZERO), up, 10.0, 1e-4, k, 200, true);
        let lit = soft_shadow(
            &ball,
            v(Vec3::new(3.0, 0.0, 0.0)),
            up,
            10.0,
            1e-4,
            k,
            200,
            true,
        );
        let edge = soft_shadow(
            &ball,
            v(Vec3::new(0.55, 0.0, 0.0)),
            up,
            10.0,
            1e-4,
            k,
            200,
            true,
        );
        assert_eq!(umbra, 0.0);
        assert_eq!(lit, 1.0);
        assert!(edge > 0.0 && edge < 1.0, "edge {edge}");
    }
}

//! Shadows by marching from the surface towards the light.

use glam::Vec3;

/// Hard shadow: 0 if the ray from `ro` along `rd` meets the surface before `t_max`, else 1.
/// `eps` is the hit threshold of the primary hit; the march starts `eps` away from the
/// surface so the surface the point lies on does not shadow it.
#[inline]
pub fn hard_shadow(
    de: impl Fn(Vec3) -> f32,
    ro: Vec3,
    rd: Vec3,
    t_max: f32,
    eps: f32,
    max_steps: u32,
) -> f32 {
    let mut t = eps;
    for _ in 0..max_steps {
        if t >= t_max {
            return 1.0;
        }
        let h = de(ro + rd * t);
        if h < eps {
            return 0.0;
        }
        t += h;
    }
    1.0
}

/// Soft shadow factor in [0, 1] along `rd` from `ro` (1 = fully lit), for a light of
/// angular radius `angle` (radians) seen from `ro`. Penumbra from the closest approach
/// ratio h/t (Quilez, "penumbra shadows in raymarched SDFs"): the light is covered by a
/// fraction of h/(t·tan angle).
#[inline]
pub fn soft_shadow(
    de: impl Fn(Vec3) -> f32,
    ro: Vec3,
    rd: Vec3,
    t_max: f32,
    eps: f32,
    angle: f32,
    max_steps: u32,
) -> f32 {
    let k = 1.0 / angle.tan().max(1e-6);
    let mut lit = 1.0f32;
    let mut t = eps;
    for _ in 0..max_steps {
        if t >= t_max {
            break;
        }
        let h = de(ro + rd * t);
        if h < eps {
            return 0.0;
        }
        lit = lit.min(k * h / t);
        t += h;
    }
    // Smooth the transition so the penumbra has no visible edge.
    let s = lit.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball(p: Vec3) -> f32 {
        (p - Vec3::new(0.0, 1.0, 0.0)).length() - 0.5
    }

    #[test]
    fn a_ball_above_shadows_the_point_below_but_not_its_neighbour() {
        assert_eq!(hard_shadow(ball, Vec3::ZERO, Vec3::Y, 10.0, 1e-4, 200), 0.0);
        assert_eq!(
            hard_shadow(ball, Vec3::new(1.0, 0.0, 0.0), Vec3::Y, 10.0, 1e-4, 200),
            1.0
        );
    }

    /// A ball of radius ½ floating at height 1 over the ground plane y = 0, lit from a
    /// direction: a ground point is in shadow exactly when the ray from it towards the light
    /// passes through the ball — except within a hair of the shadow's edge.
    #[test]
    fn a_balls_hard_shadow_on_a_plane_falls_where_geometry_says() {
        let scene = |p: Vec3| ball(p).min(p.y);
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
                let lit = hard_shadow(scene, ground + Vec3::Y * eps, l, 10.0, eps, 500);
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
        let angle = 0.1;
        let umbra = soft_shadow(ball, Vec3::ZERO, Vec3::Y, 10.0, 1e-4, angle, 200);
        let lit = soft_shadow(
            ball,
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::Y,
            10.0,
            1e-4,
            angle,
            200,
        );
        let edge = soft_shadow(
            ball,
            Vec3::new(0.55, 0.0, 0.0),
            Vec3::Y,
            10.0,
            1e-4,
            angle,
            200,
        );
        assert_eq!(umbra, 0.0);
        assert_eq!(lit, 1.0);
        assert!(edge > 0.0 && edge < 1.0, "edge {edge}");
    }
}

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

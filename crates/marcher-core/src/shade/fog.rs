//! Distance fog over lanes: what a ray sees through a distance t of fog is mixed towards
//! the fog's colour by 1 − e^(−density·(t − start)) (Beer–Lambert extinction in a
//! uniform medium that glows with the fog's colour, starting `start` from the eye).

use crate::lane::{Real, V3};

/// The fog's share of what a ray sees at distance `t` per lane (+∞ where it missed: all
/// fog, as it crossed an unbounded stretch of it).
#[inline(always)]
pub fn fog_share<T: Real>(t: T, density: f32, start: f32) -> T {
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let missed = t.ge(T::splat(f32::INFINITY));
    let through = (t - T::splat(start)).max(zero);
    let share = one - (-(through * T::splat(density))).exp();
    T::select(missed, one, share.clamp(zero, one))
}

/// `color` seen through the fog: mixed towards `fog` by `share`.
#[inline(always)]
pub fn through_fog<T: Real>(color: V3<T>, fog: glam::Vec3, share: T) -> V3<T> {
    let mix = |c: T, f: f32| share.mul_add(T::splat(f) - c, c);
    V3::new(
        mix(color.x, fog.x),
        mix(color.y, fog.y),
        mix(color.z, fog.z),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_share_follows_beer_lambert_from_the_start() {
        assert_eq!(fog_share(0.5f32, 2.0, 1.0), 0.0);
        assert_eq!(fog_share(f32::INFINITY, 2.0, 1.0), 1.0);
        for t in [1.5f32, 2.0, 4.0, 10.0] {
            let want = 1.0 - (-2.0 * (t - 1.0)).exp();
            assert!((fog_share(t, 2.0, 1.0) - want).abs() < 1e-6, "{t}");
        }
        let c = through_fog(V3::splat(glam::Vec3::ZERO), glam::Vec3::ONE, 0.25f32);
        assert!((c.x - 0.25).abs() < 1e-7 && (c.z - 0.25).abs() < 1e-7);
    }
}

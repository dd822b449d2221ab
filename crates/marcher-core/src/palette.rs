//! Colour palettes, for the colouring of the 3D surfaces (`shade`) and the 2D sets
//! (`fractal::plane`) alike.

use glam::Vec3;

/// The cosine palette colour(t) = a + b·cos(2π(c·t + d)) (Quilez, "palettes").
#[inline]
pub fn cosine_palette(t: f32, a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> Vec3 {
    let phase = (c * t + d) * core::f32::consts::TAU;
    a + b * Vec3::new(phase.x.cos(), phase.y.cos(), phase.z.cos())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cosine_palette_spans_a_plus_minus_b() {
        let (a, b) = (Vec3::splat(0.5), Vec3::splat(0.5));
        let c0 = cosine_palette(0.0, a, b, Vec3::ONE, Vec3::ZERO);
        let c1 = cosine_palette(0.5, a, b, Vec3::ONE, Vec3::ZERO);
        assert!((c0 - Vec3::ONE).length() < 1e-6 && c1.length() < 1e-6);
    }
}

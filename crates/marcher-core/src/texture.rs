//! Texture images for orbit-trap colouring: linear-light texels, bilinear, repeating.

use glam::Vec3;

/// An RGB image in linear light.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    texels: Vec<Vec3>,
}

impl Texture {
    /// A texture from row-major linear RGB texels; `None` if the sizes disagree or are zero.
    pub fn new(width: u32, height: u32, texels: Vec<Vec3>) -> Option<Self> {
        (width > 0 && height > 0 && texels.len() == width as usize * height as usize).then_some(
            Texture {
                width,
                height,
                texels,
            },
        )
    }

    /// Width and height in texels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The texels, row by row from the top, in linear light.
    pub fn texels(&self) -> &[Vec3] {
        &self.texels
    }

    fn texel(&self, x: i64, y: i64) -> Vec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        self.texels[(y.rem_euclid(h) * w + x.rem_euclid(w)) as usize]
    }

    /// The bilinear sample at (`u`, `v`), repeating across and clamped at the top and
    /// bottom rows (an equirectangular map: its columns wrap, its rows end at the poles).
    pub fn sample_clamped(&self, u: f32, v: f32) -> Vec3 {
        if !(u.is_finite() && v.is_finite()) {
            return self.texels[0];
        }
        let h = self.height as f32;
        let y = (v * h - 0.5).clamp(0.0, h - 1.0);
        // Clamped, the row and its neighbour below stay inside the image.
        let (y0, fy) = (y.floor(), y - y.floor());
        let x = u * self.width as f32 - 0.5;
        let (x0, fx) = (x.floor(), x - x.floor());
        let (x0, y0) = (x0 as i64, y0 as i64);
        let y1 = (y0 + 1).min(self.height as i64 - 1);
        let top = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), fx);
        let bottom = self.texel(x0, y1).lerp(self.texel(x0 + 1, y1), fx);
        top.lerp(bottom, fy)
    }

    /// The bilinear sample at (`u`, `v`); the texture repeats, one copy per unit of u and v,
    /// v = 0 at the top row.
    pub fn sample(&self, u: f32, v: f32) -> Vec3 {
        if !(u.is_finite() && v.is_finite()) {
            return self.texels[0];
        }
        let x = u * self.width as f32 - 0.5;
        let y = v * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), fx);
        let bottom = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), fx);
        top.lerp(bottom, fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_texel_centres_exactly_and_repeats() {
        let t = Texture::new(2, 1, vec![Vec3::ZERO, Vec3::ONE]).unwrap();
        assert_eq!(t.sample(0.25, 0.5), Vec3::ZERO);
        assert_eq!(t.sample(0.75, 0.5), Vec3::ONE);
        assert_eq!(t.sample(1.75, 3.5), Vec3::ONE);
        assert!((t.sample(0.5, 0.5) - Vec3::splat(0.5)).length() < 1e-6);
        assert!(Texture::new(2, 2, vec![Vec3::ZERO]).is_none());
    }
}

//! Decoding texture images (PNG, JPEG) into linear light.

use marcher_core::shade::Texture;
use std::path::Path;

/// The sRGB decoding curve of an 8-bit value.
fn srgb_to_linear(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Reads an image file as a linear-light texture.
pub(crate) fn load(path: &Path) -> Result<Texture, String> {
    let img = image::ImageReader::open(path)
        .map_err(|e| e.to_string())?
        .with_guessed_format()
        .map_err(|e| e.to_string())?
        .decode()
        .map_err(|e| e.to_string())?
        .to_rgb8();
    let (w, h) = img.dimensions();
    if u64::from(w) * u64::from(h) > 1 << 26 {
        return Err(format!(
            "{w}×{h} is larger than a texture may be (64 Mpixels)"
        ));
    }
    let lut: Vec<f32> = (0..=255).map(srgb_to_linear).collect();
    let texels = img
        .pixels()
        .map(|p| glam::Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize]))
        .collect();
    Texture::new(w, h, texels).ok_or_else(|| "the image is empty".to_string())
}

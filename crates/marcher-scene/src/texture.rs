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

/// Most texels of a texture (64 Mpixels: 8192×8192).
pub const MAX_TEXELS: u64 = 1 << 26;

/// Reads an image file (a regular file of at most
/// [`MAX_IMAGE_BYTES`](crate::input::MAX_IMAGE_BYTES)) as a linear-light texture; its size is
/// checked from its header, before its pixels are decoded.
pub(crate) fn load(path: &Path) -> Result<Texture, String> {
    let bytes = crate::input::read_regular(path, crate::input::MAX_IMAGE_BYTES, "texture")
        .map_err(|e| match e {
            crate::input::InputError::Io { source, .. } => source.to_string(),
            e => e.to_string(),
        })?;
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes[..]))
            .with_guessed_format()
            .map_err(|e| e.to_string())
    };
    let (w, h) = reader()?.into_dimensions().map_err(|e| e.to_string())?;
    if u64::from(w) * u64::from(h) > MAX_TEXELS {
        return Err(format!(
            "{w}×{h} is larger than a texture may be (64 Mpixels)"
        ));
    }
    let mut limits = image::Limits::default();
    // The decoded image (8-bit RGBA at most) and the decoder's own buffers.
    limits.max_alloc = Some(8 * MAX_TEXELS);
    let mut reader = reader()?;
    reader.limits(limits);
    let img = reader.decode().map_err(|e| e.to_string())?.to_rgb8();
    let (w, h) = img.dimensions();
    let lut: Vec<f32> = (0..=255).map(srgb_to_linear).collect();
    let texels = img
        .pixels()
        .map(|p| glam::Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize]))
        .collect();
    Texture::new(w, h, texels).ok_or_else(|| "the image is empty".to_string())
}

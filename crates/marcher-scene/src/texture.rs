//! Decoding texture images (PNG, JPEG) and environment maps (Radiance HDR, OpenEXR, PNG,
//! JPEG) into linear light.

use marcher_core::environment::EnvironmentMap;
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
    let (img, _) = decode(path, "texture", MAX_TEXELS)?;
    let img = img.to_rgb8();
    let (w, h) = img.dimensions();
    let lut: Vec<f32> = (0..=255).map(srgb_to_linear).collect();
    let texels = img
        .pixels()
        .map(|p| glam::Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize]))
        .collect();
    Texture::new(w, h, texels).ok_or_else(|| "the image is empty".to_string())
}

/// Most texels of an environment map (16 Mpixels: 8192×2048, or 4096×4096), 192 MiB of
/// linear light.
pub const MAX_ENVIRONMENT_TEXELS: u64 = 1 << 24;

/// Reads an equirectangular environment map: Radiance `.hdr` and OpenEXR as the linear
/// light they hold, PNG and JPEG through the sRGB curve; a non-finite or negative value is
/// refused (it would light the whole scene with it).
pub(crate) fn load_environment(path: &Path) -> Result<EnvironmentMap, String> {
    let (img, format) = decode(path, "environment map", MAX_ENVIRONMENT_TEXELS)?;
    let (w, h) = (img.width(), img.height());
    if w < 2 || h < 1 {
        return Err(format!("{w}×{h} is too small for an environment map"));
    }
    let texels: Vec<glam::Vec3> = match format {
        image::ImageFormat::Hdr | image::ImageFormat::OpenExr => img
            .to_rgb32f()
            .pixels()
            .map(|p| glam::Vec3::new(p[0], p[1], p[2]))
            .collect(),
        _ => {
            let lut: Vec<f32> = (0..=255).map(srgb_to_linear).collect();
            img.to_rgb8()
                .pixels()
                .map(|p| {
                    glam::Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize])
                })
                .collect()
        }
    };
    if let Some(i) = texels
        .iter()
        .position(|t| !(t.is_finite() && t.min_element() >= 0.0))
    {
        let (x, y) = (i as u32 % w, i as u32 / w);
        return Err(format!(
            "texel ({x}, {y}) is {:?}: radiance must be finite and not negative",
            texels[i].to_array()
        ));
    }
    let texture = Texture::new(w, h, texels).ok_or_else(|| "the image is empty".to_string())?;
    Ok(EnvironmentMap::new(texture))
}

/// Reads and decodes an image file (a regular file of at most
/// [`MAX_IMAGE_BYTES`](crate::input::MAX_IMAGE_BYTES)) of at most `most` texels, checked from
/// its header before its pixels are decoded; `kind` names it in messages.
fn decode(
    path: &Path,
    kind: &'static str,
    most: u64,
) -> Result<(image::DynamicImage, image::ImageFormat), String> {
    let bytes = crate::input::read_regular(path, crate::input::MAX_IMAGE_BYTES, kind).map_err(
        |e| match e {
            crate::input::InputError::Io { source, .. } => source.to_string(),
            e => e.to_string(),
        },
    )?;
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes[..]))
            .with_guessed_format()
            .map_err(|e| e.to_string())
    };
    let format = reader()?
        .format()
        .ok_or_else(|| "not an image format Marcher reads".to_string())?;
    let (w, h) = reader()?.into_dimensions().map_err(|e| e.to_string())?;
    if u64::from(w) * u64::from(h) > most {
        return Err(format!(
            "{w}×{h} is larger than {} may be ({} Mpixels)",
            if kind == "texture" {
                "a texture"
            } else {
                "an environment map"
            },
            most >> 20
        ));
    }
    let mut limits = image::Limits::default();
    // The decoded image (32-bit float RGBA at most) and the decoder's own buffers.
    limits.max_alloc = Some(32 * most);
    let mut reader = reader()?;
    reader.limits(limits);
    let img = reader.decode().map_err(|e| e.to_string())?;
    Ok((img, format))
}

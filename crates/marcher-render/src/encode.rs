//! PNG and EXR encoders, writing through a temporary file renamed into place.

use crate::Film;
use marcher_core::scene::Encoding;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The sRGB transfer curve (IEC 61966-2-1) of a linear value in [0, 1].
#[inline]
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit value a linear colour channel becomes in a PNG of `encoding` (what the viewer
/// shows is these same bytes).
#[inline]
pub fn encode_u8(v: f32, encoding: Encoding) -> u8 {
    (encode_value(v, encoding) * 255.0).round() as u8
}

fn encode_value(v: f32, encoding: Encoding) -> f32 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    match encoding {
        Encoding::Srgb => linear_to_srgb(v),
        Encoding::Linear => v,
    }
}

/// Writes `bytes` to `path` through a temporary sibling renamed into place, so `path` is
/// either the complete new file or untouched.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomically(path, |w| w.write_all(bytes))
}

/// Writes `path` by calling `fill` on a temporary sibling file, then renaming it over
/// `path`; on any error the temporary file is removed and `path` is left untouched.
fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = temp_sibling(path);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

fn io_other(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Encodes the film's colour as an RGB PNG of `bit_depth` 8 or 16 bits with `encoding`,
/// embedding `scene_toml` (if given) in a `marcher:scene` iTXt chunk. Rows are converted
/// and compressed as they stream into the file, so no copy of the image is held.
pub fn write_png(
    path: &Path,
    film: &Film,
    encoding: Encoding,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> std::io::Result<()> {
    write_atomically(path, |w| {
        encode_png(w, film, encoding, bit_depth, scene_toml)
    })
}

/// The PNG file's bytes (see [`write_png`]).
pub fn png_bytes(
    film: &Film,
    encoding: Encoding,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> std::io::Result<Vec<u8>> {
    let mut out = Vec::new();
    encode_png(&mut out, film, encoding, bit_depth, scene_toml)?;
    Ok(out)
}

/// Bytes of encoded image data handed to the compressor at a time.
const PNG_STREAM_CHUNK: usize = 1 << 20;

fn encode_png<W: Write>(
    w: W,
    film: &Film,
    encoding: Encoding,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> std::io::Result<()> {
    let mut enc = png::Encoder::new(w, film.width, film.height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_compression(png::Compression::Fast);
    if encoding == Encoding::Srgb {
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    }
    enc.add_text_chunk(
        "Software".into(),
        format!("Marcher {}", env!("CARGO_PKG_VERSION")),
    )
    .map_err(io_other)?;
    if let Some(toml) = scene_toml {
        enc.add_itxt_chunk(marcher_scene::PNG_SCENE_KEY.into(), toml.into())
            .map_err(io_other)?;
    }
    let sixteen = bit_depth == 16;
    enc.set_depth(if sixteen {
        png::BitDepth::Sixteen
    } else {
        png::BitDepth::Eight
    });
    let mut writer = enc.write_header().map_err(io_other)?;
    {
        let mut stream = writer
            .stream_writer_with_size(PNG_STREAM_CHUNK)
            .map_err(io_other)?;
        let mut row = Vec::with_capacity(film.width as usize * 3 * if sixteen { 2 } else { 1 });
        for pixels in film.color.chunks(film.width.max(1) as usize) {
            row.clear();
            for &v in pixels.iter().flatten() {
                if sixteen {
                    let e = encode_value(v, encoding);
                    row.extend_from_slice(&((e * 65535.0).round() as u16).to_be_bytes());
                } else {
                    row.push(encode_u8(v, encoding));
                }
            }
            stream.write_all(&row)?;
        }
        stream.finish().map_err(io_other)?;
    }
    writer.finish().map_err(io_other)
}

/// Writes the film as a float32 EXR: linear `R`, `G`, `B`, and — when the film has AOVs —
/// `Z` (ray distance, +∞ for misses), `N.X`, `N.Y`, `N.Z` (world normal) and `steps`.
pub fn write_exr(path: &Path, film: &Film) -> std::io::Result<()> {
    use exr::prelude::*;
    let channel = |name: &str, data: Vec<f32>| AnyChannel::new(name, FlatSamples::F32(data));
    let c = |i: usize| film.color.iter().map(|p| p[i]).collect::<Vec<f32>>();
    let mut list = vec![channel("R", c(0)), channel("G", c(1)), channel("B", c(2))];
    if let Some(a) = &film.aovs {
        list.push(channel("Z", a.depth.clone()));
        for (i, axis) in ["N.X", "N.Y", "N.Z"].into_iter().enumerate() {
            list.push(channel(axis, a.normal.iter().map(|n| n[i]).collect()));
        }
        list.push(channel(
            "steps",
            a.steps.iter().map(|&s| s as f32).collect(),
        ));
    }
    let layer = Layer::new(
        (film.width as usize, film.height as usize),
        LayerAttributes::named("marcher"),
        exr::image::Encoding::FAST_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(list)),
    );
    let image = Image::from_layer(layer);
    write_atomically(path, |w| image.write().to_buffered(w).map_err(io_other))
}

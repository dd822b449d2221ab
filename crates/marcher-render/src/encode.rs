//! PNG and EXR encoders, writing their files as [`output`](crate::output) says.

use crate::Film;
use crate::output::{Staged, Target, WriteTimes, stage, write_atomically};
use marcher_core::scene::{Encoding, ToneMap, Transfer};
use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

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
#[inline(always)]
pub fn encode_u8(v: f32, encoding: Encoding) -> u8 {
    round_half_up(encode_value(v, encoding) * 255.0) as u8
}

/// The 8-bit value a linear colour channel becomes in a PNG through `transfer`: tone
/// mapped, then encoded (the viewer's frames are these bytes).
#[inline(always)]
pub fn display_u8(v: f32, transfer: Transfer) -> u8 {
    encode_u8(transfer.tone_map.apply(v), transfer.encoding)
}

/// `x.round()` for 0 ≤ x < 2²⁴ (half away from zero), from a truncating conversion and an
/// exact subtraction: no library call, so a row of them vectorises.
#[inline(always)]
fn round_half_up(x: f32) -> u32 {
    // The callers clamp to [0, 1] and scale by at most 65535; NaN is mapped to 0 here too,
    // so `x` is finite and in range whatever it was given.
    let x = if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 16_777_215.0)
    };
    // SAFETY: `x` is finite and in [0, 2²⁴), where truncation to i32 is defined (and
    // vectorises to one instruction, which u32 would not before AVX-512).
    let whole = unsafe { x.to_int_unchecked::<i32>() };
    (whole + ((x - whole as f32) >= 0.5) as i32) as u32
}

#[inline(always)]
fn encode_value(v: f32, encoding: Encoding) -> f32 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    match encoding {
        Encoding::Srgb => linear_to_srgb(v),
        Encoding::Linear => v,
    }
}

/// Writes `bytes` to `path` as [`output`](crate::output) puts a file in place: a regular
/// file is either the complete new file or untouched.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomically(path, |w| w.write_all(bytes)).map(|_| ())
}

fn io_other(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Encodes the film's colour as an RGB PNG of `bit_depth` 8 or 16 bits through `transfer`
/// (the scene's `output.transfer()`: its tone mapping, then its encoding),
/// embedding `scene_toml` (if given) in a `marcher:scene` iTXt chunk. Rows are converted
/// (in parallel on the current rayon pool, up to 64 rows at a time) and compressed as they
/// stream into the file, so no copy of the image is held.
pub fn write_png(
    path: &Path,
    film: &Film,
    transfer: Transfer,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> std::io::Result<()> {
    write_atomically(path, |w| {
        encode_png(w, film, transfer, bit_depth, scene_toml)
    })
    .map(|_| ())
}

/// The PNG file's bytes (see [`write_png`]).
pub fn png_bytes(
    film: &Film,
    transfer: Transfer,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> std::io::Result<Vec<u8>> {
    let mut out = Vec::new();
    encode_png(&mut out, film, transfer, bit_depth, scene_toml)?;
    Ok(out)
}

/// Bytes of compressed image data per IDAT chunk (each chunk is written as soon as it is
/// full, so most of a streamed PNG reaches its file during the render), and the most bytes
/// of rows `write_png` quantises at a time.
const PNG_STREAM_CHUNK: usize = 1 << 16;

fn encode_png<W: Write + Send>(
    w: W,
    film: &Film,
    transfer: Transfer,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> std::io::Result<()> {
    let format = PngFormat {
        width: film.width,
        height: film.height,
        transfer,
        sixteen: bit_depth == 16,
    };
    png_stream(w, format, scene_toml, |stream| {
        // Rows are quantised in parallel a batch at a time (on the current rayon pool), and
        // handed to the compressor in order: the buffer stays a few megabytes at any size.
        use rayon::prelude::*;
        let width = film.width.max(1) as usize;
        let row_bytes = format.row_bytes();
        let batch_rows = (PNG_STREAM_CHUNK / row_bytes).clamp(1, 64);
        let mut bytes = vec![0u8; row_bytes * batch_rows];
        for rows in film.color.chunks(width * batch_rows) {
            let out = &mut bytes[..rows.len() / width * row_bytes];
            out.par_chunks_mut(row_bytes)
                .zip(rows.par_chunks(width))
                .for_each(|(out, pixels)| quantise_row(pixels, out, transfer, format.sixteen));
            stream.write_all(out)?;
        }
        Ok(())
    })
}

/// What a PNG holds.
#[derive(Clone, Copy, Debug)]
struct PngFormat {
    width: u32,
    height: u32,
    transfer: Transfer,
    sixteen: bool,
}

impl PngFormat {
    fn row_bytes(self) -> usize {
        self.width.max(1) as usize * 3 * if self.sixteen { 2 } else { 1 }
    }
}

/// Writes a PNG's header and chunks to `w`, then its image data from `rows`, which writes
/// every row's samples (in order) into the stream it is given.
fn png_stream<W: Write + Send>(
    w: W,
    format: PngFormat,
    scene_toml: Option<&str>,
    rows: impl FnOnce(&mut (dyn Write + Send)) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut enc = png::Encoder::new(w, format.width, format.height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_compression(png::Compression::Fastest);
    if format.transfer.encoding == Encoding::Srgb {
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
    enc.set_depth(if format.sixteen {
        png::BitDepth::Sixteen
    } else {
        png::BitDepth::Eight
    });
    let mut writer = enc.write_header().map_err(io_other)?;
    {
        let mut stream = writer
            .stream_writer_with_size(PNG_STREAM_CHUNK)
            .map_err(io_other)?;
        rows(&mut stream)?;
        stream.finish().map_err(io_other)?;
    }
    writer.finish().map_err(io_other)
}

/// What [`write_png_while_rendering`] made, and how long its parts took.
#[derive(Debug)]
pub struct Streamed {
    /// The film, where `opts.aovs` asks for its AOVs; `None` otherwise (none is kept).
    pub film: Option<Film>,
    /// The render, with the encoding of its rows that runs beside it on the workers.
    pub render: Duration,
    /// The file's parts; its `fill` is the render and then the end of the PNG stream.
    pub write: WriteTimes,
}

/// Renders `scene` (see [`render`](crate::render)) and writes its colour to `path` as a
/// PNG (as [`write_png`] does, the same bytes) while it renders: each row is encoded as
/// soon as it and the rows above it are done, so little is left to encode at the end. On
/// any error `path` is left untouched. Returns the film where `opts.aovs` asks for its
/// AOVs (otherwise no film is kept at all: each band of rows has a small buffer of its
/// own, freed once written), and how long the render and the file's parts took.
pub fn write_png_while_rendering(
    path: &Path,
    scene: &marcher_core::Scene,
    opts: &crate::RenderOptions,
    transfer: Transfer,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> Result<Streamed, crate::StreamError> {
    let target = Target::of(path)
        .map_err(|e| crate::StreamError::Rows(std::io::Error::other(e.to_string())))?;
    let (mut streamed, staged) =
        stage_png_while_rendering(&target, scene, opts, transfer, bit_depth, scene_toml)?;
    streamed.write.rename = staged.commit().map_err(crate::StreamError::Rows)?;
    Ok(streamed)
}

/// [`write_png_while_rendering`] up to the rename: the PNG is complete (and durable) but
/// not yet in place, so that it can be committed together with the run's other outputs.
pub fn stage_png_while_rendering(
    target: &Target,
    scene: &marcher_core::Scene,
    opts: &crate::RenderOptions,
    transfer: Transfer,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> Result<(Streamed, Staged), crate::StreamError> {
    let region = crate::checked_region(scene, opts)?;
    let format = PngFormat {
        width: region.width,
        height: region.height,
        transfer,
        sixteen: bit_depth == 16,
    };
    let mut outcome = None;
    let written = stage(target, opts.cancel, |w| {
        png_stream(w, format, scene_toml, |stream| {
            let mut samples = vec![0u8; format.row_bytes()];
            let mut write = |row: &[[f32; 3]]| {
                quantise_row(row, &mut samples, transfer, format.sixteen);
                stream.write_all(&samples)
            };
            let start = Instant::now();
            let result = if opts.aovs {
                crate::render_streaming(scene, opts, &mut write).map(Some)
            } else {
                crate::stream_rows(scene, opts, &mut write).map(|()| None)
            };
            let ok = result.is_ok();
            outcome = Some(result.map(|film| (film, start.elapsed())));
            if ok {
                Ok(())
            } else {
                Err(std::io::Error::other("the render stopped"))
            }
        })
    });
    match (outcome, written) {
        (Some(Ok((film, render))), Ok((staged, write))) => Ok((
            Streamed {
                film,
                render,
                write,
            },
            staged,
        )),
        (Some(Err(e)), _) => Err(e),
        (_, Err(e)) => Err(crate::StreamError::Rows(e)),
        (None, Ok(_)) => unreachable!("the rows were written"),
    }
}

/// One row of linear pixels as PNG samples: 8-bit, or 16-bit big-endian, each value tone
/// mapped then encoded. The curve and the encoding are chosen once per row, so the loops
/// vectorise, with AVX2 where the CPU has it.
fn quantise_row(pixels: &[[f32; 3]], out: &mut [u8], transfer: Transfer, sixteen: bool) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { quantise_row_avx2(pixels, out, transfer, sixteen) };
    }
    quantise_row_body(pixels, out, transfer, sixteen)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn quantise_row_avx2(pixels: &[[f32; 3]], out: &mut [u8], transfer: Transfer, sixteen: bool) {
    quantise_row_body(pixels, out, transfer, sixteen)
}

#[inline(always)]
fn quantise_row_body(pixels: &[[f32; 3]], out: &mut [u8], transfer: Transfer, sixteen: bool) {
    match transfer.tone_map {
        ToneMap::None => quantise_mapped(pixels, out, transfer.encoding, sixteen, |v| v),
        ToneMap::Reinhard => quantise_mapped(pixels, out, transfer.encoding, sixteen, |v| {
            ToneMap::Reinhard.apply(v)
        }),
        ToneMap::Aces => quantise_mapped(pixels, out, transfer.encoding, sixteen, |v| {
            ToneMap::Aces.apply(v)
        }),
    }
}

#[inline(always)]
fn quantise_mapped(
    pixels: &[[f32; 3]],
    out: &mut [u8],
    encoding: Encoding,
    sixteen: bool,
    curve: impl Fn(f32) -> f32,
) {
    let values = pixels.as_flattened();
    match (encoding, sixteen) {
        (Encoding::Linear, false) => {
            quantise(values, out, |v| encode_u8(curve(v), Encoding::Linear))
        }
        (Encoding::Srgb, false) => quantise(values, out, |v| encode_u8(curve(v), Encoding::Srgb)),
        (encoding, true) => {
            for (o, &v) in out.chunks_exact_mut(2).zip(values) {
                let e = encode_value(curve(v), encoding);
                o.copy_from_slice(&(round_half_up(e * 65535.0) as u16).to_be_bytes());
            }
        }
    }
}

#[inline(always)]
fn quantise(values: &[f32], out: &mut [u8], f: impl Fn(f32) -> u8) {
    for (o, &v) in out.iter_mut().zip(values) {
        *o = f(v);
    }
}

/// Writes the film as a float32 EXR: linear `R`, `G`, `B` (exposure applied, never tone
/// mapped or clipped), and — when the film has AOVs — `Z` (ray distance, +∞ for misses),
/// `N.X`, `N.Y`, `N.Z` (world normal), `steps`, `ao` (what ambient occlusion left, 1 where
/// open) and `albedo.R`, `albedo.G`, `albedo.B` (the surface's diffuse colour, the
/// background where the ray missed).
pub fn write_exr(path: &Path, film: &Film) -> std::io::Result<()> {
    stage_exr(path, film)?.commit().map(|_| ())
}

/// The PNG of `film` (see [`write_png`]) at `target` up to the rename, for a film rendered
/// whole first (to be denoised, say) and committed with the run's other outputs.
pub fn stage_png(
    target: &Target,
    film: &Film,
    transfer: Transfer,
    bit_depth: u32,
    scene_toml: Option<&str>,
) -> std::io::Result<(Staged, WriteTimes)> {
    let bytes = png_bytes(film, transfer, bit_depth, scene_toml)?;
    stage(target, None, |w| w.write_all(&bytes))
}

/// [`write_exr`] up to the rename (see [`stage_png_while_rendering`]).
pub fn stage_exr(path: &Path, film: &Film) -> std::io::Result<Staged> {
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
        list.push(channel("ao", a.ao.clone()));
        for (i, c) in ["albedo.R", "albedo.G", "albedo.B"].into_iter().enumerate() {
            list.push(channel(c, a.albedo.iter().map(|v| v[i]).collect()));
        }
    }
    let layer = Layer::new(
        (film.width as usize, film.height as usize),
        LayerAttributes::named("marcher"),
        // Chunks in increasing order: compressed in parallel, they would otherwise be
        // written as they finish, and the same film would give different bytes.
        exr::image::Encoding {
            line_order: LineOrder::Increasing,
            ..exr::image::Encoding::FAST_LOSSLESS
        },
        AnyChannels::sort(SmallVec::from_vec(list)),
    );
    let image = Image::from_layer(layer);
    let target = Target::of(path).map_err(std::io::Error::other)?;
    let (staged, _) = stage(&target, None, |w| match target {
        Target::Replace(_) => image.write().to_buffered(w).map_err(io_other),
        // A pipe cannot seek back to the offset tables: the file is made in memory first.
        Target::Direct(_) | Target::Descriptor(..) => {
            let mut bytes = std::io::Cursor::new(Vec::new());
            image.write().to_buffered(&mut bytes).map_err(io_other)?;
            w.write_all(bytes.get_ref())
        }
    })?;
    Ok(staged)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quantiser's rounding is `f32::round` on every value near a half (where a
    /// shortcut would go wrong) and on a spread of all the others, up to 16 bits.
    #[test]
    fn rounding_is_the_library_rounding() {
        let check = |x: f32| assert_eq!(round_half_up(x), x.round() as u32, "{x}");
        for k in 0..65_536u32 {
            for target in [k as f32 + 0.5, k as f32] {
                let mut x = target;
                for _ in 0..6 {
                    x = x.next_down();
                }
                for _ in 0..12 {
                    if x >= 0.0 {
                        check(x);
                    }
                    x = x.next_up();
                }
            }
        }
        let top = 65_535.5f32.to_bits();
        for bits in (0..top).step_by(997) {
            check(f32::from_bits(bits));
        }
        check(0.0);
        check(0.49999997);
        assert_eq!(round_half_up(f32::NAN), 0);
        assert_eq!(round_half_up(f32::INFINITY), 16_777_215);
    }

    /// A row quantised at once (with AVX2 where the CPU has it) is every value quantised
    /// on its own, out-of-range and NaN values included, in each encoding and depth.
    #[test]
    fn a_quantised_row_is_its_values_quantised_one_by_one() {
        let specials = [f32::NAN, -1.0, -0.0, f32::INFINITY, 1.5, 1.0, 0.5 / 255.0];
        let values: Vec<f32> = (0..999)
            .map(|i| specials.get(i % 50).copied().unwrap_or(i as f32 / 998.0))
            .collect();
        let pixels: Vec<[f32; 3]> = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        for encoding in [Encoding::Linear, Encoding::Srgb] {
            let mut out = vec![0u8; values.len()];
            quantise_row(&pixels, &mut out, encoding.into(), false);
            let want: Vec<u8> = values.iter().map(|&v| encode_u8(v, encoding)).collect();
            assert_eq!(out, want, "{encoding:?}, 8 bits");
            let mut out = vec![0u8; 2 * values.len()];
            quantise_row(&pixels, &mut out, encoding.into(), true);
            for (o, &v) in out.chunks_exact(2).zip(&values) {
                let e = encode_value(v, encoding);
                let want = (e * 65535.0).round() as u16;
                assert_eq!(
                    u16::from_be_bytes([o[0], o[1]]),
                    want,
                    "{encoding:?}, 16 bits, {v}"
                );
            }
        }
    }

    /// With a tone-mapping curve, a row is its values mapped then quantised one by one; the
    /// curves keep 0 at 0, bring every value into [0, 1], rise with the value, and take +∞
    /// to white and NaN to black.
    #[test]
    fn a_tone_mapped_row_is_its_values_mapped_then_quantised() {
        let values: Vec<f32> = (0..600)
            .map(|i| match i % 100 {
                0 => f32::NAN,
                1 => f32::INFINITY,
                2 => -3.0,
                _ => (i as f32 / 40.0).powi(2),
            })
            .collect();
        let pixels: Vec<[f32; 3]> = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        for tone_map in [ToneMap::Reinhard, ToneMap::Aces] {
            assert_eq!(tone_map.apply(0.0), 0.0);
            assert_eq!(tone_map.apply(f32::INFINITY), 1.0);
            let mut last = 0.0;
            for i in 0..2000 {
                let y = tone_map.apply(i as f32 / 100.0);
                assert!(
                    (0.0..=1.0).contains(&y) && y >= last,
                    "{tone_map:?} {i}: {y}"
                );
                last = y;
            }
            for encoding in [Encoding::Linear, Encoding::Srgb] {
                let transfer = Transfer { encoding, tone_map };
                let mut out = vec![0u8; values.len()];
                quantise_row(&pixels, &mut out, transfer, false);
                let want: Vec<u8> = values
                    .iter()
                    .map(|&v| encode_u8(tone_map.apply(v), encoding))
                    .collect();
                assert_eq!(out, want, "{tone_map:?} {encoding:?}");
                assert_eq!((out[0], out[1]), (0, 255), "NaN and +∞");
            }
        }
    }
}

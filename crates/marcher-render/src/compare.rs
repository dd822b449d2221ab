//! Comparing two renders of the same scene pixel by pixel: do the rays agree on hit or
//! miss, and how far apart are the grey levels where both hit?

use std::path::Path;

/// An 8-bit RGB image.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgb8 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGB bytes, row-major from the top.
    pub data: Vec<u8>,
}

impl Rgb8 {
    /// Reads any PNG (grey, RGB, with or without alpha, 8 or 16 bits) as 8-bit RGB: a
    /// regular file of at most [`MAX_PIXELS`](crate::MAX_PIXELS) pixels.
    pub fn read_png(path: &Path) -> Result<Self, String> {
        let shown = marcher_scene::input::shown(path);
        let file = marcher_scene::input::open_regular(path).map_err(|e| e.to_string())?;
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let fail = |e| format!("{shown}: {}", marcher_scene::png_message(e));
        let mut reader = decoder.read_info().map_err(fail)?;
        let (w, h) = (reader.info().width, reader.info().height);
        if w as u64 * h as u64 > crate::MAX_PIXELS {
            return Err(format!(
                "{shown}: {w}×{h} is more than the {} pixels an image may have",
                crate::MAX_PIXELS
            ));
        }
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| format!("{shown}: {w}×{h} is too large to decode"))?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(fail)?;
        let channels = info.color_type.samples();
        let data = buf[..info.buffer_size()]
            .chunks(channels)
            .flat_map(|px| match channels {
                1 | 2 => [px[0], px[0], px[0]],
                _ => [px[0], px[1], px[2]],
            })
            .collect();
        Ok(Rgb8 {
            width: info.width,
            height: info.height,
            data,
        })
    }

    fn grey(&self, i: usize) -> f64 {
        let p = &self.data[3 * i..3 * i + 3];
        (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0
    }

    /// Whether pixel `i` shows something other than the background colour `bg`.
    fn is_hit(&self, i: usize, bg: [u8; 3]) -> bool {
        self.data[3 * i..3 * i + 3] != bg
    }

    /// The top-left pixel: the background in every scene whose fractal is framed.
    pub fn corner(&self) -> [u8; 3] {
        [self.data[0], self.data[1], self.data[2]]
    }
}

/// How two renders differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    /// Share of pixels where both images agree on hit or miss.
    pub hit_agreement: f64,
    /// Pixels that hit in both images.
    pub both_hit: usize,
    /// Mean absolute grey-level difference over pixels that hit in both.
    pub mean_grey_difference: f64,
}

/// Compares `a` and `b` (same size); a pixel "hits" where it differs from its image's
/// top-left (background) colour.
pub fn compare(a: &Rgb8, b: &Rgb8) -> Result<Comparison, String> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(format!(
            "sizes differ: {}×{} and {}×{}",
            a.width, a.height, b.width, b.height
        ));
    }
    let (bg_a, bg_b) = (a.corner(), b.corner());
    let n = (a.width * a.height) as usize;
    let (mut agree, mut both, mut diff) = (0usize, 0usize, 0.0f64);
    for i in 0..n {
        let (ha, hb) = (a.is_hit(i, bg_a), b.is_hit(i, bg_b));
        agree += (ha == hb) as usize;
        if ha && hb {
            both += 1;
            diff += (a.grey(i) - b.grey(i)).abs();
        }
    }
    Ok(Comparison {
        hit_agreement: agree as f64 / n.max(1) as f64,
        both_hit: both,
        mean_grey_difference: if both > 0 { diff / both as f64 } else { 0.0 },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(px: &[[u8; 3]]) -> Rgb8 {
        Rgb8 {
            width: px.len() as u32,
            height: 1,
            data: px.iter().flatten().copied().collect(),
        }
    }

    #[test]
    fn counts_agreement_and_grey_difference() {
        let a = img(&[[9, 9, 9], [100, 100, 100], [50, 50, 50], [9, 9, 9]]);
        let b = img(&[[7, 7, 7], [104, 104, 104], [7, 7, 7], [7, 7, 7]]);
        let c = compare(&a, &b).unwrap();
        assert_eq!(c.hit_agreement, 0.75);
        assert_eq!(c.both_hit, 1);
        assert_eq!(c.mean_grey_difference, 4.0);
        assert!(compare(&a, &img(&[[0, 0, 0]])).is_err());
    }
}

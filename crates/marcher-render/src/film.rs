//! The film: a linear-light colour buffer and optional AOV buffers, row-major from the top.

use marcher_core::PixelValue;

/// Depth, normal, step-count, ambient-occlusion and albedo buffers.
#[derive(Clone, Debug, PartialEq)]
pub struct Aovs {
    /// Distance from the eye along the ray; +∞ where the ray missed.
    pub depth: Vec<f32>,
    /// Unit surface normal in world space; zero where the ray missed.
    pub normal: Vec<[f32; 3]>,
    /// Marching steps of the ray.
    pub steps: Vec<u32>,
    /// What ambient occlusion left of the ambient light: 1 open (and where the ray missed
    /// or occlusion is off), 0 closed in.
    pub ao: Vec<f32>,
    /// The surface's diffuse colour, linear; the background where the ray missed.
    pub albedo: Vec<[f32; 3]>,
}

/// A rendered image.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear-light RGB per pixel.
    pub color: Vec<[f32; 3]>,
    /// The AOVs, when asked for.
    pub aovs: Option<Aovs>,
}

/// Memory per pixel of a film (the PNG encoder streams rows and holds no copy).
pub(crate) fn bytes_per_pixel(aovs: bool) -> u64 {
    12 + if aovs { 4 + 12 + 4 + 4 + 12 } else { 0 }
}

/// One row of each AOV buffer.
struct AovRow<'a> {
    depth: &'a mut [f32],
    normal: &'a mut [[f32; 3]],
    steps: &'a mut [u32],
    ao: &'a mut [f32],
    albedo: &'a mut [[f32; 3]],
}

/// Mutable access to one row of every buffer.
pub(crate) struct Row<'a> {
    pub(crate) y: u32,
    color: &'a mut [[f32; 3]],
    aovs: Option<AovRow<'a>>,
}

impl Row<'_> {
    /// The row's colour.
    pub(crate) fn color(&self) -> &[[f32; 3]] {
        self.color
    }

    /// Pixels `x..x + run.len()` of the row.
    #[inline]
    pub(crate) fn set_run(&mut self, x: usize, run: &[PixelValue]) {
        let color = &mut self.color[x..x + run.len()];
        for (c, v) in color.iter_mut().zip(run) {
            *c = v.color.to_array();
        }
        if let Some(a) = &mut self.aovs {
            for (i, v) in run.iter().enumerate() {
                a.depth[x + i] = v.depth;
                a.normal[x + i] = v.normal.to_array();
                a.steps[x + i] = v.steps;
                a.ao[x + i] = v.ao;
                a.albedo[x + i] = v.albedo.to_array();
            }
        }
    }
}

/// Consecutive rows rendered together.
pub(crate) struct Band<'a> {
    /// The first row's index in the image (the region).
    pub(crate) y: u32,
    rows: BandRows<'a>,
}

/// Where a band's pixels go.
enum BandRows<'a> {
    /// Rows of the film.
    Film(Vec<Row<'a>>),
    /// A colour buffer of the band's own, allocated when the band is rendered and freed
    /// once its rows are written, so a streamed image is never held whole.
    Owned {
        width: usize,
        rows: usize,
        color: Vec<[f32; 3]>,
    },
}

impl Band<'_> {
    /// Bands of `width`-pixel rows with their own buffers, for the `height` rows of an
    /// image; a band starting at row `y` holds `len(y)` rows (as [`Film::bands`]).
    pub(crate) fn owned(width: u32, height: u32, len: impl Fn(u32) -> u32) -> Vec<Self> {
        let mut bands = Vec::new();
        let mut y = 0;
        while y < height {
            let rows = len(y).max(1).min(height - y);
            bands.push(Band {
                y,
                rows: BandRows::Owned {
                    width: width as usize,
                    rows: rows as usize,
                    color: Vec::new(),
                },
            });
            y += rows;
        }
        bands
    }

    /// Rows in the band.
    pub(crate) fn len(&self) -> usize {
        match &self.rows {
            BandRows::Film(rows) => rows.len(),
            BandRows::Owned { rows, .. } => *rows,
        }
    }

    /// Runs `f` on the band's rows (allocating its own buffer first, if it has one).
    pub(crate) fn with_rows<R>(&mut self, f: impl FnOnce(&mut [Row<'_>]) -> R) -> R {
        match &mut self.rows {
            BandRows::Film(rows) => f(rows),
            BandRows::Owned { width, rows, color } => {
                color.resize(*width * *rows, [0.0; 3]);
                let y = self.y;
                let mut rows: Vec<Row<'_>> = color
                    .chunks_mut((*width).max(1))
                    .enumerate()
                    .map(|(i, color)| Row {
                        y: y + i as u32,
                        color,
                        aovs: None,
                    })
                    .collect();
                f(&mut rows)
            }
        }
    }

    /// The colour of each row, top to bottom.
    pub(crate) fn colors(&self) -> Box<dyn Iterator<Item = &[[f32; 3]]> + '_> {
        match &self.rows {
            BandRows::Film(rows) => Box::new(rows.iter().map(|r| r.color())),
            BandRows::Owned { width, color, .. } => Box::new(color.chunks((*width).max(1))),
        }
    }
}

impl Film {
    pub(crate) fn new(width: u32, height: u32, aovs: bool) -> Self {
        let n = width as usize * height as usize;
        Film {
            width,
            height,
            color: vec![[0.0; 3]; n],
            aovs: aovs.then(|| Aovs {
                depth: vec![0.0; n],
                normal: vec![[0.0; 3]; n],
                steps: vec![0; n],
                ao: vec![0.0; n],
                albedo: vec![[0.0; 3]; n],
            }),
        }
    }

    pub(crate) fn rows(&mut self) -> Vec<Row<'_>> {
        let w = self.width as usize;
        let colors = self.color.chunks_mut(w);
        match &mut self.aovs {
            None => colors
                .enumerate()
                .map(|(y, color)| Row {
                    y: y as u32,
                    color,
                    aovs: None,
                })
                .collect(),
            Some(a) => colors
                .zip(a.depth.chunks_mut(w))
                .zip(a.normal.chunks_mut(w))
                .zip(a.steps.chunks_mut(w))
                .zip(a.ao.chunks_mut(w))
                .zip(a.albedo.chunks_mut(w))
                .enumerate()
                .map(
                    |(y, (((((color, depth), normal), steps), ao), albedo))| Row {
                        y: y as u32,
                        color,
                        aovs: Some(AovRow {
                            depth,
                            normal,
                            steps,
                            ao,
                            albedo,
                        }),
                    },
                )
                .collect(),
        }
    }

    /// The rows grouped into bands: a band starting at row `y` holds `len(y)` rows (at
    /// least one; fewer at the bottom).
    pub(crate) fn bands(&mut self, len: impl Fn(u32) -> u32) -> Vec<Band<'_>> {
        let mut bands: Vec<Band<'_>> = Vec::new();
        let mut left = 0;
        for row in self.rows() {
            if left == 0 {
                left = len(row.y).max(1);
                bands.push(Band {
                    y: row.y,
                    rows: BandRows::Film(Vec::with_capacity(left as usize)),
                });
            }
            match &mut bands.last_mut().expect("a band was started").rows {
                BandRows::Film(rows) => rows.push(row),
                BandRows::Owned { .. } => unreachable!("a film's bands hold its rows"),
            }
            left -= 1;
        }
        bands
    }

    /// Share of pixels whose ray hit the surface (needs AOVs).
    pub fn coverage(&self) -> Option<f64> {
        let a = self.aovs.as_ref()?;
        Some(a.depth.iter().filter(|d| d.is_finite()).count() as f64 / a.depth.len().max(1) as f64)
    }
}

//! The sampling grid and the field sampled on it.
//!
//! The field is the scene's distance estimate (the fractal with its combinations and
//! placements, cut by the clipping half-space) less the iso level: negative inside the
//! mesh, zero or more outside. A plane of the grid (one z index) is sampled at a time, its
//! rows in parallel, each row through the engine's own batch evaluation
//! ([`de_batch`]) at the widest packets the CPU runs.

use crate::MeshError;
use marcher_core::Scene;
use marcher_core::fractal::{DeKind, Fractal};
use marcher_core::scene::EpsilonMode;
use marcher_core::simd::{Width, de_batch};
use rayon::prelude::*;

/// Most cells along the longest side: a plane of 8193² samples and its edge tables take
/// about 1.9 GB, the most this bounded-memory mesher is meant to hold.
pub const MAX_RESOLUTION: u32 = 8192;

/// An axis-aligned box in scene units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The least corner.
    pub min: [f64; 3],
    /// The greatest corner.
    pub max: [f64; 3],
}

impl Bounds {
    /// The box's sides.
    pub fn size(&self) -> [f64; 3] {
        [0, 1, 2].map(|a| self.max[a] - self.min[a])
    }
}

/// The grid of samples: `cells[a]` cells of side `cell` along each axis from `origin`, so
/// `cells[a] + 1` samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The sample of index (0, 0, 0).
    pub origin: [f64; 3],
    /// The side of a cell.
    pub cell: f64,
    /// Cells along x, y and z.
    pub cells: [u32; 3],
}

impl Grid {
    /// `resolution` cells along the longest side of `bounds`, and as many cells of the same
    /// side as cover each other side (at least one).
    pub fn new(bounds: Bounds, resolution: u32) -> Result<Grid, MeshError> {
        if !(2..=MAX_RESOLUTION).contains(&resolution) {
            return Err(MeshError::Resolution(resolution));
        }
        let size = bounds.size();
        if !size.iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(MeshError::Bounds(format!(
                "the box {:?} to {:?} has no volume",
                bounds.min, bounds.max
            )));
        }
        let longest = size.iter().copied().fold(0.0, f64::max);
        let cell = longest / resolution as f64;
        // A side within a millionth of a whole number of cells takes that number (the
        // longest side exactly `resolution`).
        let cells = size.map(|s| ((s / cell - 1e-6).ceil().max(1.0)) as u32);
        Ok(Grid {
            origin: bounds.min,
            cell,
            cells,
        })
    }

    /// Samples per row (x) and rows per plane (y).
    pub fn plane_dims(&self) -> (usize, usize) {
        (self.cells[0] as usize + 1, self.cells[1] as usize + 1)
    }

    /// The position of sample (i, j, k).
    #[inline]
    pub fn point(&self, i: u32, j: u32, k: u32) -> [f64; 3] {
        [
            self.origin[0] + i as f64 * self.cell,
            self.origin[1] + j as f64 * self.cell,
            self.origin[2] + k as f64 * self.cell,
        ]
    }
}

/// What the mesher samples: the scene's distance estimate less the level.
#[derive(Clone, Debug)]
pub struct Field {
    fractal: Fractal,
    /// The clipping half-space n·p ≤ d as (unit n, d).
    clip: Option<([f32; 3], f32)>,
    level: f32,
    width: Width,
}

impl Field {
    /// The field of `scene` at iso level `level` (scene units).
    pub fn new(scene: &Scene, level: f32) -> Field {
        let clip = scene.clip.enabled.then(|| {
            let n = scene.clip.normal;
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-12);
            (n.map(|c| (c / len) as f32), scene.clip.offset as f32)
        });
        Field {
            fractal: scene.fractal.clone(),
            clip,
            level,
            width: Width::detect(),
        }
    }

    /// The fractal.
    pub fn fractal(&self) -> &Fractal {
        &self.fractal
    }

    /// The field at every point of `points` into `out` (the same length). Values that are
    /// not numbers count as far outside.
    pub fn eval(&self, points: &[[f32; 3]], out: &mut [f32]) {
        de_batch(&self.fractal, points, out, self.width);
        for (d, p) in out.iter_mut().zip(points) {
            let mut v = *d;
            if let Some((n, offset)) = self.clip {
                v = v.max(n[0] * p[0] + n[1] * p[1] + n[2] * p[2] - offset);
            }
            v -= self.level;
            *d = if v.is_nan() {
                f32::MAX
            } else {
                v.clamp(-f32::MAX, f32::MAX)
            };
        }
    }

    /// The field at every point, rows of `row` points in parallel.
    pub fn eval_par(&self, points: &[[f32; 3]], out: &mut [f32], row: usize) {
        out.par_chunks_mut(row.max(1))
            .zip(points.par_chunks(row.max(1)))
            .for_each(|(o, p)| self.eval(p, o));
    }

    /// Plane `k` of `grid` into `out` (row-major, x fastest). Samples on the grid's
    /// outer faces are made outside, so the mesh closes where the box cuts the surface.
    pub fn plane(&self, grid: &Grid, k: u32, out: &mut [f32]) {
        let (nx, ny) = grid.plane_dims();
        debug_assert_eq!(out.len(), nx * ny);
        let edge_plane = k == 0 || k == grid.cells[2];
        out.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            let points: Vec<[f32; 3]> = (0..nx as u32)
                .map(|i| grid.point(i, j as u32, k).map(|c| c as f32))
                .collect();
            self.eval(&points, row);
            if edge_plane || j == 0 || j == ny - 1 {
                row.iter_mut().for_each(|v| *v = v.max(0.0));
            } else {
                row[0] = row[0].max(0.0);
                row[nx - 1] = row[nx - 1].max(0.0);
            }
        });
    }
}

/// The iso level a scene is meshed at when none is given: 0 for an exact distance (the
/// surface itself), else the renderer's hit threshold with the cell as the pixel (`epsilon`
/// cells, or `epsilon` scene units in absolute mode), so that the mesh shows what a render
/// at the grid's resolution shows.
pub fn default_level(scene: &Scene, cell: f64) -> f32 {
    if scene.fractal.de_kind() == DeKind::Exact {
        return 0.0;
    }
    let eps = scene.march.epsilon;
    (match scene.march.epsilon_mode {
        EpsilonMode::Pixel => eps * cell,
        EpsilonMode::Absolute => eps,
    }) as f32
}

/// The default box: the fractal's bounding sphere's cube, widened by `margin` (the level
/// and a cell, so the surface at that level stays inside).
pub fn default_bounds(fractal: &Fractal, margin: f64) -> Result<Bounds, MeshError> {
    let r = fractal.bounding_radius() as f64;
    if !r.is_finite() || r <= 0.0 {
        return Err(MeshError::Bounds(format!(
            "the {} fractal fills all of space; give the box to mesh (--bounds)",
            fractal.tag()
        )));
    }
    let r = r + margin;
    Ok(Bounds {
        min: [-r; 3],
        max: [r; 3],
    })
}

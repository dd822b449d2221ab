//! Meshes of any scene Marcher renders: the scene's distance estimate sampled on a grid,
//! plane by plane, and its surface extracted as a closed, consistently oriented triangle
//! mesh, in memory that grows with one plane of the grid (N²), not the grid (N³).
//!
//! - [`grid`]: the grid, the field (the scene's DE with its clipping, less the iso level)
//!   and its sampling through the engine's SIMD batches on all cores.
//! - [`extract`]: marching cubes with each face's ambiguity decided by the face alone, so
//!   the surface is watertight and manifold.
//! - [`attributes`]: normals from the field's gradient, colours from the scene's colouring.
//! - [`write`]: binary PLY and STL, OBJ, and binary glTF, streamed through spill files and
//!   written atomically.
//! - [`clean`]: an in-memory [`Mesh`], its topology checks, dust removal and decimation.
//!
//! A run over a range of layers numbers its vertices so that runs over consecutive ranges
//! (on Dask workers) stitch into exactly the mesh of one run ([`Part`]).

pub mod attributes;
pub mod clean;
pub mod extract;
pub mod grid;
pub mod write;

pub use clean::{Mesh, Topology};
pub use grid::{Bounds, Field, Grid, MAX_RESOLUTION};
pub use write::Format;

use attributes::Attributes;
use extract::Extractor;
use marcher_core::Scene;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

/// A finished vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// Position in scene units.
    pub position: [f32; 3],
    /// Unit outward normal.
    pub normal: [f32; 3],
    /// Linear RGB colour, 0 to 1.
    pub colour: [f32; 3],
}

/// Why a mesh cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The resolution is out of range.
    #[error("resolution {0} is out of range: give 2 to {max} cells along the longest side", max = MAX_RESOLUTION)]
    Resolution(u32),
    /// The box to mesh is unusable.
    #[error("{0}")]
    Bounds(String),
    /// The range of layers is not within the grid.
    #[error("layers {start}..{end} are not within the grid's {layers} layers", start = .0.start, end = .0.end, layers = .1)]
    Layers(Range<u32>, u32),
    /// More vertices than 32-bit indices can number.
    #[error("the mesh has more than 4,294,967,294 vertices; lower the resolution")]
    TooLarge,
    /// The run was stopped (Ctrl-C).
    #[error("stopped")]
    Stopped,
    /// Writing failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// What the mesher is asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshOptions {
    /// Cells along the longest side of the box.
    pub resolution: u32,
    /// The box to mesh; `None` for the fractal's bounding sphere's cube.
    pub bounds: Option<Bounds>,
    /// The iso level in scene units; `None` for [`grid::default_level`].
    pub level: Option<f32>,
}

impl MeshOptions {
    /// `resolution` cells, the default box and level.
    pub fn new(resolution: u32) -> Self {
        MeshOptions {
            resolution,
            bounds: None,
            level: None,
        }
    }
}

/// A step's finished vertices (numbered from `first`) and triangles, with the step before's
/// vertices, the only others its triangles name.
pub struct Chunk<'a> {
    /// The number of the first vertex of `vertices`.
    pub first: u32,
    /// The vertices made by this step.
    pub vertices: &'a [Vertex],
    /// The triangles made by this step.
    pub faces: &'a [[u32; 3]],
    /// The vertices made by the step before, numbered from `first - previous.len()`.
    pub previous: &'a [Vertex],
}

impl Chunk<'_> {
    /// The vertex numbered `id` (made by this step or the one before).
    pub fn vertex(&self, id: u32) -> &Vertex {
        match id.checked_sub(self.first) {
            Some(n) => &self.vertices[n as usize],
            None => &self.previous[self.previous.len() - (self.first - id) as usize],
        }
    }
}

/// Where the mesher's output goes, a step at a time (from another thread than the run's:
/// a step is written while the next is extracted).
pub trait Sink: Send {
    /// Takes one step's vertices and triangles.
    fn add(&mut self, chunk: &Chunk) -> std::io::Result<()>;
}

/// What a run made, and how it joins the runs beside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Part {
    /// Vertices made.
    pub vertices: u64,
    /// Triangles made.
    pub triangles: u64,
    /// The leading vertices on the run's first plane: the run before made the same ones
    /// (its last `prefix` … from `tail` on), so a stitch drops these and points their
    /// numbers at the run before's.
    pub prefix: u32,
    /// The number of the first vertex on the run's last plane.
    pub tail: u32,
}

/// A layer's finished vertices and triangles, waiting to be written.
struct Layer {
    first: u32,
    vertices: Vec<Vertex>,
    faces: Vec<[u32; 3]>,
}

/// A scene made ready to mesh.
pub struct Mesher<'a> {
    scene: &'a Scene,
    grid: Grid,
    field: Field,
    level: f32,
}

impl<'a> Mesher<'a> {
    /// The grid and field of `scene` for `options`.
    pub fn new(scene: &'a Scene, options: &MeshOptions) -> Result<Self, MeshError> {
        let bounds = match options.bounds {
            Some(b) => b,
            None => {
                // The default level is measured in cells of the default box, found first
                // without its margin.
                let bare = grid::default_bounds(&scene.fractal, 0.0)?;
                let cell = Grid::new(bare, options.resolution)?.cell;
                let level = options
                    .level
                    .unwrap_or_else(|| grid::default_level(scene, cell));
                grid::default_bounds(&scene.fractal, (level as f64).max(0.0) + 1.5 * cell)?
            }
        };
        let grid = Grid::new(bounds, options.resolution)?;
        let level = options
            .level
            .unwrap_or_else(|| grid::default_level(scene, grid.cell));
        if !level.is_finite() {
            return Err(MeshError::Bounds(format!(
                "the level {level} is not a number"
            )));
        }
        Ok(Mesher {
            scene,
            grid,
            field: Field::new(scene, level),
            level,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The iso level in scene units.
    pub fn level(&self) -> f32 {
        self.level
    }

    /// The number of layers (cubes between consecutive planes) along z.
    pub fn layers(&self) -> u32 {
        self.grid.cells[2]
    }

    /// Meshes layers `layers` into `sink`, calling `progress` with the layers done after
    /// each; stops with [`MeshError::Stopped`] soon after `stop` is set.
    pub fn run(
        &self,
        layers: Range<u32>,
        sink: &mut dyn Sink,
        progress: &mut dyn FnMut(u32),
        stop: Option<&AtomicBool>,
    ) -> Result<Part, MeshError> {
        if layers.start >= layers.end || layers.end > self.layers() {
            return Err(MeshError::Layers(layers, self.layers()));
        }
        let stopped = || stop.is_some_and(|s| s.load(Ordering::Relaxed));
        let attributes = Attributes::new(self.scene, &self.field, self.grid.cell);
        let mut ex = Extractor::new(self.grid, layers.start, 0);
        self.field
            .plane(&self.grid, layers.start, ex.plane_buffer());
        let made = ex.start().map_err(|_| MeshError::TooLarge)?;
        let mut previous = attributes.finish(&made.vertices);
        sink.add(&Chunk {
            first: 0,
            vertices: &previous,
            faces: &[],
            previous: &[],
        })?;
        let mut part = Part {
            vertices: previous.len() as u64,
            triangles: 0,
            prefix: previous.len() as u32,
            tail: 0,
        };
        // While one thread extracts a layer, the others sample the plane after it and
        // write the layer before (its attributes found in between, on every thread).
        let (nx, ny) = self.grid.plane_dims();
        let mut next = vec![0.0f32; nx * ny];
        self.field.plane(&self.grid, layers.start + 1, &mut next);
        let mut pending: Option<Layer> = None;
        let write =
            |sink: &mut dyn Sink, pending: &Option<Layer>, previous: &[Vertex]| match pending {
                Some(l) => sink.add(&Chunk {
                    first: l.first,
                    vertices: &l.vertices,
                    faces: &l.faces,
                    previous,
                }),
                None => Ok(()),
            };
        for k in layers.clone() {
            if stopped() {
                return Err(MeshError::Stopped);
            }
            ex.swap_plane(&mut next);
            let (made, ((), written)) = rayon::join(
                || ex.layer(),
                || {
                    rayon::join(
                        || {
                            if k + 2 <= layers.end {
                                self.field.plane(&self.grid, k + 2, &mut next);
                            }
                        },
                        || write(&mut *sink, &pending, &previous),
                    )
                },
            );
            written?;
            let made = made.map_err(|_| MeshError::TooLarge)?;
            let vertices = attributes.finish(&made.vertices);
            part.vertices += vertices.len() as u64;
            part.triangles += made.faces.len() as u64;
            part.tail = made.first;
            let layer = Layer {
                first: made.first,
                vertices,
                faces: made.faces,
            };
            if let Some(done) = pending.replace(layer) {
                previous = done.vertices;
            }
            progress(k + 1 - layers.start);
        }
        write(sink, &pending, &previous)?;
        Ok(part)
    }

    /// The whole mesh in memory.
    pub fn mesh(&self, stop: Option<&AtomicBool>) -> Result<Mesh, MeshError> {
        let mut mesh = Mesh::default();
        self.run(0..self.layers(), &mut mesh, &mut |_| {}, stop)?;
        Ok(mesh)
    }
}

#[cfg(test)]
mod tests;

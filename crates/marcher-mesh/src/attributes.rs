//! Each vertex's normal (the field's gradient) and colour (the scene's colouring).

use crate::Vertex;
use crate::extract::NewVertex;
use crate::grid::Field;
use glam::Vec3;
use marcher_core::Scene;
use marcher_core::lane::V3;
use marcher_core::shade::trap::TrapColoring;
use rayon::prelude::*;

/// What gives the vertices their normals and colours.
pub struct Attributes<'a> {
    field: &'a Field,
    /// Half the central difference's span.
    step: f32,
    coloring: Option<TrapColoring>,
    material: Vec3,
}

impl<'a> Attributes<'a> {
    /// The attributes of `scene`'s mesh on a grid of cells `cell` wide.
    pub fn new(scene: &Scene, field: &'a Field, cell: f64) -> Self {
        let d = scene.material.diffuse;
        Attributes {
            field,
            step: (0.5 * cell) as f32,
            coloring: TrapColoring::new(&scene.orbit_trap),
            material: Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32),
        }
    }

    /// The finished vertices of `made`: f32 positions, unit normals from the field's central
    /// differences half a cell each way (the vertex's outward direction where the gradient
    /// is not a number or vanishes), linear colours from the orbit trap where the scene
    /// colours by one, else the material's diffuse colour.
    pub fn finish(&self, made: &[NewVertex]) -> Vec<Vertex> {
        let positions: Vec<[f32; 3]> = made.iter().map(|v| v.position.map(|c| c as f32)).collect();
        let h = self.step;
        let mut probes = Vec::with_capacity(positions.len() * 6);
        for p in &positions {
            for axis in 0..3 {
                for sign in [1.0, -1.0] {
                    let mut q = *p;
                    q[axis] += sign * h;
                    probes.push(q);
                }
            }
        }
        let mut values = vec![0.0f32; probes.len()];
        self.field.eval_par(&probes, &mut values, 1536);
        let colours: Vec<[f32; 3]> = match &self.coloring {
            None => vec![self.material.to_array(); positions.len()],
            Some(coloring) => positions
                .par_iter()
                .map(|p| {
                    let mut trap = coloring.recorder::<f32>();
                    self.field
                        .fractal()
                        .de(V3::<f32>::splat(Vec3::from(*p)), &mut trap);
                    coloring.diffuse(&trap, self.material).to_array()
                })
                .collect(),
        };
        made.iter()
            .zip(&positions)
            .zip(values.chunks_exact(6))
            .zip(colours)
            .map(|(((v, p), d), colour)| {
                let g = Vec3::new(d[0] - d[1], d[2] - d[3], d[4] - d[5]);
                let normal = match g.try_normalize() {
                    Some(n) if g.is_finite() => n,
                    _ => {
                        let o = v.outward;
                        Vec3::new(o[0] as f32, o[1] as f32, o[2] as f32).normalize_or(Vec3::Z)
                    }
                };
                Vertex {
                    position: *p,
                    normal: normal.to_array(),
                    colour,
                }
            })
            .collect()
    }
}

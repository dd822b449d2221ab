//! Meshes from Python: `mesh` (numpy arrays), `_mesh_part` (a range of layers, for
//! `marcher.distributed`), `mesh_layers`, and `save_mesh` (any of the four formats, written
//! atomically).

use crate::{PyScene, cancellable};
use marcher_mesh::{Bounds, Format, Mesh, MeshError, MeshOptions, Mesher, Part, Vertex};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::path::PathBuf;

fn options(resolution: i64, bounds: Option<[f64; 6]>, level: Option<f32>) -> PyResult<MeshOptions> {
    let resolution = u32::try_from(resolution).unwrap_or(u32::MAX);
    let bounds = bounds
        .map(|[x0, y0, z0, x1, y1, z1]| {
            if [x0, y0, z0, x1, y1, z1].iter().all(|v| v.is_finite()) && x0 < x1 && y0 < y1 && z0 < z1 {
                Ok(Bounds {
                    min: [x0, y0, z0],
                    max: [x1, y1, z1],
                })
            } else {
                Err(PyValueError::new_err(
                    "bounds: give (x0, y0, z0, x1, y1, z1) with each least corner below the greatest",
                ))
            }
        })
        .transpose()?;
    if level.is_some_and(|l| !l.is_finite()) {
        return Err(PyValueError::new_err("level: give a number"));
    }
    Ok(MeshOptions {
        resolution,
        bounds,
        level,
    })
}

fn mesher_error(e: MeshError) -> PyErr {
    match e {
        MeshError::Resolution(_) => PyValueError::new_err(format!("resolution: {e}")),
        MeshError::Bounds(_) | MeshError::Layers(..) => PyValueError::new_err(e.to_string()),
        MeshError::Stopped => PyKeyboardInterrupt::new_err("stopped"),
        e => PyRuntimeError::new_err(e.to_string()),
    }
}

fn pool(threads: Option<i64>) -> PyResult<rayon::ThreadPool> {
    let threads = match threads {
        Some(t) if t < 1 => {
            return Err(PyValueError::new_err(format!(
                "threads: must be 1 or more, got {t}"
            )));
        }
        t => t.map(|t| usize::try_from(t).unwrap_or(usize::MAX)),
    };
    marcher_render::setup::check_threads(threads)
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    marcher_render::pool_of(threads.unwrap_or(0))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Meshes `layers` of `scene` (all without), returning the mesh and how it joins.
fn run(
    py: Python<'_>,
    scene: &PyScene,
    options: &MeshOptions,
    layers: Option<(u32, u32)>,
    threads: Option<i64>,
) -> PyResult<(Mesh, Part)> {
    let scene = scene.drawn()?;
    let mesher = Mesher::new(&scene, options).map_err(mesher_error)?;
    let range = match layers {
        Some((a, b)) => a..b,
        None => 0..mesher.layers(),
    };
    let pool = pool(threads)?;
    let result = cancellable(py, |stop| {
        pool.install(|| {
            let mut mesh = Mesh::default();
            mesher
                .run(range, &mut mesh, &mut |_| {}, Some(stop))
                .map(|part| (mesh, part))
        })
    })?;
    result.map_err(mesher_error)
}

fn to_numpy<'py>(py: Python<'py>, mesh: Mesh) -> PyResult<Bound<'py, PyTuple>> {
    let (nv, nf) = (mesh.vertices.len(), mesh.faces.len());
    let field = |f: fn(&Vertex) -> [f32; 3]| -> PyResult<Bound<'py, PyAny>> {
        Ok(
            PyArray1::from_vec(py, mesh.vertices.iter().flat_map(f).collect())
                .reshape([nv, 3])?
                .into_any(),
        )
    };
    let vertices = field(|v| v.position)?;
    let normals = field(|v| v.normal)?;
    let colours = field(|v| v.colour)?;
    let faces = PyArray1::from_vec(py, mesh.faces.iter().flatten().copied().collect())
        .reshape([nf, 3])?
        .into_any();
    PyTuple::new(py, [vertices, faces, normals, colours])
}

/// Meshes a scene: `(vertices, faces, normals, colours)` as numpy arrays — float32 (V, 3)
/// positions, uint32 (F, 3) triangles counter-clockwise seen from outside, float32 (V, 3)
/// unit normals and float32 (V, 3) linear colours. `resolution` cells along the box's
/// longest side; `bounds = (x0, y0, z0, x1, y1, z1)` (default: the fractal's bounding
/// cube); `level` the iso level in scene units; `min_size` removes pieces whose bounding
/// box's diagonal is shorter; `decimate` simplifies to about that many triangles.
#[pyfunction]
#[pyo3(signature = (scene, resolution = 256, bounds = None, level = None, min_size = None, decimate = None, threads = None))]
#[allow(clippy::too_many_arguments)]
pub fn mesh<'py>(
    py: Python<'py>,
    scene: &PyScene,
    resolution: i64,
    bounds: Option<[f64; 6]>,
    level: Option<f32>,
    min_size: Option<f32>,
    decimate: Option<i64>,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyTuple>> {
    let options = options(resolution, bounds, level)?;
    if min_size.is_some_and(|s| !(s.is_finite() && s >= 0.0)) {
        return Err(PyValueError::new_err("min_size: give a size of 0 or more"));
    }
    if decimate.is_some_and(|n| n < 1) {
        return Err(PyValueError::new_err(
            "decimate: give a number of triangles above 0",
        ));
    }
    let (mut mesh, _) = run(py, scene, &options, None, threads)?;
    py.detach(|| {
        if let Some(s) = min_size {
            mesh.remove_small(s);
        }
        if let Some(n) = decimate {
            mesh.decimate(usize::try_from(n).unwrap_or(usize::MAX));
        }
    });
    to_numpy(py, mesh)
}

/// The number of layers (cells along z) of a scene's mesh grid, and the level used.
#[pyfunction]
#[pyo3(signature = (scene, resolution = 256, bounds = None, level = None))]
pub fn mesh_layers(
    scene: &PyScene,
    resolution: i64,
    bounds: Option<[f64; 6]>,
    level: Option<f32>,
) -> PyResult<(u32, f32)> {
    let options = options(resolution, bounds, level)?;
    let scene = scene.drawn()?;
    let mesher = Mesher::new(&scene, &options).map_err(mesher_error)?;
    Ok((mesher.layers(), mesher.level()))
}

/// Layers `start` to `end` (excluded) of a scene's mesh, for stitching with the parts
/// beside it: `(vertices, faces, normals, colours, prefix, tail)` — the first `prefix`
/// vertices are the part before's from its `tail` on.
#[pyfunction]
#[pyo3(signature = (scene, resolution, start, end, bounds = None, level = None, threads = None))]
#[allow(clippy::too_many_arguments)]
pub fn _mesh_part<'py>(
    py: Python<'py>,
    scene: &PyScene,
    resolution: i64,
    start: u32,
    end: u32,
    bounds: Option<[f64; 6]>,
    level: Option<f32>,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyTuple>> {
    let options = options(resolution, bounds, level)?;
    let (mesh, part) = run(py, scene, &options, Some((start, end)), threads)?;
    let arrays = to_numpy(py, mesh)?;
    let mut items: Vec<Bound<'py, PyAny>> = arrays.iter().collect();
    items.push(part.prefix.into_pyobject(py)?.into_any());
    items.push(part.tail.into_pyobject(py)?.into_any());
    PyTuple::new(py, items)
}

fn rows3<T: numpy::Element + Copy>(
    a: &PyReadonlyArray2<'_, T>,
    what: &str,
) -> PyResult<Vec<[T; 3]>> {
    if a.shape()[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{what}: expected shape (N, 3), got {:?}",
            a.shape()
        )));
    }
    Ok(a.as_array()
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect())
}

/// Writes a mesh to `path` (atomically), in the format its extension names (.ply, .obj,
/// .stl, .glb), as `marcher mesh` writes it. `normals` default to zero, `colours` (linear,
/// 0 to 1) to 0.7 grey.
#[pyfunction]
#[pyo3(signature = (path, vertices, faces, normals = None, colours = None))]
pub fn save_mesh(
    py: Python<'_>,
    path: PathBuf,
    vertices: PyReadonlyArray2<'_, f32>,
    faces: PyReadonlyArray2<'_, u32>,
    normals: Option<PyReadonlyArray2<'_, f32>>,
    colours: Option<PyReadonlyArray2<'_, f32>>,
) -> PyResult<()> {
    let format = Format::of_path(&path).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{}: name the mesh .ply, .obj, .stl or .glb",
            path.display()
        ))
    })?;
    let positions = rows3(&vertices, "vertices")?;
    let n = positions.len();
    let normals = normals.map(|a| rows3(&a, "normals")).transpose()?;
    let colours = colours.map(|a| rows3(&a, "colours")).transpose()?;
    for (what, len) in [
        ("normals", normals.as_ref().map(Vec::len)),
        ("colours", colours.as_ref().map(Vec::len)),
    ] {
        if let Some(len) = len
            && len != n
        {
            return Err(PyValueError::new_err(format!(
                "{what}: {len} rows for {n} vertices"
            )));
        }
    }
    if let Some(bad) = positions.iter().flatten().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "vertices: {bad} is not a finite coordinate"
        )));
    }
    let faces = rows3(&faces, "faces")?;
    if faces.is_empty() {
        return Err(PyValueError::new_err("faces: the mesh has no triangles"));
    }
    if let Some(bad) = faces.iter().flatten().find(|i| **i as usize >= n) {
        return Err(PyValueError::new_err(format!("faces: vertex {bad} of {n}")));
    }
    let mesh = Mesh {
        vertices: (0..n)
            .map(|i| Vertex {
                position: positions[i],
                normal: normals.as_ref().map_or([0.0; 3], |v| v[i]),
                colour: colours.as_ref().map_or([0.7; 3], |v| v[i]),
            })
            .collect(),
        faces,
    };
    py.detach(|| {
        let target = marcher_render::output::Target::of(&path).map_err(std::io::Error::other)?;
        let spill = target.scratch_dir();
        let comment = "Marcher mesh";
        let (staged, _) = marcher_render::output::stage(&target, None, |w| {
            mesh.write(format, &spill, comment, w)
        })?;
        staged.commit().map(|_| ())
    })
    .map_err(|e| PyOSError::new_err(format!("{}: cannot write: {e}", path.display())))
}

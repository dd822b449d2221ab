//! The mesh formats: binary PLY (positions, normals, 8-bit sRGB colours), OBJ (with the
//! common `v x y z r g b` colour extension and `vn` normals), binary STL (facet normals,
//! no colours) and binary glTF (`.glb`: positions, normals, linear `COLOR_0`, u32 indices;
//! its JSON made with `gltf-json`).
//!
//! A [`Writer`] is a [`Sink`]: the mesher hands it a layer at a time and it appends the
//! layer's records to two unnamed spill files (vertices, triangles), so memory stays at a
//! layer's worth whatever the mesh's size; [`Writer::finish`] then writes the header, which
//! needs the counts, and copies the spills after it.

use crate::{Chunk, Mesh, Sink, Vertex};
use std::fs::File;
use std::io::{self, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::Path;

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Binary little-endian PLY.
    Ply,
    /// Wavefront OBJ (text).
    Obj,
    /// Binary STL.
    Stl,
    /// Binary glTF 2.0.
    Glb,
}

impl Format {
    /// The format a file name's extension names (`.ply`, `.obj`, `.stl`, `.glb`; any case).
    pub fn of_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "ply" => Format::Ply,
            "obj" => Format::Obj,
            "stl" => Format::Stl,
            "glb" => Format::Glb,
            _ => return None,
        })
    }

    /// The format's extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Ply => "ply",
            Format::Obj => "obj",
            Format::Stl => "stl",
            Format::Glb => "glb",
        }
    }
}

/// Linear 0–1 to 8-bit sRGB.
fn srgb8(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// Streams a mesh into spill files, then writes the file.
pub struct Writer {
    format: Format,
    vertices: BufWriter<File>,
    faces: BufWriter<File>,
    vertex_count: u64,
    face_count: u64,
    min: [f32; 3],
    max: [f32; 3],
    comment: String,
    /// The last colour converted to 8-bit sRGB, and what it gave (most meshes have one).
    last_colour: ([f32; 3], [u8; 3]),
}

impl Writer {
    /// A writer of `format` whose spill files are made (unnamed, gone when dropped) in
    /// `spill_dir`; `comment` goes into the header where the format has one (one line).
    pub fn new(format: Format, spill_dir: &Path, comment: &str) -> io::Result<Writer> {
        Ok(Writer {
            format,
            vertices: BufWriter::with_capacity(1 << 20, tempfile::tempfile_in(spill_dir)?),
            faces: BufWriter::with_capacity(1 << 20, tempfile::tempfile_in(spill_dir)?),
            vertex_count: 0,
            face_count: 0,
            min: [f32::MAX; 3],
            max: [f32::MIN; 3],
            comment: comment.replace(['\n', '\r'], " "),
            last_colour: ([0.0; 3], [0; 3]),
        })
    }

    /// Vertices and triangles so far.
    pub fn counts(&self) -> (u64, u64) {
        (self.vertex_count, self.face_count)
    }

    /// Writes the whole file to `out`.
    pub fn finish(self, out: &mut dyn Write) -> io::Result<()> {
        let Writer {
            format,
            vertices,
            faces,
            vertex_count: nv,
            face_count: nf,
            ..
        } = self;
        let rewound = |w: BufWriter<File>| -> io::Result<File> {
            let mut f = w.into_inner().map_err(|e| e.into_error())?;
            f.seek(SeekFrom::Start(0))?;
            Ok(f)
        };
        let (mut vertices, mut faces) = (rewound(vertices)?, rewound(faces)?);
        match format {
            Format::Ply => {
                write!(
                    out,
                    "ply\nformat binary_little_endian 1.0\ncomment {}\nelement vertex {nv}\n\
                     property float x\nproperty float y\nproperty float z\n\
                     property float nx\nproperty float ny\nproperty float nz\n\
                     property uchar red\nproperty uchar green\nproperty uchar blue\n\
                     element face {nf}\nproperty list uchar uint vertex_indices\nend_header\n",
                    self.comment
                )?;
            }
            Format::Obj => writeln!(out, "# {}\n# {nv} vertices, {nf} triangles", self.comment)?,
            Format::Stl => {
                let count = u32::try_from(nf).map_err(|_| too_large("STL", "2³² triangles"))?;
                let mut header = [b' '; 80];
                let text = format!("binary STL: {}", self.comment);
                let n = text.len().min(80);
                header[..n].copy_from_slice(&text.as_bytes()[..n]);
                out.write_all(&header)?;
                out.write_all(&count.to_le_bytes())?;
            }
            Format::Glb => {
                let json = glb_json(nv, nf, self.min, self.max, &self.comment)?;
                let json_len = json.len().next_multiple_of(4);
                let bin_len = nv * 36 + nf * 12;
                let total = 12 + 8 + json_len as u64 + 8 + bin_len;
                let total = u32::try_from(total).map_err(|_| too_large("glTF binary", "4 GiB"))?;
                out.write_all(b"glTF")?;
                out.write_all(&2u32.to_le_bytes())?;
                out.write_all(&total.to_le_bytes())?;
                out.write_all(&(json_len as u32).to_le_bytes())?;
                out.write_all(b"JSON")?;
                out.write_all(&json)?;
                out.write_all(&b"   "[..json_len - json.len()])?;
                out.write_all(&(bin_len as u32).to_le_bytes())?;
                out.write_all(b"BIN\0")?;
            }
        }
        copy(&mut vertices, out)?;
        copy(&mut faces, out)?;
        out.flush()
    }

    fn vertex(&mut self, v: &Vertex) -> io::Result<()> {
        for a in 0..3 {
            self.min[a] = self.min[a].min(v.position[a]);
            self.max[a] = self.max[a].max(v.position[a]);
        }
        if self.last_colour.0 != v.colour {
            self.last_colour = (v.colour, v.colour.map(srgb8));
        }
        let srgb = self.last_colour.1;
        let w = &mut self.vertices;
        match self.format {
            Format::Ply => {
                for x in v.position.iter().chain(&v.normal) {
                    w.write_all(&x.to_le_bytes())?;
                }
                w.write_all(&srgb)?;
            }
            Format::Obj => {
                let [x, y, z] = v.position;
                let [r, g, b] = srgb.map(|c| c as f32 / 255.0);
                let [nx, ny, nz] = v.normal;
                writeln!(w, "v {x} {y} {z} {r:.4} {g:.4} {b:.4}\nvn {nx} {ny} {nz}")?;
            }
            Format::Stl => {}
            Format::Glb => {
                for x in v.position.iter().chain(&v.normal).chain(&v.colour) {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
        }
        Ok(())
    }

    fn face(&mut self, f: [u32; 3], chunk: &Chunk) -> io::Result<()> {
        let w = &mut self.faces;
        match self.format {
            Format::Ply => {
                w.write_all(&[3])?;
                for i in f {
                    w.write_all(&i.to_le_bytes())?;
                }
            }
            Format::Obj => {
                let [a, b, c] = f.map(|i| i as u64 + 1);
                writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
            }
            Format::Stl => {
                let [a, b, c] = f.map(|i| chunk.vertex(i).position);
                let n = facet_normal(a, b, c);
                for x in n.iter().chain(&a).chain(&b).chain(&c) {
                    w.write_all(&x.to_le_bytes())?;
                }
                w.write_all(&[0, 0])?;
            }
            Format::Glb => {
                for i in f {
                    w.write_all(&i.to_le_bytes())?;
                }
            }
        }
        Ok(())
    }
}

impl Sink for Writer {
    fn add(&mut self, chunk: &Chunk) -> io::Result<()> {
        for v in chunk.vertices {
            self.vertex(v)?;
        }
        for f in chunk.faces {
            self.face(*f, chunk)?;
        }
        self.vertex_count += chunk.vertices.len() as u64;
        self.face_count += chunk.faces.len() as u64;
        Ok(())
    }
}

impl Mesh {
    /// Writes the mesh in `format` to `out`, its spill files in `spill_dir`.
    pub fn write(
        &self,
        format: Format,
        spill_dir: &Path,
        comment: &str,
        out: &mut dyn Write,
    ) -> io::Result<()> {
        let mut w = Writer::new(format, spill_dir, comment)?;
        w.add(&Chunk {
            first: 0,
            vertices: &self.vertices,
            faces: &self.faces,
            previous: &[],
        })?;
        w.finish(out)
    }
}

fn too_large(format: &str, limit: &str) -> io::Error {
    io::Error::other(format!(
        "the mesh is too large for {format} (at most {limit}); lower the resolution or choose PLY or OBJ"
    ))
}

fn copy(from: &mut File, to: &mut dyn Write) -> io::Result<()> {
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = from.read(&mut buf)?;
        if n == 0 {
            return Ok(());
        }
        to.write_all(&buf[..n])?;
    }
}

/// The unit normal of triangle a, b, c (counter-clockwise), zero for a degenerate one.
fn facet_normal(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [f32; 3] {
    let u = [0, 1, 2].map(|i| b[i] as f64 - a[i] as f64);
    let v = [0, 1, 2].map(|i| c[i] as f64 - a[i] as f64);
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 {
        n.map(|x| (x / len) as f32)
    } else {
        [0.0; 3]
    }
}

/// The glTF document of a mesh of `nv` interleaved vertices (position, normal, colour:
/// 36 bytes) followed by `nf` triangles of u32 indices, in the file's one buffer.
fn glb_json(nv: u64, nf: u64, min: [f32; 3], max: [f32; 3], comment: &str) -> io::Result<Vec<u8>> {
    use gltf_json as json;
    use json::validation::Checked::Valid;
    use json::validation::USize64;
    use std::collections::BTreeMap;

    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(comment.to_string()),
            ..Default::default()
        },
        ..Default::default()
    };
    let buffer = root.push(json::Buffer {
        byte_length: USize64(nv * 36 + nf * 12),
        extensions: None,
        extras: Default::default(),
        uri: None,
    });
    let vertices = root.push(json::buffer::View {
        buffer,
        byte_length: USize64(nv * 36),
        byte_offset: Some(USize64(0)),
        byte_stride: Some(json::buffer::Stride(36)),
        extensions: None,
        extras: Default::default(),
        target: Some(Valid(json::buffer::Target::ArrayBuffer)),
    });
    let indices = root.push(json::buffer::View {
        buffer,
        byte_length: USize64(nf * 12),
        byte_offset: Some(USize64(nv * 36)),
        byte_stride: None,
        extensions: None,
        extras: Default::default(),
        target: Some(Valid(json::buffer::Target::ElementArrayBuffer)),
    });
    let accessor =
        |view, offset: u64, count: u64, ty, component, bounds: Option<([f32; 3], [f32; 3])>| {
            json::Accessor {
                buffer_view: Some(view),
                byte_offset: Some(USize64(offset)),
                count: USize64(count),
                component_type: Valid(json::accessor::GenericComponentType(component)),
                extensions: None,
                extras: Default::default(),
                type_: Valid(ty),
                min: bounds.map(|b| json::Value::from(b.0.to_vec())),
                max: bounds.map(|b| json::Value::from(b.1.to_vec())),
                normalized: false,
                sparse: None,
            }
        };
    use json::accessor::{ComponentType, Type};
    let position = root.push(accessor(
        vertices,
        0,
        nv,
        Type::Vec3,
        ComponentType::F32,
        Some((min, max)),
    ));
    let normal = root.push(accessor(
        vertices,
        12,
        nv,
        Type::Vec3,
        ComponentType::F32,
        None,
    ));
    let colour = root.push(accessor(
        vertices,
        24,
        nv,
        Type::Vec3,
        ComponentType::F32,
        None,
    ));
    let index = root.push(accessor(
        indices,
        0,
        nf * 3,
        Type::Scalar,
        ComponentType::U32,
        None,
    ));
    let attributes = BTreeMap::from([
        (Valid(json::mesh::Semantic::Positions), position),
        (Valid(json::mesh::Semantic::Normals), normal),
        (Valid(json::mesh::Semantic::Colors(0)), colour),
    ]);
    let mesh = root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(index),
            material: None,
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    });
    let node = root.push(json::Node {
        mesh: Some(mesh),
        ..Default::default()
    });
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        nodes: vec![node],
    });
    root.scene = Some(scene);
    json::serialize::to_vec(&root).map_err(io::Error::other)
}

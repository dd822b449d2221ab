//! A mesh in memory: its topology checks, its volume and area, the removal of small
//! components (the dust a fractal leaves) and decimation (meshoptimizer's simplifier).

use crate::{Chunk, Sink, Vertex};

/// A triangle mesh in memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// The triangles, counter-clockwise seen from outside.
    pub faces: Vec<[u32; 3]>,
}

impl Sink for Mesh {
    fn add(&mut self, chunk: &Chunk) -> std::io::Result<()> {
        debug_assert_eq!(chunk.first as usize, self.vertices.len());
        self.vertices.extend_from_slice(chunk.vertices);
        self.faces.extend_from_slice(chunk.faces);
        Ok(())
    }
}

/// What a mesh's topology is, counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Topology {
    /// Edges with one triangle (holes).
    pub boundary_edges: u64,
    /// Edges with more than two triangles.
    pub nonmanifold_edges: u64,
    /// Edges whose two triangles run them the same way (inconsistent orientation).
    pub misoriented_edges: u64,
    /// Triangles with a repeated vertex or no area.
    pub degenerate: u64,
    /// Connected components (by shared vertices).
    pub components: u64,
    /// Vertices no triangle uses.
    pub unused_vertices: u64,
}

impl Topology {
    /// Watertight, manifold, consistently oriented and without degenerate triangles.
    pub fn is_clean(&self) -> bool {
        self.boundary_edges == 0
            && self.nonmanifold_edges == 0
            && self.misoriented_edges == 0
            && self.degenerate == 0
    }
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i] as f64 - b[i] as f64)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Union–find over vertex numbers.
struct Sets(Vec<u32>);

impl Sets {
    fn new(n: usize) -> Self {
        Sets((0..n as u32).collect())
    }
    fn find(&mut self, mut a: u32) -> u32 {
        while self.0[a as usize] != a {
            let up = self.0[self.0[a as usize] as usize];
            self.0[a as usize] = up;
            a = up;
        }
        a
    }
    fn join(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            // The smaller number becomes the root, so the result does not depend on order.
            let (lo, hi) = (a.min(b), a.max(b));
            self.0[hi as usize] = lo;
        }
    }
}

impl Mesh {
    /// The counts of [`Topology`].
    pub fn topology(&self) -> Topology {
        let mut t = Topology::default();
        let mut half: Vec<(u32, u32)> = Vec::with_capacity(self.faces.len() * 3);
        for f in &self.faces {
            let [a, b, c] = *f;
            let p = |i: u32| self.vertices[i as usize].position;
            let area = cross(sub(p(b), p(a)), sub(p(c), p(a)));
            if a == b || b == c || c == a || area == [0.0; 3] {
                t.degenerate += 1;
            }
            half.extend([(a, b), (b, c), (c, a)]);
        }
        // Each undirected edge: its half-edges, sorted so both directions sit together.
        let mut keyed: Vec<(u32, u32, bool)> = half
            .iter()
            .map(|&(a, b)| (a.min(b), a.max(b), a < b))
            .collect();
        keyed.sort_unstable();
        let mut n = 0;
        while n < keyed.len() {
            let mut m = n;
            while m < keyed.len() && keyed[m].0 == keyed[n].0 && keyed[m].1 == keyed[n].1 {
                m += 1;
            }
            let forward = keyed[n..m].iter().filter(|e| e.2).count();
            match m - n {
                1 => t.boundary_edges += 1,
                2 if forward != 1 => t.misoriented_edges += 1,
                2 => {}
                _ => t.nonmanifold_edges += 1,
            }
            n = m;
        }
        let (labels, used) = self.components();
        t.components = labels
            .iter()
            .zip(&used)
            .filter(|(l, u)| **u && l.0 == l.1)
            .count() as u64;
        t.unused_vertices = used.iter().filter(|u| !**u).count() as u64;
        t
    }

    /// Each vertex's component (its root, the least vertex of it, beside the vertex's own
    /// number) and whether any triangle uses it.
    fn components(&self) -> (Vec<(u32, u32)>, Vec<bool>) {
        let mut sets = Sets::new(self.vertices.len());
        let mut used = vec![false; self.vertices.len()];
        for f in &self.faces {
            sets.join(f[0], f[1]);
            sets.join(f[1], f[2]);
            f.iter().for_each(|v| used[*v as usize] = true);
        }
        let labels = (0..self.vertices.len() as u32)
            .map(|v| (sets.find(v), v))
            .collect();
        (labels, used)
    }

    /// The enclosed volume (positive for an outward-facing closed mesh), by the divergence
    /// theorem.
    pub fn volume(&self) -> f64 {
        self.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| self.vertices[i as usize].position.map(|x| x as f64));
                let bc = cross(b, c);
                (a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]) / 6.0
            })
            .sum()
    }

    /// The surface area.
    pub fn area(&self) -> f64 {
        self.faces
            .iter()
            .map(|f| {
                let p = |i: u32| self.vertices[i as usize].position;
                let n = cross(sub(p(f[1]), p(f[0])), sub(p(f[2]), p(f[0])));
                0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
            })
            .sum()
    }

    /// Removes the components whose bounding box's diagonal is shorter than `min_size`
    /// (scene units); returns how many were removed.
    pub fn remove_small(&mut self, min_size: f32) -> usize {
        let (labels, used) = self.components();
        let mut lo = vec![[f32::MAX; 3]; self.vertices.len()];
        let mut hi = vec![[f32::MIN; 3]; self.vertices.len()];
        for (v, (root, _)) in labels.iter().enumerate() {
            let p = self.vertices[v].position;
            let r = *root as usize;
            for a in 0..3 {
                lo[r][a] = lo[r][a].min(p[a]);
                hi[r][a] = hi[r][a].max(p[a]);
            }
        }
        let small = |r: usize| {
            let d: f32 = (0..3).map(|a| (hi[r][a] - lo[r][a]).powi(2)).sum();
            d.sqrt() < min_size
        };
        let removed = labels
            .iter()
            .zip(&used)
            .filter(|((root, v), u)| **u && root == v && small(*root as usize))
            .count();
        self.faces
            .retain(|f| !small(labels[f[0] as usize].0 as usize));
        self.compact();
        removed
    }

    /// Simplifies the mesh towards `triangles` triangles (meshoptimizer's edge collapses,
    /// which keep the topology), then drops the vertices left unused. Returns the relative
    /// error of the result (as a fraction of the mesh's extent).
    pub fn decimate(&mut self, triangles: usize) -> f32 {
        if triangles >= self.faces.len() {
            return 0.0;
        }
        let positions: Vec<[f32; 3]> = self.vertices.iter().map(|v| v.position).collect();
        let indices: Vec<u32> = self.faces.iter().flatten().copied().collect();
        let adapter = meshopt::VertexDataAdapter::new(
            bytemuck::cast_slice(&positions),
            std::mem::size_of::<[f32; 3]>(),
            0,
        )
        .expect("positions of three floats");
        let mut error = 0.0f32;
        let kept = meshopt::simplify(
            &indices,
            &adapter,
            triangles * 3,
            1.0,
            meshopt::SimplifyOptions::None,
            Some(&mut error),
        );
        self.faces = kept.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        self.compact();
        error
    }

    /// Drops unused vertices, keeping the order of the rest.
    fn compact(&mut self) {
        let mut map = vec![u32::MAX; self.vertices.len()];
        for f in &self.faces {
            for v in f {
                map[*v as usize] = 0;
            }
        }
        let mut kept = Vec::new();
        for (v, m) in map.iter_mut().enumerate() {
            if *m == 0 {
                *m = kept.len() as u32;
                kept.push(self.vertices[v]);
            }
        }
        for f in &mut self.faces {
            *f = f.map(|v| map[v as usize]);
        }
        self.vertices = kept;
    }
}

//! Surface extraction: marching cubes with every face's ambiguity decided by the face alone.
//!
//! The mesh's vertices are the points where the field crosses zero along the grid's edges
//! (linear interpolation, at least [`EDGE_MARGIN`] of the edge from either end). Inside a
//! cube, each of its six faces joins its crossing points in pairs by segments that cut off
//! the face's inside corners; a face with four crossings (inside corners on one diagonal) is
//! decided by the asymptotic decider of the bilinear interpolant (Nielson and Hamann, 1991):
//! the inside corners are joined through the face where the product of their values exceeds
//! the outside pair's. Both cubes that share a face compute that from the same four values,
//! so they draw the same segments: the surface has no cracks. The segments of a cube close
//! into cycles (each crossing point ends one segment and starts another), each cycle a
//! polygon triangulated inside the cube: as a fan from one of its points where no diagonal
//! of the fan lies in a face of the cube, else as a fan about its centroid (a new vertex).
//!
//! Why this makes a closed, oriented 2-manifold: an edge between two crossing points in
//! one face is a segment of that face, drawn by the two cubes beside it, each of whose
//! polygons holds it once, with opposite directions (the face is walked counter-clockwise
//! as seen from outside each cube, so the two cubes walk it oppositely). Every other edge
//! lies inside one cube and belongs to two triangles of one fan. Each segment runs from the
//! point where the face's boundary enters the inside to where it leaves, which orients every
//! triangle counter-clockwise seen from outside the surface: normals point from the inside
//! (negative field) outward.
//!
//! The vertices are numbered in the order they are made, layer by layer (the cubes between
//! planes k and k+1): first the crossings on plane k+1's x and y edges, then those on the
//! layer's z edges, then the centroids. Plane k's crossings were made by the layer before
//! (or, for the first plane of a run, by [`Extractor::start`]), which is what lets a run
//! over a range of layers be stitched to the run over the layers before it.

use crate::grid::Grid;

/// The least part of an edge between a crossing and either end of the edge: a crossing at a
/// sample that is exactly zero would otherwise put the crossings of all its edges at one
/// point (triangles of no area).
pub const EDGE_MARGIN: f64 = 0.01;

const NONE: u32 = u32::MAX;

/// The cube's corners are numbered dx + 2·dy + 4·dz; its edges by their corner pairs.
const EDGE_CORNERS: [[usize; 2]; 12] = [
    [0, 1],
    [2, 3],
    [4, 5],
    [6, 7],
    [0, 2],
    [1, 3],
    [4, 6],
    [5, 7],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];

/// Each face's corners, counter-clockwise as seen from outside the cube: −x, +x, −y, +y,
/// −z, +z.
const FACES: [[usize; 4]; 6] = [
    [0, 4, 6, 2],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 2, 3, 1],
    [4, 5, 7, 6],
];

/// The edge joining two corners (12 where they share none).
const EDGE_OF: [[u8; 8]; 8] = {
    let mut t = [[12u8; 8]; 8];
    let mut e = 0;
    while e < 12 {
        let [a, b] = EDGE_CORNERS[e];
        t[a][b] = e as u8;
        t[b][a] = e as u8;
        e += 1;
    }
    t
};

/// The faces each edge lies in, as bits.
const EDGE_FACES: [u8; 12] = {
    let mut t = [0u8; 12];
    let mut e = 0;
    while e < 12 {
        let [a, b] = EDGE_CORNERS[e];
        let mut f = 0;
        while f < 6 {
            let q = FACES[f];
            let has_a = q[0] == a || q[1] == a || q[2] == a || q[3] == a;
            let has_b = q[0] == b || q[1] == b || q[2] == b || q[3] == b;
            if has_a && has_b {
                t[e] |= 1 << f;
            }
            f += 1;
        }
        e += 1;
    }
    t
};

/// A vertex made by the extraction, before its attributes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewVertex {
    /// Where it is.
    pub position: [f64; 3],
    /// An outward direction, for where the field's gradient gives none: along its edge
    /// from the inside sample to the outside one, or a centroid's polygon's normal.
    pub outward: [f64; 3],
}

/// What one step of the extraction made: vertices numbered from `first`, and triangles
/// (counter-clockwise seen from outside).
#[derive(Clone, Debug, Default)]
pub struct Made {
    /// The number of the first vertex made.
    pub first: u32,
    /// The vertices made, in their order.
    pub vertices: Vec<NewVertex>,
    /// The triangles made.
    pub faces: Vec<[u32; 3]>,
}

/// Extracts a run of layers, one at a time, in memory proportional to one plane.
pub struct Extractor {
    grid: Grid,
    nx: usize,
    ny: usize,
    below: Vec<f32>,
    above: Vec<f32>,
    /// Vertex numbers on the x edges (nx − 1 per row) and y edges (nx per row, ny − 1
    /// rows) of the planes below and above, and on the layer's z edges.
    xe_below: Vec<u32>,
    ye_below: Vec<u32>,
    xe_above: Vec<u32>,
    ye_above: Vec<u32>,
    ze: Vec<u32>,
    /// The samples' signs (1 inside), packed 64 to a word, `words` words a row, of the
    /// planes below and above: the scans of edges and cubes skip 64 samples of one sign
    /// at a time.
    bits_below: Vec<u64>,
    bits_above: Vec<u64>,
    words: usize,
    /// Positions of the vertices numbered from `window_first`: those made by the step
    /// before and this one, all a layer's triangles can name.
    window: Vec<[f64; 3]>,
    window_first: u32,
    next: u64,
    k: u32,
}

/// Why an extraction stops.
#[derive(Debug, PartialEq, Eq)]
pub struct TooManyVertices;

impl Extractor {
    /// An extractor starting at plane `k` of `grid`, numbering vertices from `first`.
    pub fn new(grid: Grid, k: u32, first: u32) -> Extractor {
        let (nx, ny) = grid.plane_dims();
        let n = nx * ny;
        let words = nx.div_ceil(64);
        Extractor {
            grid,
            nx,
            ny,
            below: vec![0.0; n],
            above: vec![0.0; n],
            xe_below: vec![NONE; (nx - 1) * ny],
            ye_below: vec![NONE; nx * (ny - 1)],
            xe_above: vec![NONE; (nx - 1) * ny],
            ye_above: vec![NONE; nx * (ny - 1)],
            ze: vec![NONE; n],
            bits_below: vec![0; words * ny],
            bits_above: vec![0; words * ny],
            words,
            window: Vec::new(),
            window_first: first,
            next: first as u64,
            k,
        }
    }

    /// The buffer the next plane's values go into.
    pub fn plane_buffer(&mut self) -> &mut [f32] {
        &mut self.above
    }

    /// Puts `plane` (a plane's values) in as the next plane, giving back the buffer it
    /// replaces, so the plane after can be sampled while this one is extracted.
    pub fn swap_plane(&mut self, plane: &mut Vec<f32>) {
        debug_assert_eq!(plane.len(), self.above.len());
        std::mem::swap(&mut self.above, plane);
    }

    /// Takes the first plane (already in [`plane_buffer`](Self::plane_buffer)) and makes
    /// its crossings.
    pub fn start(&mut self) -> Result<Made, TooManyVertices> {
        let mut made = Made {
            first: self.next as u32,
            ..Made::default()
        };
        self.plane_crossings(self.k, &mut made)?;
        self.finish_step(&made);
        Ok(made)
    }

    /// Takes the next plane (already in the plane buffer) and extracts the layer below it.
    pub fn layer(&mut self) -> Result<Made, TooManyVertices> {
        let mut made = Made {
            first: self.next as u32,
            ..Made::default()
        };
        let k = self.k;
        self.plane_crossings(k + 1, &mut made)?;
        self.z_crossings(k, &mut made)?;
        let mut window = std::mem::take(&mut self.window);
        window.extend(made.vertices.iter().map(|v| v.position));
        let w = self.words;
        let last = last_word_mask(self.nx - 1);
        for j in 0..self.ny - 1 {
            for word in 0..w {
                // A cube is crossed unless its eight corners have one sign.
                let (mut all, mut any) = (!0u64, 0u64);
                for rows in [&self.bits_below, &self.bits_above] {
                    for r in [&rows[j * w..(j + 1) * w], &rows[(j + 1) * w..(j + 2) * w]] {
                        let (a, b) = (r[word], shifted(r, word));
                        all &= a & b;
                        any |= a | b;
                    }
                }
                let mut crossed = any & !all;
                if word == w - 1 {
                    crossed &= last;
                }
                while crossed != 0 {
                    let i = word * 64 + crossed.trailing_zeros() as usize;
                    crossed &= crossed - 1;
                    self.cube(i, j, &mut window, &mut made)?;
                }
            }
        }
        self.window = window;
        self.k += 1;
        self.finish_step(&made);
        Ok(made)
    }

    /// After a step: the plane above becomes the plane below, and the window keeps what
    /// this step made.
    fn finish_step(&mut self, made: &Made) {
        std::mem::swap(&mut self.below, &mut self.above);
        std::mem::swap(&mut self.xe_below, &mut self.xe_above);
        std::mem::swap(&mut self.ye_below, &mut self.ye_above);
        std::mem::swap(&mut self.bits_below, &mut self.bits_above);
        self.window.clear();
        self.window.extend(made.vertices.iter().map(|v| v.position));
        self.window_first = made.first;
    }

    fn number(&mut self, made: &mut Made, v: NewVertex) -> Result<u32, TooManyVertices> {
        if self.next >= NONE as u64 {
            return Err(TooManyVertices);
        }
        let n = self.next as u32;
        self.next += 1;
        made.vertices.push(v);
        Ok(n)
    }

    /// The crossing on the edge from sample `a` (value `fa`) along `axis` to the next
    /// sample (value `fb`).
    fn crossing(&self, a: [f64; 3], fa: f32, fb: f32, axis: usize) -> NewVertex {
        let (fa, fb) = (fa as f64, fb as f64);
        let t = (fa / (fa - fb)).clamp(EDGE_MARGIN, 1.0 - EDGE_MARGIN);
        let mut position = a;
        position[axis] += t * self.grid.cell;
        let mut outward = [0.0; 3];
        outward[axis] = if fa < 0.0 { 1.0 } else { -1.0 };
        NewVertex { position, outward }
    }

    /// The crossings of plane `k`'s x and y edges (its values in `above`), after packing
    /// its signs. Only crossed edges get a number: the others are never looked up.
    fn plane_crossings(&mut self, k: u32, made: &mut Made) -> Result<(), TooManyVertices> {
        let (nx, ny, w) = (self.nx, self.ny, self.words);
        let v = std::mem::take(&mut self.above);
        let mut bits = std::mem::take(&mut self.bits_above);
        for (row, out) in v.chunks_exact(nx).zip(bits.chunks_exact_mut(w)) {
            out.fill(0);
            for (i, x) in row.iter().enumerate() {
                out[i / 64] |= ((*x < 0.0) as u64) << (i % 64);
            }
        }
        let mut xe = std::mem::take(&mut self.xe_above);
        let mut ye = std::mem::take(&mut self.ye_above);
        let result = (|| {
            let last = last_word_mask(nx - 1);
            for j in 0..ny {
                let r = &bits[j * w..(j + 1) * w];
                for word in 0..w {
                    let mut crossed = r[word] ^ shifted(r, word);
                    if word == w - 1 {
                        crossed &= last;
                    }
                    while crossed != 0 {
                        let i = word * 64 + crossed.trailing_zeros() as usize;
                        crossed &= crossed - 1;
                        let (fa, fb) = (v[j * nx + i], v[j * nx + i + 1]);
                        let c = self.crossing(self.grid.point(i as u32, j as u32, k), fa, fb, 0);
                        xe[j * (nx - 1) + i] = self.number(made, c)?;
                    }
                }
            }
            let last = last_word_mask(nx);
            for j in 0..ny - 1 {
                let (r0, r1) = (&bits[j * w..(j + 1) * w], &bits[(j + 1) * w..(j + 2) * w]);
                for word in 0..w {
                    let mut crossed = r0[word] ^ r1[word];
                    if word == w - 1 {
                        crossed &= last;
                    }
                    while crossed != 0 {
                        let i = word * 64 + crossed.trailing_zeros() as usize;
                        crossed &= crossed - 1;
                        let (fa, fb) = (v[j * nx + i], v[(j + 1) * nx + i]);
                        let c = self.crossing(self.grid.point(i as u32, j as u32, k), fa, fb, 1);
                        ye[j * nx + i] = self.number(made, c)?;
                    }
                }
            }
            Ok(())
        })();
        self.xe_above = xe;
        self.ye_above = ye;
        self.above = v;
        self.bits_above = bits;
        result
    }

    /// The crossings of the z edges between plane `k` (below) and `k + 1` (above).
    fn z_crossings(&mut self, k: u32, made: &mut Made) -> Result<(), TooManyVertices> {
        let (nx, ny, w) = (self.nx, self.ny, self.words);
        for j in 0..ny {
            for word in 0..w {
                let mut crossed = self.bits_below[j * w + word] ^ self.bits_above[j * w + word];
                while crossed != 0 {
                    let i = word * 64 + crossed.trailing_zeros() as usize;
                    crossed &= crossed - 1;
                    let at = j * nx + i;
                    let (fa, fb) = (self.below[at], self.above[at]);
                    let c = self.crossing(self.grid.point(i as u32, j as u32, k), fa, fb, 2);
                    self.ze[at] = self.number(made, c)?;
                }
            }
        }
        Ok(())
    }

    /// The triangles of cube (i, j) of the layer.
    fn cube(
        &mut self,
        i: usize,
        j: usize,
        window: &mut Vec<[f64; 3]>,
        made: &mut Made,
    ) -> Result<(), TooManyVertices> {
        let nx = self.nx;
        let at = |dx: usize, dy: usize| (j + dy) * nx + i + dx;
        let v: [f32; 8] = [
            self.below[at(0, 0)],
            self.below[at(1, 0)],
            self.below[at(0, 1)],
            self.below[at(1, 1)],
            self.above[at(0, 0)],
            self.above[at(1, 0)],
            self.above[at(0, 1)],
            self.above[at(1, 1)],
        ];
        let mut mask = 0u8;
        for (c, x) in v.iter().enumerate() {
            mask |= ((*x < 0.0) as u8) << c;
        }
        if mask == 0 || mask == 0xff {
            return Ok(());
        }
        let inside = |c: usize| mask >> c & 1 == 1;
        let xr = nx - 1;
        let ids: [u32; 12] = [
            self.xe_below[j * xr + i],
            self.xe_below[(j + 1) * xr + i],
            self.xe_above[j * xr + i],
            self.xe_above[(j + 1) * xr + i],
            self.ye_below[j * nx + i],
            self.ye_below[j * nx + i + 1],
            self.ye_above[j * nx + i],
            self.ye_above[j * nx + i + 1],
            self.ze[at(0, 0)],
            self.ze[at(1, 0)],
            self.ze[at(0, 1)],
            self.ze[at(1, 1)],
        ];

        // next[e]: the crossing that the segment starting at edge e's crossing ends at.
        let mut next = [12u8; 12];
        for q in FACES {
            let edge = |n: usize| EDGE_OF[q[n % 4]][q[(n + 1) % 4]] as usize;
            let crossed: [bool; 4] = [0, 1, 2, 3].map(|n| inside(q[n]) != inside(q[(n + 1) % 4]));
            match crossed.iter().filter(|c| **c).count() {
                0 => {}
                2 => {
                    // The edge entering the inside (outside corner first) starts the
                    // segment; the one leaving it ends it.
                    let enter = (0..4).find(|n| crossed[*n] && !inside(q[*n])).expect("two");
                    let leave = (0..4).find(|n| crossed[*n] && inside(q[*n])).expect("two");
                    next[edge(enter)] = edge(leave) as u8;
                }
                _ => {
                    // Inside corners on one diagonal: the asymptotic decider.
                    let (ins, outs) = if inside(q[0]) {
                        ([q[0], q[2]], [q[1], q[3]])
                    } else {
                        ([q[1], q[3]], [q[0], q[2]])
                    };
                    let joined = v[ins[0]] * v[ins[1]] > v[outs[0]] * v[outs[1]];
                    for (n, &corner) in q.iter().enumerate() {
                        // Corner n between edges n − 1 and n.
                        let (before, after) = (edge(n + 3), edge(n));
                        if inside(corner) && !joined {
                            next[before] = after as u8;
                        } else if !inside(corner) && joined {
                            next[after] = before as u8;
                        }
                    }
                }
            }
        }

        let mut seen = [false; 12];
        for e0 in 0..12 {
            if next[e0] == 12 || seen[e0] {
                continue;
            }
            let mut cycle: [usize; 12] = [0; 12];
            let mut len = 0;
            let mut e = e0;
            while !seen[e] {
                seen[e] = true;
                cycle[len] = e;
                len += 1;
                e = next[e] as usize;
                debug_assert!(e < 12, "every crossing starts a segment");
            }
            self.polygon(&cycle[..len], &ids, window, made)?;
        }
        Ok(())
    }

    fn position(&self, window: &[[f64; 3]], id: u32) -> [f64; 3] {
        window[(id - self.window_first) as usize]
    }

    /// Triangulates one cycle of a cube's segments (its edges `cycle`, vertex numbers by
    /// edge in `ids`).
    fn polygon(
        &mut self,
        cycle: &[usize],
        ids: &[u32; 12],
        window: &mut Vec<[f64; 3]>,
        made: &mut Made,
    ) -> Result<(), TooManyVertices> {
        let k = cycle.len();
        let id = |n: usize| ids[cycle[n % k]];
        debug_assert!(k >= 3 && (0..k).all(|n| id(n) != NONE));
        if k == 3 {
            made.faces.push([id(0), id(1), id(2)]);
            return Ok(());
        }
        let mut pts = [[0.0f64; 3]; 12];
        for (n, p) in pts.iter_mut().enumerate().take(k) {
            *p = self.position(window, id(n));
        }
        let pts = &pts[..k];
        // The fan apex whose diagonals all leave the cube's faces, with the fattest thinnest
        // triangle.
        let mut best: Option<(usize, f64)> = None;
        for a in 0..k {
            let in_face =
                (2..k - 1).any(|s| EDGE_FACES[cycle[a]] & EDGE_FACES[cycle[(a + s) % k]] != 0);
            if in_face {
                continue;
            }
            let quality = (1..k - 1)
                .map(|s| shape2(pts[a], pts[(a + s) % k], pts[(a + s + 1) % k]))
                .fold(f64::INFINITY, f64::min);
            if best.is_none_or(|(_, q)| quality > q) {
                best = Some((a, quality));
            }
        }
        match best {
            Some((a, q)) if q > 1e-12 => {
                for s in 1..k - 1 {
                    made.faces.push([id(a), id(a + s), id(a + s + 1)]);
                }
            }
            _ => {
                let mut c = [0.0; 3];
                for p in pts {
                    (0..3).for_each(|x| c[x] += p[x] / k as f64);
                }
                let outward = newell(pts);
                let centre = self.number(
                    made,
                    NewVertex {
                        position: c,
                        outward,
                    },
                )?;
                window.push(c);
                for n in 0..k {
                    made.faces.push([centre, id(n), id(n + 1)]);
                }
            }
        }
        Ok(())
    }
}

/// Word `w` of a row of packed bits shifted down by one (bit i holds bit i + 1).
#[inline]
fn shifted(r: &[u64], w: usize) -> u64 {
    (r[w] >> 1) | r.get(w + 1).map_or(0, |x| x << 63)
}

/// The bits of the last word of a row that stand for the first `n` positions.
fn last_word_mask(n: usize) -> u64 {
    match n % 64 {
        0 => !0,
        r => (1u64 << r) - 1,
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm2(a: [f64; 3]) -> f64 {
    a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
}

/// A triangle's shape, squared: (twice its area over its longest side squared)², 0 for a
/// degenerate triangle, ¾ for an equilateral one.
fn shape2(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let area2 = norm2(cross(sub(b, a), sub(c, a)));
    let longest = norm2(sub(b, a)).max(norm2(sub(c, b))).max(norm2(sub(a, c)));
    if longest > 0.0 {
        area2 / (longest * longest)
    } else {
        0.0
    }
}

/// A polygon's normal by Newell's method (its vector area).
fn newell(pts: &[[f64; 3]]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for (m, p) in pts.iter().enumerate() {
        let q = pts[(m + 1) % pts.len()];
        n[0] += (p[1] - q[1]) * (p[2] + q[2]);
        n[1] += (p[2] - q[2]) * (p[0] + q[0]);
        n[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    n
}

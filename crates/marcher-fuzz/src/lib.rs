//! The bodies of Marcher's fuzz targets, shared by the cargo-fuzz targets in `fuzz/`
//! (nightly, libFuzzer) and by this crate's tests (stable, with [`Mutator`]).
//!
//! Each body takes any bytes and must return normally: a panic is a bug found. The readers
//! may refuse their input — that is what they are for — but must say so with an error.
//!
//! - [`toml`]: the TOML reader, and its round trip (a scene it reads, written out with
//!   [`marcher_scene::to_toml_string`], reads back to the same text);
//! - [`seed`]: the reader of the seed's configuration and scene files;
//! - [`png`]: the reader of scenes embedded in PNGs;
//! - [`render`]: scene → validate → a one-pixel render, whose colour must be finite.
#![warn(missing_docs)]

use marcher_core::Fractal;
use marcher_core::Scene;
use marcher_core::params::ParamValue;
use marcher_core::scene::MarchMethod;
use std::path::{Path, PathBuf};

/// The fuzz targets, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// [`toml`].
    Toml,
    /// [`seed`].
    Seed,
    /// [`png`].
    Png,
    /// [`render`].
    Render,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 4] = [Target::Toml, Target::Seed, Target::Png, Target::Render];

    /// The target's name: its file in `fuzz/fuzz_targets/` and its folder of reproducers.
    pub fn name(self) -> &'static str {
        match self {
            Target::Toml => "toml",
            Target::Seed => "seed",
            Target::Png => "png",
            Target::Render => "render",
        }
    }

    /// The target with this name.
    pub fn from_name(name: &str) -> Option<Target> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Runs the target's body on `data`; true when its reader accepted `data`.
    pub fn run(self, data: &[u8]) -> bool {
        match self {
            Target::Toml => toml(data),
            Target::Seed => seed(data),
            Target::Png => png(data),
            Target::Render => render(data),
        }
    }
}

/// The file name the scene readers are given, for their messages.
const FILE: &str = "fuzz.toml";

/// The byte that splits a [`seed`] input into the configuration and the scene file it
/// names (never part of UTF-8 text).
pub const SEED_SPLIT: u8 = 0xFF;

/// The TOML reader: `data` (as UTF-8, invalid sequences replaced) read with
/// [`marcher_scene::from_toml_str`]. A scene it accepts must survive the round trip: written
/// with [`marcher_scene::to_toml_string`], it reads back, and is written the same again.
/// True when the reader accepted `data`.
pub fn toml(data: &[u8]) -> bool {
    let text = String::from_utf8_lossy(data);
    let Ok(scene) = marcher_scene::from_toml_str(&text, FILE) else {
        return false;
    };
    round_trip(&scene);
    true
}

/// Asserts that `scene`, written as TOML, reads back and is written the same again.
fn round_trip(scene: &Scene) {
    let written = marcher_scene::to_toml_string(scene);
    let again = match marcher_scene::from_toml_str(&written, "written.toml") {
        Ok(s) => s,
        Err(e) => panic!("a scene that was read cannot be read back once written: {e}\n{written}"),
    };
    let rewritten = marcher_scene::to_toml_string(&again);
    assert!(
        written == rewritten,
        "a scene written, read back and written again changed:\n--- first\n{written}\n--- second\n{rewritten}"
    );
}

/// The reader of the seed's files: `data` up to the first [`SEED_SPLIT`] byte is the
/// configuration file (`Configuration.txt`), the rest is whatever scene file it names
/// (both as UTF-8, invalid sequences replaced). A scene it accepts must be a valid one.
/// True when the reader accepted `data`.
pub fn seed(data: &[u8]) -> bool {
    let (config, scene_file) = match data.iter().position(|&b| b == SEED_SPLIT) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let config = String::from_utf8_lossy(config);
    let scene_file = String::from_utf8_lossy(scene_file).into_owned();
    let read = marcher_scene::legacy::read_with(Path::new("Configuration.txt"), &config, |_| {
        Ok(scene_file)
    });
    let Ok(loaded) = read else {
        return false;
    };
    if let Err(v) = marcher_scene::validate(&loaded.scene) {
        panic!(
            "the seed's reader gave a scene that fails validation: {}: {}",
            v.field, v.message
        );
    }
    true
}

/// The reader of scenes embedded in PNGs: [`marcher_scene::embedded_scene`] on `data`, and
/// the text it finds read as TOML. The same runs again on `data` with every chunk's CRC
/// set right (when one was wrong), so that mutations get past the checksums into the
/// chunks themselves. True when a scene was found and read, either way.
pub fn png(data: &[u8]) -> bool {
    let read = png_once(data);
    match fix_png_crcs(data) {
        Some(fixed) => png_once(&fixed) || read,
        None => read,
    }
}

fn png_once(data: &[u8]) -> bool {
    match marcher_scene::embedded_scene(data) {
        Ok(Some(text)) => marcher_scene::from_toml_str(&text, FILE).is_ok(),
        _ => false,
    }
}

/// The most work [`render`] renders a pixel for, in formula iterations (see [`work`]).
/// The slowest pixels found at this bound take about 12 ms (a Kifs kept from escaping,
/// marched in steps too short to arrive), the corpus's take under 0.2 ms. Scenes beyond
/// it are passed over, not changed.
pub const MAX_WORK: u64 = 1 << 20;

/// An upper estimate of the formula iterations one pixel of `scene` costs (one sample):
/// the steps of its ray (marching plus refinement plus the normal's six samples), and of
/// one shadow ray per light where shadows are on, times the iterations of one distance
/// estimate (or inside test). The random marcher samples lane by lane, in scalar code: it
/// counts 64 times (measured: a sample of it costs as much as 64 packet iterations do, or
/// more). Formulas of the plane iterate once per lane.
pub fn work(scene: &Scene) -> u64 {
    let f = &scene.fractal;
    if f.plane().is_some() {
        return iterations(f);
    }
    let m = &scene.march;
    let refine = u64::from(m.refine_steps);
    let steps = match m.method {
        MarchMethod::Sphere => u64::from(m.max_steps) + refine,
        MarchMethod::Brute => u64::from(m.brute_steps) + refine.max(16),
        MarchMethod::BruteRandom => 64 * (u64::from(m.brute_steps) + refine.max(16)),
    };
    let shadow_rays = if scene.lighting.shadows {
        scene.lights.len() as u64
    } else {
        0
    };
    let trace = match m.method {
        // Shadow rays of the sphere tracer take up to `max_steps`.
        MarchMethod::Sphere => steps + 6 + shadow_rays * u64::from(m.max_steps),
        _ => steps * (1 + shadow_rays) + 6,
    };
    trace.saturating_mul(iterations(f))
}

/// The iterations of one distance estimate of `f`: its `iterations` parameter (1 for
/// formulas without one), summed over the members of a combination, times the steps run
/// in each (with their repeats) for a hybrid.
fn iterations(f: &Fractal) -> u64 {
    match f {
        Fractal::Hybrid(h) => {
            let steps: u64 = h.steps().iter().map(|s| u64::from(s.repeat)).sum();
            u64::from(h.settings.iterations) * steps.max(1)
        }
        Fractal::Combine(c) => c
            .members()
            .iter()
            .map(|m| iterations(m.fractal()))
            .sum::<u64>()
            .max(1),
        _ => match f.get("iterations") {
            Some(ParamValue::Int(n)) => n.max(1) as u64,
            _ => 1,
        },
    }
}

/// Scene → validate → a one-pixel render: `data` read as in [`toml`]; a scene it accepts
/// is made one pixel of one sample, and, unless its [`work`] exceeds [`MAX_WORK`], it must
/// still be valid and render to a finite colour. True when it was rendered.
pub fn render(data: &[u8]) -> bool {
    let text = String::from_utf8_lossy(data);
    let Ok(mut scene) = marcher_scene::from_toml_str(&text, FILE) else {
        return false;
    };
    scene.image.width = 1;
    scene.image.height = 1;
    scene.image.samples = 1;
    if work(&scene) > MAX_WORK {
        return false;
    }
    if let Err(v) = marcher_scene::validate(&scene) {
        panic!(
            "a valid scene fails validation as one pixel: {}: {}",
            v.field, v.message
        );
    }
    render_pixel(&scene);
    true
}

/// Renders the one pixel of `scene` and checks its colour.
fn render_pixel(scene: &Scene) {
    // One worker, started once: a pool per render would start a thread per input.
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    let pool = POOL.get_or_init(|| marcher_render::pool_of(1).expect("one render thread"));
    let opts = marcher_render::RenderOptions {
        threads: None,
        ..Default::default()
    };
    let film = match pool.install(|| marcher_render::render(scene, &opts)) {
        Ok(film) => film,
        Err(e) => panic!("a valid one-pixel scene does not render: {e}"),
    };
    assert_eq!(film.color.len(), 1, "one pixel");
    let c = film.color[0];
    assert!(
        c.iter().all(|x| x.is_finite()),
        "the pixel's colour is not finite: {c:?}"
    );
}

/// The most bytes one allocation of [`LimitedAlloc`] may ask for: 1 GiB.
pub const ALLOC_LIMIT: usize = 1 << 30;

/// The system allocator, aborting the process on an allocation of more than
/// [`ALLOC_LIMIT`] bytes (an input that makes a reader reserve what its length cannot
/// justify). The fuzz targets and the tests install it with `#[global_allocator]`, so that
/// an over-limit allocation is a crash with or without a sanitizer.
pub struct LimitedAlloc;

impl LimitedAlloc {
    fn check(size: usize) {
        if size > ALLOC_LIMIT {
            use std::io::Write;
            // No formatting: nothing here may allocate.
            let _ = std::io::stderr()
                .write_all(b"marcher-fuzz: an allocation of more than 1 GiB; aborting\n");
            std::process::abort();
        }
    }
}

// SAFETY: every call is passed on to `System` unchanged, after a check that allocates
// nothing.
unsafe impl std::alloc::GlobalAlloc for LimitedAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        Self::check(layout.size());
        // SAFETY: the caller's guarantees for `layout` are `System`'s.
        unsafe { std::alloc::System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        Self::check(layout.size());
        // SAFETY: as for `alloc`.
        unsafe { std::alloc::System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        Self::check(new_size);
        // SAFETY: `ptr` and `layout` came from this allocator, that is from `System`.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: as for `realloc`.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

/// `data` with the CRC of every whole chunk after the PNG signature recomputed, or `None`
/// when it is not a PNG or every CRC was right.
pub fn fix_png_crcs(data: &[u8]) -> Option<Vec<u8>> {
    const SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    if !data.starts_with(SIGNATURE) {
        return None;
    }
    let mut out = data.to_vec();
    let mut changed = false;
    let mut i = SIGNATURE.len();
    while i + 8 <= out.len() {
        let len = u32::from_be_bytes([out[i], out[i + 1], out[i + 2], out[i + 3]]) as usize;
        let Some(end) = (i + 8).checked_add(len) else {
            break;
        };
        if end + 4 > out.len() {
            break;
        }
        let crc = crc32(&out[i + 4..end]).to_be_bytes();
        if out[end..end + 4] != crc {
            out[end..end + 4].copy_from_slice(&crc);
            changed = true;
        }
        i = end + 4;
    }
    changed.then_some(out)
}

/// The CRC-32 of PNG chunks (ISO 3309), bit by bit.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// The start of a PNG: its signature and every chunk before the image data, then an empty
/// `IDAT` and the `IEND` — all the scene reader looks at, without the image (a short seed
/// for a fuzzer). `None` when `png` is not a PNG with whole chunks up to its image data.
pub fn png_head(png: &[u8]) -> Option<Vec<u8>> {
    const SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    if !png.starts_with(SIGNATURE) {
        return None;
    }
    let mut i = SIGNATURE.len();
    loop {
        let header = png.get(i..i + 8)?;
        let len = u32::from_be_bytes([header[0], header[1], header[2], header[3]]) as usize;
        if &header[4..8] == b"IDAT" {
            break;
        }
        i = i.checked_add(12 + len).filter(|&e| e <= png.len())?;
    }
    let mut out = png[..i].to_vec();
    for kind in [b"IDAT", b"IEND"] {
        out.extend_from_slice(&[0, 0, 0, 0]);
        out.extend_from_slice(kind);
        out.extend_from_slice(&crc32(kind).to_be_bytes());
    }
    Some(out)
}

/// The repository's root (this crate sits in `crates/marcher-fuzz`).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The folder of the reproducers of the bugs found by `target` (fixed ones: replayed by the
/// tests), `crates/marcher-fuzz/regressions/<target>`.
pub fn regressions_dir(target: Target) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("regressions")
        .join(target.name())
}

/// Every file in `dir` (not recursing), sorted by name; none when it does not exist.
pub fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

/// Every file under `dir` whose name ends with `suffix`, recursively, sorted.
fn files_under(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for p in files_in(&d) {
            if p.to_string_lossy().ends_with(suffix) {
                out.push(p);
            }
        }
        if let Ok(entries) = std::fs::read_dir(&d) {
            dirs.extend(
                entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.is_dir()),
            );
        }
    }
    out.sort();
    out
}

/// One input of a seed corpus: a name for the file it is written to, and its bytes.
#[derive(Clone, Debug)]
pub struct Seed {
    /// A file name, unique within the target's corpus (`julia.toml`, `plane__julia.toml`).
    pub name: String,
    /// The input.
    pub data: Vec<u8>,
}

/// The seed corpus of `target`, from the repository's files:
///
/// - `toml` and `render`: every TOML scene under `scenes/`;
/// - `seed`: each of `scenes/legacy/`'s configuration files with the scene file it names
///   after a [`SEED_SPLIT`] byte, and each scene file alone;
/// - `png`: the PNGs of `docs/gallery`, `docs/images` and `tests/golden` (the first two
///   embed their scenes), cut to their chunks before the image data by [`png_head`], and
///   the small ones (under 16 KiB) whole as well.
pub fn corpus(target: Target) -> Vec<Seed> {
    let root = repo_root();
    let scenes = root.join("scenes");
    let name_of = |p: &Path, base: &Path| {
        p.strip_prefix(base)
            .unwrap_or(p)
            .to_string_lossy()
            .replace(['/', '\\'], "__")
    };
    let read = |p: &Path| std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    match target {
        Target::Toml | Target::Render => {
            let mut out = Vec::new();
            for p in files_under(&scenes, ".toml") {
                let data = read(&p);
                let name = name_of(&p, &scenes);
                if let Some(fixed) = texture_made_absolute(&data, p.parent().unwrap_or(&scenes)) {
                    out.push(Seed {
                        name: format!("{name}__absolute_texture"),
                        data: fixed,
                    });
                }
                out.push(Seed { name, data });
            }
            out
        }
        Target::Seed => {
            let legacy = scenes.join("legacy");
            let mut out = Vec::new();
            for p in files_under(&legacy, ".txt") {
                let text = read(&p);
                let name = name_of(&p, &legacy);
                let named = String::from_utf8_lossy(&text).lines().find_map(|l| {
                    let (key, value) = l.split_once(':')?;
                    key.trim()
                        .eq_ignore_ascii_case("scene")
                        .then(|| value.trim().trim_matches(['"', '\'']).to_owned())
                });
                let mut data = text;
                if let Some(scene_file) = named {
                    data.push(SEED_SPLIT);
                    data.extend(read(&legacy.join(scene_file)));
                }
                out.push(Seed { name, data });
            }
            out
        }
        Target::Png => {
            let mut out = Vec::new();
            for dir in ["docs/gallery", "docs/images", "tests/golden"] {
                for p in files_under(&root.join(dir), ".png") {
                    let data = read(&p);
                    let name = name_of(&p, &root);
                    if let Some(head) = png_head(&data) {
                        out.push(Seed {
                            name: format!("head__{name}"),
                            data: head,
                        });
                    }
                    if data.len() < 16 << 10 {
                        out.push(Seed { name, data });
                    }
                }
            }
            out
        }
    }
}

/// The TOML scene `data` with its `texture = "…"` path resolved against `dir`, the
/// scene file's folder (the bodies read scenes as if from the current folder, where a
/// relative texture path would not be found); `None` without a texture line.
fn texture_made_absolute(data: &[u8], dir: &Path) -> Option<Vec<u8>> {
    let text = std::str::from_utf8(data).ok()?;
    let mut found = false;
    let lines: Vec<String> = text
        .lines()
        .map(|line| {
            let value = line
                .strip_prefix("texture")
                .and_then(|rest| rest.trim_start().strip_prefix('='))
                .and_then(|v| v.trim().strip_prefix('"')?.split('"').next());
            match value {
                Some(rel) if !found => {
                    found = true;
                    let path = dir.join(rel);
                    let path = std::fs::canonicalize(&path).unwrap_or(path);
                    format!("texture = {:?}", path.display().to_string())
                }
                _ => line.to_owned(),
            }
        })
        .collect();
    found.then(|| (lines.join("\n") + "\n").into_bytes())
}

/// A small deterministic byte mutator (xorshift64*), for fuzzing on stable: bit flips,
/// random bytes, insertions, deletions, duplications, splices from another input, tokens
/// of the scene formats, and numbers replaced by extreme ones.
#[derive(Clone, Debug)]
pub struct Mutator {
    state: u64,
}

/// Numbers that break naive readers: the limits of f64, f32, u32 and i64, signed zeros,
/// non-finite values, subnormals, and TOML's other spellings.
pub const EXTREME_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "-0",
    "-0.0",
    "0",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "4294967296",
    "4294967295",
    "-4294967296",
    "2147483648",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "99999999999999999999999999",
    "3.4028235e38",
    "3.5e38",
    "1e-45",
    "1e-320",
    "5e-324",
    "1e-300",
    "65535",
    "65536",
    "1000000",
    "1000001",
    "-1",
    "1e6",
    "0x7fffffff",
    "0o777",
    "0b1",
    "1_000",
    "1.0000001",
    "0.9999999",
];

/// Pieces of the scene formats (TOML and the seed's files) worth inserting.
pub const TOKENS: &[&str] = &[
    "\n",
    " = ",
    "=",
    "\"",
    "'",
    "\"\"\"",
    "'''",
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    ",",
    ".",
    "#",
    ":",
    "(",
    ")",
    "\\u0000",
    "\u{feff}",
    "\r\n",
    "version = 1\n",
    "[image]\n",
    "[camera]\n",
    "[march]\n",
    "[fractal]\n",
    "[[fractal.member]]\n",
    "[[fractal.member.member]]\n",
    "member = [{}]",
    "[material]\n",
    "[lighting]\n",
    "[[light]]\n",
    "light = []\n",
    "[clip]\n",
    "[orbit_trap]\n",
    "[background]\n",
    "[output]\n",
    "type = \"union\"\n",
    "type = \"intersection\"\n",
    "type = \"difference\"\n",
    "type = \"quat_julia\"\n",
    "type = \"kifs\"\n",
    "type = \"sierpinski\"\n",
    "type = \"sphere\"\n",
    "type = \"spheres\"\n",
    "type = \"mandelbrot2d\"\n",
    "type = \"julia2d\"\n",
    "type = \"point\"\n",
    "type = \"directional\"\n",
    "method = \"brute\"\n",
    "method = \"brute_random\"\n",
    "precision = \"f64\"\n",
    "enabled = true\n",
    "shadows = true\n",
    "iterations = ",
    "max_steps = ",
    "true",
    "false",
    "1979-05-27T07:32:00Z",
    "Scene: ",
    "Window: 1\n",
    "WindowSize: ",
    "DistanceEstimator: ",
    "ActivateOT: 1\n",
    "OTType: ",
    "CAMERA: ",
    "LIGHT: ",
    "SP: ",
    "ATTENUATION: ",
    "(0, 0, 0)",
    "(1, 1, 1, 1)",
];

impl Mutator {
    /// A mutator whose choices follow from `seed`.
    pub fn new(seed: u64) -> Self {
        Mutator {
            state: seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
        }
    }

    /// The next pseudo-random number.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A number in `0..n` (0 for `n == 0`).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }

    fn range_in(&mut self, len: usize) -> (usize, usize) {
        let start = self.below(len + 1);
        let n = self.below((len - start).min(64) + 1);
        (start, start + n)
    }

    /// Changes `data` by one to four mutations, splicing from `other` if chosen, and keeps
    /// it at most `max_len` bytes long.
    pub fn mutate(&mut self, data: &mut Vec<u8>, other: &[u8], max_len: usize) {
        for _ in 0..1 + self.below(4) {
            self.mutate_once(data, other);
        }
        data.truncate(max_len);
    }

    fn mutate_once(&mut self, data: &mut Vec<u8>, other: &[u8]) {
        let len = data.len();
        match self.below(10) {
            0 if len > 0 => {
                let i = self.below(len);
                data[i] ^= 1 << self.below(8);
            }
            1 if len > 0 => {
                let i = self.below(len);
                data[i] = self.next_u64() as u8;
            }
            2 => {
                let i = self.below(len + 1);
                let n = 1 + self.below(8);
                let bytes: Vec<u8> = (0..n).map(|_| self.next_u64() as u8).collect();
                data.splice(i..i, bytes);
            }
            3 if len > 0 => {
                let (a, b) = self.range_in(len);
                data.drain(a..b);
            }
            4 if len > 0 => {
                let (a, b) = self.range_in(len);
                let piece = data[a..b].to_vec();
                let at = self.below(len + 1);
                data.splice(at..at, piece);
            }
            5 if !other.is_empty() => {
                // Splice: a piece of `other` replaces a piece of `data`.
                let (a, b) = self.range_in(other.len());
                let (c, d) = self.range_in(len);
                data.splice(c..d, other[a..b].iter().copied());
            }
            6 | 7 => {
                if !self.replace_number(data) {
                    self.insert_token(data, EXTREME_NUMBERS);
                }
            }
            _ => self.insert_token(data, TOKENS),
        }
    }

    fn insert_token(&mut self, data: &mut Vec<u8>, tokens: &[&str]) {
        let token = tokens[self.below(tokens.len())].as_bytes();
        // At a line's start half the time, where keys and tables go.
        let mut at = self.below(data.len() + 1);
        if self.below(2) == 0 {
            while at > 0 && data[at - 1] != b'\n' {
                at -= 1;
            }
        }
        data.splice(at..at, token.iter().copied());
    }

    /// Replaces one number of `data` (a run of digits, signs, dots and exponents that
    /// holds a digit) by an extreme one; false when `data` has none.
    fn replace_number(&mut self, data: &mut Vec<u8>) -> bool {
        let numeric = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E');
        let mut numbers = Vec::new();
        let mut i = 0;
        while i < data.len() {
            if numeric(data[i]) {
                let start = i;
                while i < data.len() && numeric(data[i]) {
                    i += 1;
                }
                if data[start..i].iter().any(u8::is_ascii_digit) {
                    numbers.push((start, i));
                }
            } else {
                i += 1;
            }
        }
        if numbers.is_empty() {
            return false;
        }
        let (a, b) = numbers[self.below(numbers.len())];
        let with = EXTREME_NUMBERS[self.below(EXTREME_NUMBERS.len())].as_bytes();
        data.splice(a..b, with.iter().copied());
        true
    }
}

/// What a run of [`exercise`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Exercised {
    /// Inputs run: the corpus and the mutations.
    pub runs: usize,
    /// Mutated inputs that the target's reader accepted.
    pub accepted: usize,
    /// Inputs that ran into a bug already reported ([`open_bug`]), passed over.
    pub open_bugs: usize,
}

/// The open bug (reported, not fixed yet) that `data` runs into in `target`, if any; its
/// reproducers are in `regressions/open/<target>/`. The stable tests count these inputs
/// and pass over them, so that they keep testing everything else; the fuzz targets still
/// stop on them.
///
/// None is open now. (The last one, orbit-trap palettes beyond f32's range rendering an
/// infinite pixel, is fixed: its reproducers are `regressions/render/palette_*`.) A case
/// reads like `Target::Render => (scene has the bug's trait).then_some("what it is")`.
pub fn open_bug(target: Target, data: &[u8]) -> Option<&'static str> {
    let _ = data;
    match target {
        Target::Toml | Target::Seed | Target::Png | Target::Render => None,
    }
}

/// Runs `target`'s body over its whole [`corpus`], then over `mutations` mutated inputs,
/// mutated by `seed`'s [`Mutator`]: each from the last mutated input that the reader
/// accepted, or (a quarter of the time, and until one is accepted) from a corpus entry.
/// An input that panics on an [`open_bug`] is counted and passed over.
pub fn exercise(target: Target, mutations: usize, seed: u64) -> Result<Exercised, String> {
    exercise_body(
        target.name(),
        &corpus(target),
        |d| target.run(d),
        |d| open_bug(target, d).is_some(),
        mutations,
        seed,
    )
}

/// [`exercise`] with any `body` (true: the input was accepted), `corpus` and test for
/// open bugs (`known`: true for an input whose panic is already reported). Any other
/// panicking input is written to the system's temporary folder, and the error names that
/// file, the input and the panic's message.
pub fn exercise_body(
    name: &str,
    corpus: &[Seed],
    body: impl Fn(&[u8]) -> bool + std::panic::RefUnwindSafe,
    known: impl Fn(&[u8]) -> bool,
    mutations: usize,
    seed: u64,
) -> Result<Exercised, String> {
    assert!(!corpus.is_empty(), "the {name} corpus is empty");
    let mut runs = 0;
    let mut open_bugs = 0;
    let mut check = |data: &[u8], what: &str| -> Result<bool, String> {
        runs += 1;
        match caught(|| body(data)) {
            Err(_) if known(data) => {
                open_bugs += 1;
                return Ok(false);
            }
            result => result,
        }
        .map_err(|message| {
            let path =
                std::env::temp_dir().join(format!("marcher-fuzz-{name}-{}", std::process::id()));
            let saved = match std::fs::write(&path, data) {
                Ok(()) => format!("saved to {}", path.display()),
                Err(e) => format!("not saved: {e}"),
            };
            format!("target {name} panicked on {what} ({saved}): {message}")
        })
    };
    for s in corpus {
        check(&s.data, &format!("corpus input {}", s.name))?;
    }
    let mut m = Mutator::new(seed);
    let max_len = corpus.iter().map(|s| s.data.len()).max().unwrap_or(0) * 2 + 64;
    let mut base: Option<Vec<u8>> = None;
    let mut accepted = 0;
    for i in 0..mutations {
        let mut input = match &base {
            Some(b) if m.below(4) != 0 => b.clone(),
            _ => corpus[m.below(corpus.len())].data.clone(),
        };
        let other = &corpus[m.below(corpus.len())].data;
        m.mutate(&mut input, other, max_len);
        if check(&input, &format!("mutation {i} of seed {seed:#x}"))? {
            accepted += 1;
            base = Some(input);
        }
    }
    Ok(Exercised {
        runs,
        accepted,
        open_bugs,
    })
}

/// Runs `target` on every reproducer in `dir` (fixed bugs: [`regressions_dir`]); the error
/// names the first file that panics and the panic's message. Returns the files run.
pub fn replay(target: Target, dir: &Path) -> Result<usize, String> {
    let files = files_in(dir);
    for p in &files {
        let data = std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()))?;
        caught(|| target.run(&data)).map_err(|m| format!("{}: {m}", p.display()))?;
    }
    Ok(files.len())
}

/// Runs `f`, returning a panic's message as the error (the panic hook still prints it,
/// with the backtrace where asked for).
pub fn caught<R>(f: impl FnOnce() -> R + std::panic::UnwindSafe) -> Result<R, String> {
    std::panic::catch_unwind(f).map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into())
    })
}

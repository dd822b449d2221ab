//! Checkpoints of a long render, so that one killed (even by SIGKILL, or a power cut after
//! its last write-back) resumes where it was and gives the bytes it would have given.
//!
//! A checkpoint is a file of the bands already rendered, each appended as it finishes: a
//! header naming what is rendered (the complete scene, the region, whether the AOVs are
//! kept), then records of `y`, `rows`, `width`, the pixels and a CRC-32 of it all. Every
//! pixel is a function of the scene and its coordinates alone, so a band read back is the
//! band that would be rendered, to the bit, whatever the thread count or packet width of
//! either run. A record cut short by a kill, or damaged, ends the file: it and anything
//! after it are rendered again.

use marcher_core::{PixelValue, Scene};
use std::collections::HashMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

const MAGIC: &[u8; 16] = b"marcher resume 3";

/// What decides a render's pixels, as a checkpoint's key: the complete scene (`toml`, as
/// embedded in its PNG), the version of Marcher (another version may render other bits),
/// and CRC-32s of the texels of the texture and the environment map (the scene names their
/// files, whose content may change under the same name).
pub fn key_of(scene: &Scene, toml: &str) -> String {
    let crc = |t: &marcher_core::texture::Texture| {
        let mut h = crc32fast::Hasher::new();
        for v in t.texels() {
            for c in v.to_array() {
                h.update(&c.to_le_bytes());
            }
        }
        h.finalize()
    };
    let texture = scene.orbit_trap.texture_image.as_deref().map(crc);
    let environment = (scene.background.environment_image.as_deref()).map(|e| crc(e.texture()));
    format!(
        "marcher {}\ntexture {texture:?}\nenvironment {environment:?}\n{toml}",
        env!("CARGO_PKG_VERSION")
    )
}

/// Bytes of one pixel in a record: colour, and with AOVs depth, normal, steps, ambient
/// occlusion and albedo.
fn pixel_bytes(aovs: bool) -> usize {
    if aovs { 48 } else { 12 }
}

/// The finished bands of a render, read from its checkpoint file, and the file that the
/// bands finished from now on are appended to.
pub struct Checkpoint {
    path: PathBuf,
    aovs: bool,
    file: Mutex<File>,
    /// Where each saved band's pixels are in the file, by its first row: its rows and the
    /// offset of its pixels (read when the band is restored, not held in memory).
    saved: Mutex<HashMap<u32, (u32, u64)>>,
    restored_rows: std::sync::atomic::AtomicUsize,
}

impl std::fmt::Debug for Checkpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Checkpoint")
            .field("path", &self.path)
            .finish()
    }
}

/// What a checkpoint file held when it was opened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Found {
    /// No checkpoint was there; a new one was started.
    Nothing,
    /// A checkpoint of this very render: this many rows of it are done.
    Rows(usize),
    /// A checkpoint of another scene, size or set of outputs, now replaced by a new one.
    Other,
}

impl Checkpoint {
    /// The checkpoint of rendering `key` (the complete scene and what else decides the
    /// pixels: the caller's description, compared byte for byte) at `path`, with its
    /// finished bands, or a new empty one where there is none, or one of something else.
    pub fn open(path: &Path, key: &str, aovs: bool) -> std::io::Result<(Checkpoint, Found)> {
        let mut header = MAGIC.to_vec();
        header.push(aovs as u8);
        header.extend_from_slice(&(key.len() as u64).to_le_bytes());
        header.extend_from_slice(key.as_bytes());
        // Only a regular file is a checkpoint: a link there is not followed (it could
        // lead anywhere), a device or anything else is refused.
        let existing = match std::fs::symlink_metadata(path) {
            Ok(m) if m.is_file() => Some(no_follow(path, false)?),
            Ok(_) => {
                return Err(std::io::Error::other(format!(
                    "{} is not a regular file; remove it to start over",
                    marcher_scene::input::shown(path)
                )));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(e),
        };
        let mut saved = HashMap::new();
        let mut found = Found::Nothing;
        let mut good_end = 0u64;
        if let Some(mut f) = existing {
            let mut head = vec![0u8; header.len()];
            if f.read_exact(&mut head).is_ok() && head == header {
                good_end = header.len() as u64;
                while let Some((y, rows, data_at, end)) = read_record(&mut f, good_end, aovs) {
                    // A band saved twice (a run killed while resuming) counts once.
                    saved.insert(y, (rows, data_at));
                    good_end = end;
                }
                found = Found::Rows(saved.values().map(|(rows, _)| *rows as usize).sum());
            } else {
                found = Found::Other;
            }
        }
        let mut file = no_follow(path, true)?;
        if good_end == 0 {
            file.set_len(0)?;
            file.write_all(&header)?;
        } else {
            // Whatever follows the last whole record (one cut short) is dropped.
            file.set_len(good_end)?;
            file.seek(SeekFrom::End(0))?;
        }
        Ok((
            Checkpoint {
                path: path.to_path_buf(),
                aovs,
                file: Mutex::new(file),
                saved: Mutex::new(saved),
                restored_rows: 0.into(),
            },
            found,
        ))
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rows taken from the checkpoint instead of being rendered, so far.
    pub fn restored_rows(&self) -> usize {
        self.restored_rows
            .load(std::sync::atomic::Ordering::Relaxed)
    }

    /// The pixels of the band of `rows` rows of `width` pixels at `y`, if the checkpoint
    /// has it (taken out of it: each band is restored once).
    pub(crate) fn restore(&self, y: u32, rows: u32, width: u32) -> Option<Vec<PixelValue>> {
        let mut saved = self.saved.lock().unwrap_or_else(|e| e.into_inner());
        let &(r, at) = saved.get(&y)?;
        if r != rows {
            return None;
        }
        saved.remove(&y);
        drop(saved);
        let mut data = vec![0u8; rows as usize * width as usize * pixel_bytes(self.aovs)];
        {
            let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
            // The record's width must be the band's (its header is just before its pixels).
            let mut head = [0u8; 4];
            file.seek(SeekFrom::Start(at - 4)).ok()?;
            file.read_exact(&mut head).ok()?;
            if u32::from_le_bytes(head) != width {
                return None;
            }
            file.read_exact(&mut data).ok()?;
            file.seek(SeekFrom::End(0)).ok()?;
        }
        self.restored_rows
            .fetch_add(rows as usize, std::sync::atomic::Ordering::Relaxed);
        let f = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        Some(
            data.chunks_exact(pixel_bytes(self.aovs))
                .map(|p| {
                    let mut v = PixelValue {
                        color: glam::Vec3::new(f(&p[0..]), f(&p[4..]), f(&p[8..])),
                        ..Default::default()
                    };
                    if self.aovs {
                        v.depth = f(&p[12..]);
                        v.normal = glam::Vec3::new(f(&p[16..]), f(&p[20..]), f(&p[24..]));
                        v.steps = u32::from_le_bytes([p[28], p[29], p[30], p[31]]);
                        v.ao = f(&p[32..]);
                        v.albedo = glam::Vec3::new(f(&p[36..]), f(&p[40..]), f(&p[44..]));
                    }
                    v
                })
                .collect(),
        )
    }

    /// Appends the finished band at `y` (`rows` rows of `values.len() / rows` pixels).
    /// A failure to write is only a checkpoint lost: the render goes on.
    pub(crate) fn save(&self, y: u32, rows: u32, values: &[PixelValue]) {
        let width = (values.len() / rows.max(1) as usize) as u32;
        let mut record = Vec::with_capacity(16 + values.len() * pixel_bytes(self.aovs));
        for v in [y, rows, width] {
            record.extend_from_slice(&v.to_le_bytes());
        }
        for v in values {
            for c in v.color.to_array() {
                record.extend_from_slice(&c.to_le_bytes());
            }
            if self.aovs {
                record.extend_from_slice(&v.depth.to_le_bytes());
                for c in v.normal.to_array() {
                    record.extend_from_slice(&c.to_le_bytes());
                }
                record.extend_from_slice(&v.steps.to_le_bytes());
                record.extend_from_slice(&v.ao.to_le_bytes());
                for c in v.albedo.to_array() {
                    record.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        let crc = crc32fast::hash(&record);
        record.extend_from_slice(&crc.to_le_bytes());
        let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        // One write per record: a kill leaves a prefix of it at most, which `open` drops.
        let _ = file.write_all(&record);
    }

    /// Removes the checkpoint file (the render it served is complete).
    pub fn remove(self) -> std::io::Result<()> {
        drop(self.file);
        std::fs::remove_file(&self.path)
    }
}

/// `path` opened for reading (and with `create`, writing, made where it is not), never
/// through a symbolic link.
fn no_follow(path: &Path, create: bool) -> std::io::Result<File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    if create {
        options.write(true).create(true).truncate(false);
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    if !file.metadata()?.is_file() {
        return Err(std::io::Error::other(format!(
            "{} is not a regular file",
            marcher_scene::input::shown(path)
        )));
    }
    Ok(file)
}

/// The record at `at` of `f`, if it is whole and its CRC matches: (y, rows, the offset of
/// its pixels, the offset after it). The pixels are read to check the CRC, then dropped.
fn read_record(f: &mut File, at: u64, aovs: bool) -> Option<(u32, u32, u64, u64)> {
    f.seek(SeekFrom::Start(at)).ok()?;
    let mut head = [0u8; 12];
    f.read_exact(&mut head).ok()?;
    let word = |i: usize| u32::from_le_bytes([head[i], head[i + 1], head[i + 2], head[i + 3]]);
    let (y, rows, width) = (word(0), word(4), word(8));
    let n = (rows as u64)
        .checked_mul(width as u64)?
        .checked_mul(pixel_bytes(aovs) as u64)?;
    // A band is a few rows of at most 65535 pixels; anything larger is damage.
    if rows == 0 || rows > 64 || width == 0 || width > 65_535 {
        return None;
    }
    let mut data = vec![0u8; n as usize];
    f.read_exact(&mut data).ok()?;
    let mut crc = [0u8; 4];
    f.read_exact(&mut crc).ok()?;
    let mut h = crc32fast::Hasher::new();
    h.update(&head);
    h.update(&data);
    (h.finalize() == u32::from_le_bytes(crc)).then_some((y, rows, at + 12, at + 16 + n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_saved_are_restored_and_a_cut_record_is_dropped() {
        let dir = std::env::temp_dir().join(format!("marcher-resume-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(".out.png.resume");
        let _ = std::fs::remove_file(&path);
        let values: Vec<PixelValue> = (0..8)
            .map(|i| PixelValue {
                color: glam::Vec3::splat(i as f32 / 7.0),
                depth: i as f32,
                normal: glam::Vec3::X,
                steps: i,
                ao: 1.0 - i as f32 / 8.0,
                albedo: glam::Vec3::new(0.1, 0.2, i as f32),
            })
            .collect();
        let (c, found) = Checkpoint::open(&path, "scene A", true).unwrap();
        assert_eq!(found, Found::Nothing);
        c.save(0, 2, &values);
        c.save(2, 2, &values);
        drop(c);
        // A record cut short by a kill.
        let len = std::fs::metadata(&path).unwrap().len();
        std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .unwrap()
            .set_len(len - 5)
            .unwrap();
        let (c, found) = Checkpoint::open(&path, "scene A", true).unwrap();
        assert_eq!(found, Found::Rows(2));
        assert_eq!(c.restore(0, 2, 4).unwrap(), values);
        assert!(c.restore(0, 2, 4).is_none(), "a band is restored once");
        assert!(c.restore(2, 2, 4).is_none(), "the cut record was kept");
        drop(c);
        let (_, found) = Checkpoint::open(&path, "scene B", true).unwrap();
        assert_eq!(found, Found::Other);
        let (c, found) = Checkpoint::open(&path, "scene B", true).unwrap();
        assert_eq!(found, Found::Rows(0));
        c.remove().unwrap();
        assert!(!path.exists());
        // A link at the checkpoint's name is not followed, and what it leads to is kept.
        std::fs::write(dir.join("victim.txt"), b"precious").unwrap();
        std::os::unix::fs::symlink("victim.txt", &path).unwrap();
        let e = Checkpoint::open(&path, "scene A", true).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        assert_eq!(std::fs::read(dir.join("victim.txt")).unwrap(), b"precious");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

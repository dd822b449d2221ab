//! Where an output file goes and how it is put there.
//!
//! A regular file (or a path where nothing is yet) is written under a temporary name beside
//! it and renamed over it once complete, so it is either the whole new file or untouched.
//! A symbolic link is written through: the file it points to is replaced, beside that
//! file, and the link stays. A character device or a pipe (`/dev/null`, `/dev/stdout`
//! into a pipe or a terminal) is written to directly, since it cannot be renamed over
//! and must not be replaced. A directory, a block device or a socket is refused. Nothing
//! that is not a regular file is ever unlinked or replaced.
//!
//! Several outputs of one run are committed together: each is written completely first
//! ([`stage`]), and only then are they renamed into place ([`Staged::commit`]), so a
//! failure in a later one leaves every earlier file as it was.

use std::fs::File;
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Most symbolic links followed from an output path to its file.
const MAX_LINKS: usize = 40;

/// Most bytes of the output's own name kept in its temporary file's name (a file name has
/// at most 255 bytes).
const MAX_TEMP_NAME: usize = 200;

/// Why an output cannot be written to where it was asked for.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The path is something Marcher does not write over.
    #[error("{path}: is {kind}; an output is a regular file, a character device or a pipe")]
    Refused {
        /// The path, as shown.
        path: String,
        /// What is there: "a directory", "a block device", "a socket".
        kind: &'static str,
    },
    /// An output is one of the run's inputs, or two outputs are one file.
    #[error("{path}: {why}")]
    SameFile {
        /// The output, as shown.
        path: String,
        /// Which other file it is.
        why: String,
    },
    /// The path cannot be examined or its folder does not exist.
    #[error("{path}: cannot write: {message}")]
    Unusable {
        /// The path, as shown.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Where the bytes of an output go.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A regular file (new or existing), replaced through a temporary sibling: the path
    /// of the file itself, links followed.
    Replace(PathBuf),
    /// A character device or a pipe, written in place: the path as given.
    Direct(PathBuf),
    /// This process's standard output (1) or error (2), named by a path that leads to its
    /// descriptor (`/dev/stdout`, `/proc/self/fd/1`, a link to one): written through the
    /// descriptor itself, at its offset and with its flags (`>>` appends), whatever it is
    /// (a terminal, a pipe, a file), and never renamed over.
    Descriptor(u8, PathBuf),
}

/// Whether `path` names this process's descriptor 1 or 2 directly (`/dev/stdout`,
/// `/dev/fd/2`, `/proc/self/fd/1`, `/proc/<this pid>/fd/1`).
fn descriptor_named(path: &Path) -> Option<u8> {
    let text = path.to_str()?;
    match text {
        "/dev/stdout" => return Some(1),
        "/dev/stderr" => return Some(2),
        _ => {}
    }
    let pid = std::process::id().to_string();
    let fd = text
        .strip_prefix("/dev/fd/")
        .or_else(|| text.strip_prefix("/proc/self/fd/"))
        .or_else(|| text.strip_prefix("/proc/thread-self/fd/"))
        .or_else(|| {
            text.strip_prefix("/proc/")?
                .strip_prefix(pid.as_str())?
                .strip_prefix("/fd/")
        })?;
    match fd {
        "1" => Some(1),
        "2" => Some(2),
        _ => None,
    }
}

/// The descriptor 1 or 2 that `path` leads to through its links, if it does.
fn leads_to_descriptor(path: &Path) -> Option<u8> {
    let mut at = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        if let Some(fd) = descriptor_named(&at) {
            return Some(fd);
        }
        let link = std::fs::read_link(&at).ok()?;
        at = folder_of(&at).join(link);
    }
    None
}

impl Target {
    /// Where `path` leads: see the module's documentation. Refuses directories, block
    /// devices and sockets, loops of links, and a new file whose folder does not exist.
    pub fn of(path: &Path) -> Result<Target, OutputError> {
        let shown = marcher_scene::input::shown(path);
        let unusable = |message: String| OutputError::Unusable {
            path: shown.clone(),
            message,
        };
        let refused = |kind| OutputError::Refused {
            path: shown.clone(),
            kind,
        };
        if let Some(fd) = leads_to_descriptor(path) {
            return Ok(Target::Descriptor(fd, path.to_path_buf()));
        }
        // A path ending in a separator names a folder, even where none is yet.
        if path
            .as_os_str()
            .to_string_lossy()
            .ends_with(std::path::MAIN_SEPARATOR)
        {
            return Err(refused("a folder's name (it ends in a separator)"));
        }
        match std::fs::metadata(path) {
            Ok(meta) => {
                let kind = meta.file_type();
                if kind.is_file() {
                    let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.is_symlink());
                    return Ok(Target::Replace(if is_link {
                        std::fs::canonicalize(path).map_err(|e| unusable(e.to_string()))?
                    } else {
                        path.to_path_buf()
                    }));
                }
                if kind.is_dir() {
                    return Err(refused("a directory"));
                }
                #[cfg(unix)]
                {
                    use std::os::unix::fs::FileTypeExt;
                    // `/dev/stdout` leads through `/proc/self/fd/1` to a terminal or a pipe
                    // that may have no path at all; the system opens it as given.
                    if kind.is_char_device() || kind.is_fifo() {
                        return Ok(Target::Direct(path.to_path_buf()));
                    }
                    if kind.is_block_device() {
                        return Err(refused("a block device"));
                    }
                    if kind.is_socket() {
                        return Err(refused("a socket"));
                    }
                }
                Err(refused("not a regular file"))
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                // Nothing there, or a link to where nothing is yet: the file is made where
                // the links lead.
                let mut at = path.to_path_buf();
                for _ in 0..MAX_LINKS {
                    match std::fs::symlink_metadata(&at) {
                        Ok(m) if m.is_symlink() => {
                            let link =
                                std::fs::read_link(&at).map_err(|e| unusable(e.to_string()))?;
                            // A link's relative target starts in the link's folder.
                            at = folder_of(&at).join(link);
                        }
                        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                            let dir = folder_of(&at);
                            if !dir.is_dir() {
                                return Err(unusable(format!(
                                    "folder {} does not exist",
                                    marcher_scene::input::shown(dir)
                                )));
                            }
                            return Ok(Target::Replace(at));
                        }
                        Ok(_) => return Err(unusable("it changed while it was examined".into())),
                        Err(e) => return Err(unusable(e.to_string())),
                    }
                }
                Err(unusable(format!(
                    "more than {MAX_LINKS} symbolic links, or a loop of them"
                )))
            }
            Err(e) => Err(unusable(e.to_string())),
        }
    }

    /// The path written to (for a replaced file, the file itself).
    pub fn path(&self) -> &Path {
        match self {
            Target::Replace(p) | Target::Direct(p) | Target::Descriptor(_, p) => p,
        }
    }

    /// Where files that help make this output belong until it is written: beside a
    /// replaced file (the same file system), else the system's temporary folder.
    pub fn scratch_dir(&self) -> PathBuf {
        match self {
            Target::Replace(p) => folder_of(p).to_path_buf(),
            Target::Direct(_) | Target::Descriptor(..) => std::env::temp_dir(),
        }
    }

    /// Whether the output is this process's standard output.
    pub fn is_stdout(&self) -> bool {
        matches!(self, Target::Descriptor(1, _))
    }

    /// What decides whether two outputs are one: the resolved file of a replaced one, the
    /// device and inode of an existing file, the descriptor of a descriptor; `None` for a
    /// character device or pipe written in place (`/dev/null` may take two outputs).
    fn key(&self) -> Option<OutputKey> {
        match self {
            Target::Replace(p) => Some(match identity(p) {
                Some(id) => OutputKey::File(id),
                None => OutputKey::New(resolved(p)),
            }),
            Target::Direct(_) => None,
            Target::Descriptor(fd, _) => Some(OutputKey::Descriptor(*fd)),
        }
    }
}

/// The folder a path's last component sits in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// `path` made absolute and its folder's links resolved (the file itself need not exist):
/// two spellings of one new file compare equal.
fn resolved(path: &Path) -> PathBuf {
    let name = path.file_name().map(PathBuf::from);
    let ends_in_name = matches!(path.components().next_back(), Some(Component::Normal(_)));
    match (name, ends_in_name) {
        (Some(name), true) => std::fs::canonicalize(folder_of(path))
            .map(|d| d.join(name))
            .unwrap_or_else(|_| std::path::absolute(path).unwrap_or(path.to_path_buf())),
        _ => std::path::absolute(path).unwrap_or(path.to_path_buf()),
    }
}

/// See [`Target::key`].
#[derive(PartialEq)]
enum OutputKey {
    #[cfg(unix)]
    File((u64, u64)),
    #[cfg(not(unix))]
    File(PathBuf),
    New(PathBuf),
    Descriptor(u8),
}

/// The device and inode of an existing file (links followed).
#[cfg(unix)]
fn identity(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(path: &Path) -> Option<PathBuf> {
    std::fs::canonicalize(path).ok()
}

/// Refuses a run whose output is one of its `inputs`, or whose outputs (each its path as
/// given and its [`Target`]) are one file twice: existing files are compared by device and
/// inode (however they are spelt, through links or hard links), new ones by where they will
/// be made. Character devices and pipes may take several outputs (`/dev/null`).
pub fn check_distinct(inputs: &[PathBuf], outputs: &[(&Path, &Target)]) -> Result<(), OutputError> {
    for (i, (out, target)) in outputs.iter().enumerate() {
        let shown = marcher_scene::input::shown(out);
        if let Target::Replace(file) = target
            && let Some(id) = identity(file)
            && let Some(input) = inputs.iter().find(|p| identity(p).as_ref() == Some(&id))
        {
            return Err(OutputError::SameFile {
                path: shown,
                why: format!(
                    "is the input {}; writing it would destroy what is being read (choose another output)",
                    marcher_scene::input::shown(input)
                ),
            });
        }
        let Some(key) = target.key() else { continue };
        if let Some((other, _)) = outputs[..i]
            .iter()
            .find(|(_, t)| t.key().as_ref() == Some(&key))
        {
            return Err(OutputError::SameFile {
                path: shown,
                why: format!(
                    "is also the output {}; one would overwrite the other (choose two files)",
                    marcher_scene::input::shown(other)
                ),
            });
        }
    }
    Ok(())
}

/// An output written completely and not yet in place: [`commit`](Staged::commit) renames
/// its temporary file over the target; dropped uncommitted, it removes the temporary file
/// (a device or pipe has had its bytes already).
#[derive(Debug)]
pub struct Staged {
    temp: Option<PathBuf>,
    target: Target,
}

impl Staged {
    /// Puts the output in place; returns how long the rename took.
    pub fn commit(mut self) -> std::io::Result<Duration> {
        let start = Instant::now();
        if let Some(temp) = self.temp.take()
            && let Err(e) = std::fs::rename(&temp, self.target.path())
        {
            let _ = std::fs::remove_file(&temp);
            return Err(e);
        }
        Ok(start.elapsed())
    }

    /// Where it goes.
    pub fn target(&self) -> &Target {
        &self.target
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if let Some(temp) = self.temp.take() {
            let _ = std::fs::remove_file(temp);
        }
    }
}

/// How long the parts of a file write took: filling the temporary file (for a streamed
/// PNG, the render and its encoding), flushing it, making it durable (`fsync`), and
/// renaming it into place.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WriteTimes {
    /// Writing the content into the temporary file, up to its last buffered byte.
    pub fill: Duration,
    /// Flushing the buffered bytes to the file.
    pub flush: Duration,
    /// `fsync`: until the file's data and size are on the disk.
    pub sync: Duration,
    /// Renaming the temporary file over the output.
    pub rename: Duration,
}

/// Writes the output at `target` with `fill`, up to but not including its rename: a
/// replaced file is filled under a temporary sibling and made durable, a device or pipe
/// is written in place. On an error nothing is left behind and the target is untouched
/// (a device or pipe keeps what it was sent).
pub fn stage(
    target: &Target,
    cancel: Option<&AtomicBool>,
    fill: impl FnOnce(&mut std::io::BufWriter<Writeback>) -> std::io::Result<()>,
) -> std::io::Result<(Staged, WriteTimes)> {
    let start = Instant::now();
    let (file, temp) = match target {
        Target::Replace(path) => {
            remove_stale_temporaries(path);
            let (file, temp) = create_temporary(path)?;
            (file, Some(temp))
        }
        Target::Direct(path) => (open_in_place(path, cancel)?, None),
        Target::Descriptor(fd, _) => (descriptor(*fd)?, None),
    };
    let staged = Staged {
        temp,
        target: target.clone(),
    };
    let mut w = std::io::BufWriter::new(Writeback::new(file, staged.temp.is_some()));
    fill(&mut w)?;
    let filled = Instant::now();
    let file = w.into_inner().map_err(|e| e.into_error())?.file;
    let flushed = Instant::now();
    if staged.temp.is_some() {
        file.sync_all()?;
    }
    let synced = Instant::now();
    drop(file);
    let times = WriteTimes {
        fill: filled - start,
        flush: flushed - filled,
        sync: synced - flushed,
        rename: Duration::ZERO,
    };
    Ok((staged, times))
}

/// Writes `path` by calling `fill`, then puts it in place (see [`stage`]).
pub(crate) fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<Writeback>) -> std::io::Result<()>,
) -> std::io::Result<WriteTimes> {
    let target = Target::of(path).map_err(std::io::Error::other)?;
    let (staged, mut times) = stage(&target, None, fill)?;
    times.rename = staged.commit()?;
    Ok(times)
}

/// Temporary files made by this process so far, so that each has a name of its own (two
/// outputs of one run, or two threads writing one path, never share one).
static TEMPORARIES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// A new temporary file beside `path`, `.NAME.PID.N.tmp`, made exclusively (a name that is
/// taken, by anything, is passed over for the next).
fn create_temporary(path: &Path) -> std::io::Result<(File, PathBuf)> {
    loop {
        let n = TEMPORARIES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let temp = path.with_file_name(format!(
            "{}{}.{n}.tmp",
            temp_prefix(path),
            std::process::id()
        ));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
        {
            Ok(f) => return Ok((f, temp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

/// Opens a character device or a pipe for writing. A pipe without a reader is waited for,
/// but without blocking, so that `cancel` (Ctrl-C) still ends the wait.
fn open_in_place(path: &Path, cancel: Option<&AtomicBool>) -> std::io::Result<File> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        loop {
            match std::fs::OpenOptions::new()
                .write(true)
                .custom_flags(libc::O_NONBLOCK)
                .open(path)
            {
                Ok(f) => {
                    // Written to blocking from here on, as any file.
                    use std::os::fd::AsRawFd;
                    // SAFETY: fcntl on a descriptor this function owns; no memory involved.
                    unsafe {
                        let flags = libc::fcntl(f.as_raw_fd(), libc::F_GETFL);
                        libc::fcntl(f.as_raw_fd(), libc::F_SETFL, flags & !libc::O_NONBLOCK);
                    }
                    return Ok(f);
                }
                // A FIFO that no one reads yet.
                Err(e) if e.raw_os_error() == Some(libc::ENXIO) => {
                    if cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)) {
                        return Err(std::io::Error::new(
                            std::io::ErrorKind::Interrupted,
                            "interrupted while waiting for a reader",
                        ));
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
                Err(e) => return Err(e),
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = cancel;
        std::fs::OpenOptions::new().write(true).open(path)
    }
}

/// A file of this process's descriptor 1 or 2 (a duplicate: closing it leaves the
/// original open).
fn descriptor(fd: u8) -> std::io::Result<File> {
    use std::os::fd::AsFd;
    let owned = match fd {
        1 => std::io::stdout().as_fd().try_clone_to_owned()?,
        _ => std::io::stderr().as_fd().try_clone_to_owned()?,
    };
    Ok(File::from(owned))
}

/// `.NAME.` with NAME cut to [`MAX_TEMP_NAME`] bytes (on a character boundary).
fn temp_prefix(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut end = name.len().min(MAX_TEMP_NAME);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}.", &name[..end])
}

/// Removes the temporary files of `path` left by processes that no longer run (killed
/// before they could clean up): regular files named `.NAME.PID.N.tmp` beside it whose PID
/// is not a running process (this process's own are never touched). A process of another
/// PID namespace sharing the folder (a container) is not seen, so two containers should
/// not write one output at once.
fn remove_stale_temporaries(path: &Path) {
    let prefix = temp_prefix(path);
    let Ok(entries) = std::fs::read_dir(folder_of(path)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        // `PID.N` (or `PID`, the form before the counter), and nothing else.
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(&prefix))
            .and_then(|n| n.strip_suffix(".tmp"))
            .and_then(|n| {
                let (pid, n) = n.split_once('.').unwrap_or((n, "0"));
                n.bytes()
                    .all(|b| b.is_ascii_digit())
                    .then_some(pid)?
                    .parse::<u32>()
                    .ok()
            })
        else {
            continue;
        };
        let regular = entry.file_type().is_ok_and(|t| t.is_file());
        if regular && pid != std::process::id() && !process_runs(pid) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Whether a process with id `pid` exists (where that cannot be known, it is taken to).
fn process_runs(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return true;
        };
        if pid <= 0 {
            return true;
        }
        // SAFETY: signal 0 sends nothing; it only asks whether the process exists.
        let r = unsafe { libc::kill(pid, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// How many bytes a [`Writeback`] lets pile up before it starts writing them to the disk.
const WRITEBACK_BYTES: u64 = 64 * 1024;

/// A file that starts writing its data to the disk while it is still being written (on
/// Linux, `sync_file_range` without waiting, every [`WRITEBACK_BYTES`]), so the `fsync`
/// that makes it durable has little data left to wait for: a streamed PNG's rows go out
/// during the render instead of after it.
pub struct Writeback {
    file: File,
    unsynced: u64,
    regular: bool,
}

impl Writeback {
    fn new(file: File, regular: bool) -> Self {
        Writeback {
            file,
            unsynced: 0,
            regular,
        }
    }

    /// Starts the disk write of every dirty page of the file; normally returns without
    /// waiting for the disk (it can block while the device's queue is full).
    /// Only a hint: where it fails (or off Linux) the `fsync` at the end still does it all.
    fn start_writeback(&self) {
        #[cfg(target_os = "linux")]
        if self.regular {
            use std::os::fd::AsRawFd;
            // SAFETY: a plain system call on a file descriptor this struct owns; it reads
            // and writes no memory of this process.
            unsafe {
                libc::sync_file_range(self.file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE);
            }
        }
    }
}

impl std::io::Seek for Writeback {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file.seek(pos)
    }
}

impl Write for Writeback {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        self.unsynced += n as u64;
        if self.unsynced >= WRITEBACK_BYTES {
            self.unsynced = 0;
            self.start_writeback();
        }
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Seek, SeekFrom};

    struct Dir(PathBuf);

    impl Dir {
        fn new(name: &str) -> Dir {
            let d =
                std::env::temp_dir().join(format!("marcher-output-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&d);
            std::fs::create_dir_all(&d).unwrap();
            Dir(d)
        }
    }

    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// A file written through `Writeback`, past several write-back points and with a seek
    /// back into what was already handed to the disk, holds exactly what was written.
    #[test]
    fn a_writeback_file_holds_what_was_written() {
        let d = Dir::new("writeback");
        let path = d.0.join("w");
        let bytes: Vec<u8> = (0..3 * WRITEBACK_BYTES as usize + 123)
            .map(|i| (i * 7 % 251) as u8)
            .collect();
        let mut w = Writeback::new(File::create(&path).unwrap(), true);
        for piece in bytes.chunks(10_000) {
            w.write_all(piece).unwrap();
        }
        assert_eq!(w.seek(SeekFrom::Start(5)).unwrap(), 5);
        w.write_all(b"marcher").unwrap();
        w.flush().unwrap();
        drop(w);
        let mut want = bytes;
        want[5..12].copy_from_slice(b"marcher");
        assert!(std::fs::read(&path).unwrap() == want, "the file differs");
    }

    #[test]
    fn a_link_is_written_through_and_stays_a_link() {
        let d = Dir::new("link");
        std::fs::create_dir(d.0.join("sub")).unwrap();
        std::fs::write(d.0.join("sub/real.png"), b"old").unwrap();
        std::os::unix::fs::symlink("sub/real.png", d.0.join("link.png")).unwrap();
        let t = Target::of(&d.0.join("link.png")).unwrap();
        assert_eq!(t, Target::Replace(d.0.join("sub/real.png")));
        write_atomically(&d.0.join("link.png"), |w| w.write_all(b"new")).unwrap();
        assert!(
            std::fs::symlink_metadata(d.0.join("link.png"))
                .unwrap()
                .is_symlink()
        );
        assert_eq!(std::fs::read(d.0.join("sub/real.png")).unwrap(), b"new");
        // A dangling link makes its target.
        std::os::unix::fs::symlink("made.png", d.0.join("dangling.png")).unwrap();
        write_atomically(&d.0.join("dangling.png"), |w| w.write_all(b"x")).unwrap();
        assert_eq!(std::fs::read(d.0.join("made.png")).unwrap(), b"x");
        // A loop is refused.
        std::os::unix::fs::symlink("b", d.0.join("a")).unwrap();
        std::os::unix::fs::symlink("a", d.0.join("b")).unwrap();
        assert!(Target::of(&d.0.join("a")).is_err());
    }

    #[test]
    fn a_directory_and_a_missing_folder_are_refused() {
        let d = Dir::new("dir");
        let e = Target::of(&d.0).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        let e = Target::of(&d.0.join("no/such.png")).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
    }

    #[test]
    fn staged_outputs_change_nothing_until_committed() {
        let d = Dir::new("staged");
        let p = d.0.join("out.png");
        std::fs::write(&p, b"old").unwrap();
        let (staged, _) = stage(&Target::of(&p).unwrap(), None, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        drop(staged);
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(
            std::fs::read_dir(&d.0).unwrap().count(),
            1,
            "a temporary file is left"
        );
        let (staged, _) = stage(&Target::of(&p).unwrap(), None, |w| w.write_all(b"new")).unwrap();
        staged.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let d = Dir::new("stale");
        let p = d.0.join("out.png");
        // The id of a process that has ended (and been reaped).
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let stale = d.0.join(format!(".out.png.{dead}.tmp"));
        std::fs::write(&stale, b"half").unwrap();
        let other = d.0.join(".other.png.1.tmp");
        std::fs::write(&other, b"not ours").unwrap();
        write_atomically(&p, |w| w.write_all(b"png")).unwrap();
        assert!(
            !stale.exists(),
            "the dead process's temporary file is still there"
        );
        assert!(
            other.exists(),
            "another output's temporary file was removed"
        );
        assert_eq!(std::fs::read(&p).unwrap(), b"png");
    }

    /// Two outputs whose names agree in their first 200 bytes, written in one run: each
    /// temporary file is its own, so neither output gets the other's bytes.
    #[test]
    fn outputs_sharing_a_long_prefix_keep_their_own_bytes() {
        let d = Dir::new("prefix");
        let stem = "a".repeat(210);
        let (png, exr) = (
            d.0.join(format!("{stem}.png")),
            d.0.join(format!("{stem}.exr")),
        );
        let (a, _) = stage(&Target::of(&png).unwrap(), None, |w| w.write_all(b"png")).unwrap();
        let (b, _) = stage(&Target::of(&exr).unwrap(), None, |w| w.write_all(b"exr")).unwrap();
        a.commit().unwrap();
        b.commit().unwrap();
        assert_eq!(std::fs::read(&png).unwrap(), b"png");
        assert_eq!(std::fs::read(&exr).unwrap(), b"exr");
    }

    #[test]
    fn names_of_the_standard_streams_are_their_descriptors() {
        assert_eq!(descriptor_named(Path::new("/dev/stdout")), Some(1));
        assert_eq!(descriptor_named(Path::new("/proc/self/fd/2")), Some(2));
        let own = format!("/proc/{}/fd/1", std::process::id());
        assert_eq!(descriptor_named(Path::new(&own)), Some(1));
        assert_eq!(descriptor_named(Path::new("/proc/1/fd/1")), None);
        assert_eq!(descriptor_named(Path::new("/dev/fd/3")), None);
        let d = Dir::new("descriptor");
        std::os::unix::fs::symlink("/proc/self/fd/1", d.0.join("out")).unwrap();
        assert!(Target::of(&d.0.join("out")).unwrap().is_stdout());
        let e = Target::of(Path::new("no-such-folder/")).unwrap_err();
        assert!(e.to_string().contains("ends in a separator"), "{e}");
    }

    #[test]
    fn the_same_file_twice_is_refused() {
        let d = Dir::new("same");
        let a = d.0.join("a.toml");
        std::fs::write(&a, b"x").unwrap();
        std::fs::hard_link(&a, d.0.join("hard.toml")).unwrap();
        std::os::unix::fs::symlink("a.toml", d.0.join("soft.toml")).unwrap();
        let inputs = [a.clone()];
        let check = |paths: &[PathBuf]| {
            let targets: Vec<Target> = paths.iter().map(|p| Target::of(p).unwrap()).collect();
            let pairs: Vec<(&Path, &Target)> =
                paths.iter().map(PathBuf::as_path).zip(&targets).collect();
            check_distinct(&inputs, &pairs)
        };
        for out in ["a.toml", "hard.toml", "soft.toml"] {
            let e = check(&[d.0.join(out)]).unwrap_err();
            assert!(e.to_string().contains("is the input"), "{out}: {e}");
        }
        let (x, y) = (d.0.join("new.png"), d.0.join("./new.png"));
        let e = check(&[x.clone(), y]).unwrap_err();
        assert!(e.to_string().contains("is also the output"), "{e}");
        check(&[x.clone(), d.0.join("new.exr")]).unwrap();
        // A link to the other output, not there yet: one file.
        std::os::unix::fs::symlink("new.png", d.0.join("link.exr")).unwrap();
        let e = check(&[x.clone(), d.0.join("link.exr")]).unwrap_err();
        assert!(e.to_string().contains("is also the output"), "{e}");
    }
}

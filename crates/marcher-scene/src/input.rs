//! Reading the files a scene comes from: regular files only, each with a size limit, so a
//! device (`/dev/zero`), a FIFO or a directory given as a scene or a texture is refused at
//! once instead of filling the memory or blocking for ever.

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Most bytes of a text scene (TOML or the seed's files).
pub const MAX_TEXT_BYTES: u64 = 16 << 20;
/// Most bytes of an image read as a texture or a PNG read for its embedded scene or for a
/// comparison.
pub const MAX_IMAGE_BYTES: u64 = 1 << 30;
/// Most characters of a path quoted in a message; longer ones are shortened in the middle.
pub const MAX_SHOWN_PATH: usize = 160;

/// Why an input file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The system refused to open or read it.
    #[error("{path}: {source}")]
    Io {
        /// The path, as shown.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// It is a directory, a device, a FIFO or a socket.
    #[error("{path}: is {kind}, not a regular file")]
    NotAFile {
        /// The path, as shown.
        path: String,
        /// What it is: "a directory", "a character device", …
        kind: &'static str,
    },
    /// It holds more than the limit.
    #[error("{path}: larger than {limit} bytes, the most a {what} may be")]
    TooLarge {
        /// The path, as shown.
        path: String,
        /// The limit in bytes.
        limit: u64,
        /// What the file was read as.
        what: &'static str,
    },
}

/// `path` for a message: as given, or shortened in the middle to [`MAX_SHOWN_PATH`]
/// characters (a path of a megabyte is not echoed whole).
pub fn shown(path: &Path) -> String {
    shorten(&path.display().to_string())
}

/// `text` shortened in the middle to [`MAX_SHOWN_PATH`] characters.
pub fn shorten(text: &str) -> String {
    let n = text.chars().count();
    if n <= MAX_SHOWN_PATH {
        return text.to_string();
    }
    let head_len = MAX_SHOWN_PATH / 2;
    let tail_len = MAX_SHOWN_PATH - 1 - head_len;
    let head: String = text.chars().take(head_len).collect();
    let tail: String = text.chars().skip(n - tail_len).collect();
    format!("{head}…{tail}")
}

/// What a file that is not a regular one is, for messages.
fn kind_of(file_type: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Opens `path` for reading if it is a regular file (after following symbolic links).
/// The file is opened without blocking, so a FIFO put in its place between the check and
/// the open is refused too, instead of waiting for a writer.
pub fn open_regular(path: &Path) -> Result<File, InputError> {
    let io = |source| InputError::Io {
        path: shown(path),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(InputError::NotAFile {
            path: shown(path),
            kind: kind_of(meta.file_type()),
        });
    }
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(InputError::NotAFile {
            path: shown(path),
            kind: kind_of(meta.file_type()),
        });
    }
    Ok(file)
}

/// Reads the whole of `path`, a regular file of at most `limit` bytes (`what` names it in
/// the message: "scene file", "texture").
pub fn read_regular(path: &Path, limit: u64, what: &'static str) -> Result<Vec<u8>, InputError> {
    let file = open_regular(path)?;
    read_limited(file, path, limit, what)
}

/// Reads what is left of `file` (opened from `path`), refusing more than `limit` bytes: a
/// file that grows while it is read stops at the limit too.
pub fn read_limited(
    file: File,
    path: &Path,
    limit: u64,
    what: &'static str,
) -> Result<Vec<u8>, InputError> {
    let size = file.metadata().map(|m| m.len()).unwrap_or(0);
    if size > limit {
        return Err(InputError::TooLarge {
            path: shown(path),
            limit,
            what,
        });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| InputError::Io {
            path: shown(path),
            source,
        })?;
    if bytes.len() as u64 > limit {
        return Err(InputError::TooLarge {
            path: shown(path),
            limit,
            what,
        });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_paths_are_shortened_in_the_middle() {
        let long = format!("/a/{}/b.png", "x".repeat(1_000_000));
        let s = shorten(&long);
        assert_eq!(s.chars().count(), MAX_SHOWN_PATH);
        assert!(s.starts_with("/a/xx") && s.ends_with("x/b.png") && s.contains('…'));
        assert_eq!(shorten("/short/path.toml"), "/short/path.toml");
    }

    #[test]
    fn a_directory_is_refused_by_name() {
        let e = read_regular(Path::new("."), 10, "scene file").unwrap_err();
        assert!(
            matches!(
                e,
                InputError::NotAFile {
                    kind: "a directory",
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn a_file_over_the_limit_is_refused() {
        let dir = std::env::temp_dir().join(format!("marcher-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("big.toml");
        std::fs::write(&p, [b'#'; 100]).unwrap();
        assert_eq!(read_regular(&p, 100, "scene file").unwrap().len(), 100);
        let e = read_regular(&p, 99, "scene file").unwrap_err();
        assert!(e.to_string().contains("larger than 99 bytes"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

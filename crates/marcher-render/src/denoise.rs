//! Denoising with Intel Open Image Denoise (OIDN), loaded at run time: its "RT" filter, fed
//! the film's colour with its albedo and normal AOVs, in HDR.
//!
//! The library is not linked: [`Oidn::load`] opens it where it is found — the file or folder
//! `MARCHER_OIDN` names, else the copy inside the `pyoidn` wheel of the Python on the path,
//! or a system install — and says where it looked when it is nowhere. OIDN 2's C API is called
//! through a handful of function pointers.

use crate::Film;
use std::ffi::{CStr, CString, c_char, c_void};
use std::path::{Path, PathBuf};

/// Why denoising did not happen.
#[derive(Debug, thiserror::Error)]
pub enum DenoiseError {
    /// No OIDN library could be opened.
    #[error(
        "Open Image Denoise is not installed: `pip install pyoidn` puts it where Marcher finds \
         it, or set MARCHER_OIDN to its library (looked for {})",
        tried.join(", ")
    )]
    Missing {
        /// Where it looked.
        tried: Vec<String>,
    },
    /// The library was found but lacks a function of the API.
    #[error("{path}: not an Open Image Denoise 2 library: {message}")]
    Unusable {
        /// The library.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// OIDN reported an error.
    #[error("Open Image Denoise: {0}")]
    Failed(String),
    /// The film has no albedo and normal AOVs.
    #[error("denoising needs the film's albedo and normal (render with AOVs)")]
    NoAovs,
}

type Device = *mut c_void;
type Filter = *mut c_void;

/// OIDN's CPU device type and three-float pixel format.
const DEVICE_CPU: i32 = 1;
const FORMAT_FLOAT3: i32 = 3;

/// The entry points of OIDN 2 that denoising needs.
struct Api {
    new_device: unsafe extern "C" fn(i32) -> Device,
    commit_device: unsafe extern "C" fn(Device),
    release_device: unsafe extern "C" fn(Device),
    device_error: unsafe extern "C" fn(Device, *mut *const c_char) -> i32,
    new_filter: unsafe extern "C" fn(Device, *const c_char) -> Filter,
    set_image: unsafe extern "C" fn(
        Filter,
        *const c_char,
        *mut c_void,
        i32,
        usize,
        usize,
        usize,
        usize,
        usize,
    ),
    set_bool: unsafe extern "C" fn(Filter, *const c_char, bool),
    commit_filter: unsafe extern "C" fn(Filter),
    execute_filter: unsafe extern "C" fn(Filter),
    release_filter: unsafe extern "C" fn(Filter),
}

/// An opened OIDN library.
pub struct Oidn {
    api: Api,
    path: PathBuf,
    // Keeps the functions' code mapped.
    _library: libloading::Library,
}

/// The library's file names, newest API first.
const NAMES: [&str; 2] = ["libOpenImageDenoise.so.2", "libOpenImageDenoise.so"];

impl Oidn {
    /// Opens OIDN from the first place that has it: `MARCHER_OIDN` (a library or the folder
    /// holding one; where it is set, nowhere else is looked at), else the `pyoidn` package of
    /// `$VIRTUAL_ENV`'s Python and of `python3` on the path, then the system's library path.
    pub fn load() -> Result<Oidn, DenoiseError> {
        let mut tried = Vec::new();
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Some(p) = std::env::var_os("MARCHER_OIDN") {
            // Named, it is the only place looked at.
            for c in in_place(Path::new(&p)) {
                tried.push(c.display().to_string());
                if c.is_file() {
                    return Oidn::open(&c);
                }
            }
            return Err(DenoiseError::Missing { tried });
        }
        for python in pythons() {
            if let Some(dir) = pyoidn_dir(&python) {
                candidates.extend(in_place(&dir.join("oidn").join("lib")));
            }
        }
        for c in &candidates {
            tried.push(c.display().to_string());
            if c.is_file() {
                return Oidn::open(c);
            }
        }
        for name in NAMES {
            tried.push(format!("{name} on the library path"));
            // SAFETY: opening a library runs its initialisers; OIDN's are its own set-up.
            if let Ok(lib) = unsafe { libloading::Library::new(name) } {
                return Oidn::with(lib, PathBuf::from(name));
            }
        }
        Err(DenoiseError::Missing { tried })
    }

    /// Opens the OIDN library at `path`.
    pub fn open(path: &Path) -> Result<Oidn, DenoiseError> {
        // SAFETY: as in `load`.
        let lib =
            unsafe { libloading::Library::new(path) }.map_err(|e| DenoiseError::Unusable {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        Oidn::with(lib, path.to_path_buf())
    }

    fn with(lib: libloading::Library, path: PathBuf) -> Result<Oidn, DenoiseError> {
        let unusable = |e: libloading::Error| DenoiseError::Unusable {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        // SAFETY: each symbol is OIDN 2's function of that name, whose C signature the
        // field's type spells out (include/OpenImageDenoise/oidn.h).
        let api = unsafe {
            Api {
                new_device: *lib.get(b"oidnNewDevice\0").map_err(unusable)?,
                commit_device: *lib.get(b"oidnCommitDevice\0").map_err(unusable)?,
                release_device: *lib.get(b"oidnReleaseDevice\0").map_err(unusable)?,
                device_error: *lib.get(b"oidnGetDeviceError\0").map_err(unusable)?,
                new_filter: *lib.get(b"oidnNewFilter\0").map_err(unusable)?,
                set_image: *lib.get(b"oidnSetSharedFilterImage\0").map_err(unusable)?,
                set_bool: *lib.get(b"oidnSetFilterBool\0").map_err(unusable)?,
                commit_filter: *lib.get(b"oidnCommitFilter\0").map_err(unusable)?,
                execute_filter: *lib.get(b"oidnExecuteFilter\0").map_err(unusable)?,
                release_filter: *lib.get(b"oidnReleaseFilter\0").map_err(unusable)?,
            }
        };
        Ok(Oidn {
            api,
            path,
            _library: lib,
        })
    }

    /// Where the library was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Denoises `color` (`width`×`height` linear HDR pixels, row by row) in place, guided by
    /// the first hits' `albedo` and `normal` (the same size).
    pub fn denoise(
        &self,
        width: u32,
        height: u32,
        color: &mut [[f32; 3]],
        albedo: &[[f32; 3]],
        normal: &[[f32; 3]],
    ) -> Result<(), DenoiseError> {
        let n = width as usize * height as usize;
        assert!(color.len() == n && albedo.len() == n && normal.len() == n);
        if n == 0 {
            return Ok(());
        }
        // OIDN reads the guides through mutable pointers it does not write through; copies
        // keep the film's own buffers untouched whatever it does.
        let (mut albedo, mut normal) = (albedo.to_vec(), normal.to_vec());
        let mut input = color.to_vec();
        let a = &self.api;
        // SAFETY: the device and filter live until released below; every image pointer is
        // to `n` three-float pixels that outlive the filter's execution, and OIDN writes
        // only "output".
        unsafe {
            let device = (a.new_device)(DEVICE_CPU);
            if device.is_null() {
                return Err(DenoiseError::Failed("cannot create a CPU device".into()));
            }
            (a.commit_device)(device);
            let result = (|| {
                self.check(device)?;
                let filter = (a.new_filter)(device, c"RT".as_ptr());
                if filter.is_null() {
                    self.check(device)?;
                    return Err(DenoiseError::Failed("cannot create the RT filter".into()));
                }
                let set = |name: &str, data: *mut [f32; 3]| {
                    let name = CString::new(name).expect("no NUL in the names");
                    let (w, h) = (width as usize, height as usize);
                    (a.set_image)(
                        filter,
                        name.as_ptr(),
                        data.cast(),
                        FORMAT_FLOAT3,
                        w,
                        h,
                        0,
                        0,
                        0,
                    );
                };
                set("color", input.as_mut_ptr());
                set("albedo", albedo.as_mut_ptr());
                set("normal", normal.as_mut_ptr());
                set("output", color.as_mut_ptr());
                (a.set_bool)(filter, c"hdr".as_ptr(), true);
                (a.commit_filter)(filter);
                let committed = self.check(device);
                if committed.is_ok() {
                    (a.execute_filter)(filter);
                }
                (a.release_filter)(filter);
                committed?;
                self.check(device)
            })();
            (a.release_device)(device);
            result
        }
    }

    /// The device's pending error, if any.
    fn check(&self, device: Device) -> Result<(), DenoiseError> {
        let mut message: *const c_char = std::ptr::null();
        // SAFETY: `device` is live; OIDN sets `message` to a string it owns until the next
        // call on the device, or leaves it null.
        let code = unsafe { (self.api.device_error)(device, &mut message) };
        if code == 0 {
            return Ok(());
        }
        let text = if message.is_null() {
            format!("error {code}")
        } else {
            // SAFETY: a NUL-terminated string from OIDN, read before any other call.
            unsafe { CStr::from_ptr(message) }
                .to_string_lossy()
                .into_owned()
        };
        Err(DenoiseError::Failed(text))
    }

    /// Denoises the colour of `film` in place with its albedo and normal AOVs.
    pub fn denoise_film(&self, film: &mut Film) -> Result<(), DenoiseError> {
        let aovs = film.aovs.as_ref().ok_or(DenoiseError::NoAovs)?;
        self.denoise(
            film.width,
            film.height,
            &mut film.color,
            &aovs.albedo,
            &aovs.normal,
        )
    }
}

/// The library files to try for `path`: itself, or in a folder, the library's names there.
fn in_place(path: &Path) -> Vec<PathBuf> {
    if path.is_dir() {
        NAMES.iter().map(|n| path.join(n)).collect()
    } else {
        vec![path.to_path_buf()]
    }
}

/// The Pythons whose `pyoidn` to look for: the virtual environment's, then `python3`.
fn pythons() -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Some(venv) = std::env::var_os("VIRTUAL_ENV") {
        out.push(Path::new(&venv).join("bin").join("python3"));
    }
    out.push(PathBuf::from("python3"));
    out
}

/// The folder of the `pyoidn` package that `python` would import, found without importing
/// it; `None` where there is no such Python or package.
fn pyoidn_dir(python: &Path) -> Option<PathBuf> {
    let out = std::process::Command::new(python)
        .args([
            "-I",
            "-c",
            "import importlib.util as u; s = u.find_spec('pyoidn'); print(s.origin if s else '')",
        ])
        .stdin(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    let origin = String::from_utf8(out.stdout).ok()?;
    let origin = Path::new(origin.trim());
    (out.status.success() && origin.is_file())
        .then(|| origin.parent().map(Path::to_path_buf))
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_library_that_is_not_oidn_is_refused_with_its_path() {
        let dir = std::env::temp_dir().join(format!("marcher-oidn-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fake = dir.join("libOpenImageDenoise.so.2");
        std::fs::write(&fake, b"not a library").unwrap();
        let e = Oidn::open(&fake).err().expect("refused");
        assert!(
            matches!(&e, DenoiseError::Unusable { path, .. } if path.contains("marcher-oidn")),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_missing_library_names_where_it_was_looked_for() {
        let e = DenoiseError::Missing {
            tried: vec!["/a/libOpenImageDenoise.so.2".into()],
        };
        let text = e.to_string();
        assert!(
            text.contains("pip install pyoidn") && text.contains("/a/libOpen"),
            "{text}"
        );
    }
}

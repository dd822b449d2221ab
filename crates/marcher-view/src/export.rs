//! Exporting the scene as a PNG on a background thread, with progress and cancel. The
//! picture is what `marcher render` writes: the same engine, the scene embedded.

use marcher_core::Scene;
use marcher_render::{RenderError, RenderOptions};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How an export ended.
#[derive(Debug, PartialEq)]
pub enum Outcome {
    /// The file was written.
    Written {
        /// The PNG.
        path: PathBuf,
        /// Time it took.
        time: Duration,
    },
    /// Cancelled; no file was written (an earlier one at the path is untouched).
    Cancelled,
    /// Failed with this message.
    Failed(String),
}

/// An export in progress.
pub struct Export {
    /// The PNG being written.
    pub path: PathBuf,
    /// Its size.
    pub size: (u32, u32),
    cancel: Arc<AtomicBool>,
    rows: Arc<AtomicUsize>,
    started: Instant,
    worker: Option<JoinHandle<Outcome>>,
}

impl Export {
    /// Checks the scene and starts rendering it at its image size; `notify` is called
    /// as rows complete and at the end.
    pub fn start(
        scene: Scene,
        path: PathBuf,
        notify: impl Fn() + Send + Sync + 'static,
    ) -> Result<Export, String> {
        let denoise = scene.output.denoise;
        let scene = marcher_render::setup::prepare(&scene, &Default::default(), denoise, None)
            .map_err(|e| e.to_string())?;
        // A scene that asks to be denoised needs the denoiser before anything is rendered.
        let oidn = if denoise {
            Some(
                marcher_render::denoise::Oidn::load()
                    .map_err(|e| format!("cannot denoise: {e}"))?,
            )
        } else {
            None
        };
        let (w, h) = (scene.image.width, scene.image.height);
        marcher_render::output::Target::of(&path).map_err(|e| e.to_string())?;
        let cancel = Arc::new(AtomicBool::new(false));
        let rows = Arc::new(AtomicUsize::new(0));
        let worker = {
            let (cancel, rows, path) = (cancel.clone(), rows.clone(), path.clone());
            std::thread::Builder::new()
                .name("marcher-export".into())
                .spawn(move || {
                    let started = Instant::now();
                    let progress = |done: usize, _: usize| {
                        rows.fetch_max(done, Ordering::Relaxed);
                        notify();
                    };
                    let film = marcher_render::render(
                        &scene,
                        &RenderOptions {
                            cancel: Some(&cancel),
                            progress: Some(&progress),
                            aovs: oidn.is_some(),
                            ..RenderOptions::default()
                        },
                    );
                    let write =
                        |film: &marcher_render::Film| match marcher_render::setup::write_scene_png(
                            &path, film, &scene,
                        ) {
                            Ok(()) => Outcome::Written {
                                path: path.clone(),
                                time: started.elapsed(),
                            },
                            Err(e) => {
                                Outcome::Failed(format!("{}: cannot write: {e}", path.display()))
                            }
                        };
                    let outcome = match (film, &oidn) {
                        (Err(RenderError::Cancelled), _) => Outcome::Cancelled,
                        (Err(e), _) => Outcome::Failed(e.to_string()),
                        (Ok(mut film), Some(oidn)) => match oidn.denoise_film(&mut film) {
                            Ok(()) => write(&film),
                            Err(e) => Outcome::Failed(format!("cannot denoise: {e}")),
                        },
                        (Ok(film), None) => write(&film),
                    };
                    notify();
                    outcome
                })
                .map_err(|e| format!("cannot start the export: {e}"))?
        };
        Ok(Export {
            path,
            size: (w, h),
            cancel,
            rows,
            started: Instant::now(),
            worker: Some(worker),
        })
    }

    /// Share of rows done, 0 to 1.
    pub fn progress(&self) -> f32 {
        self.rows.load(Ordering::Relaxed) as f32 / self.size.1.max(1) as f32
    }

    /// Time since the start.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    /// Asks the render to stop; [`Export::finished`] then reports [`Outcome::Cancelled`].
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The outcome, once the export has ended.
    pub fn finished(&mut self) -> Option<Outcome> {
        if !self.worker.as_ref()?.is_finished() {
            return None;
        }
        let w = self.worker.take()?;
        Some(
            w.join()
                .unwrap_or_else(|_| Outcome::Failed("the export stopped unexpectedly".into())),
        )
    }

    /// Waits for the outcome.
    pub fn wait(mut self) -> Outcome {
        match self.worker.take() {
            Some(w) => w
                .join()
                .unwrap_or_else(|_| Outcome::Failed("the export stopped unexpectedly".into())),
            None => Outcome::Failed("the export was already collected".into()),
        }
    }
}

impl Drop for Export {
    fn drop(&mut self) {
        if let Some(w) = self.worker.take() {
            self.cancel();
            let _ = w.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("marcher-export-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_export_writes_the_engines_png_with_the_scene() {
        let d = tmp("ok");
        let mut scene = Scene::default();
        scene.image.width = 40;
        scene.image.height = 30;
        let path = d.join("out.png");
        let e = Export::start(scene.clone(), path.clone(), || {}).unwrap();
        let Outcome::Written { path: p, .. } = e.wait() else {
            panic!("not written")
        };
        assert_eq!(p, path);
        let bytes = std::fs::read(&path).unwrap();
        let film = marcher_render::render(&scene, &RenderOptions::default()).unwrap();
        let toml = marcher_scene::to_toml_string(&scene);
        let expected =
            marcher_render::png_bytes(&film, scene.output.transfer(), 8, Some(&toml)).unwrap();
        assert_eq!(bytes, expected, "the export is `marcher render`'s file");
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn a_cancelled_export_leaves_no_file() {
        let d = tmp("cancel");
        let mut scene = Scene::default();
        scene.image.width = 1600;
        scene.image.height = 1200;
        scene.image.samples = 4;
        let path = d.join("out.png");
        let mut e = Export::start(scene, path.clone(), || {}).unwrap();
        std::thread::sleep(Duration::from_millis(30));
        e.cancel();
        let outcome = loop {
            if let Some(o) = e.finished() {
                break o;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        assert_eq!(outcome, Outcome::Cancelled);
        assert!(!path.exists());
        assert!(
            std::fs::read_dir(&d).unwrap().next().is_none(),
            "no temporary left"
        );
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn bad_exports_are_refused_before_rendering() {
        let mut scene = Scene::default();
        scene.image.width = 0;
        let e = Export::start(scene, "x.png".into(), || {}).err().unwrap();
        assert!(e.contains("image.width"), "{e}");
        let e = Export::start(Scene::default(), "/no/such/folder/x.png".into(), || {})
            .err()
            .unwrap();
        assert!(e.contains("does not exist"), "{e}");
    }
}

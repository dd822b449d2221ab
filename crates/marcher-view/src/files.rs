//! Opening and saving scenes, the preset list from `scenes/`, and a small file browser
//! (no system dialog: nothing beyond the window system is needed).

use eframe::egui::{self, Ui};
use marcher_core::Scene;
use marcher_scene::animation::Animation;
use std::path::{Path, PathBuf};

/// A scene read from a file.
#[derive(Debug)]
pub struct Opened {
    /// The scene.
    pub scene: Scene,
    /// Its `[animation]`, where it has one.
    pub animation: Option<Animation>,
    /// Where it came from.
    pub path: PathBuf,
    /// Whether saving may write back to `path` (it is a TOML scene file, not the seed's
    /// configuration or a PNG).
    pub is_toml: bool,
    /// The seed's files' warnings.
    pub warnings: Vec<String>,
}

/// Reads any scene Marcher reads: TOML, the seed's configuration or scene file, or a PNG
/// with an embedded scene. The message names the file, line, column and field.
pub fn open(path: &Path) -> Result<Opened, String> {
    let loaded = marcher_scene::load_with_notes(path).map_err(|e| e.to_string())?;
    Ok(Opened {
        animation: loaded.timeline.as_ref().map(|t| t.animation().clone()),
        scene: loaded.scene,
        path: path.to_path_buf(),
        is_toml: loaded.format == marcher_scene::Format::Toml,
        warnings: loaded.warnings.iter().map(ToString::to_string).collect(),
    })
}

/// The scene as complete TOML, followed by its animation where it has one.
pub fn scene_toml(scene: &Scene, animation: Option<&Animation>) -> String {
    marcher_scene::animation::with_animation(marcher_scene::to_toml_string(scene), animation)
}

/// Writes the scene (and its animation) as complete TOML, through a temporary file renamed
/// into place.
pub fn save_toml(scene: &Scene, animation: Option<&Animation>, path: &Path) -> Result<(), String> {
    let text = scene_toml(scene, animation);
    marcher_render::write_bytes_atomically(path, text.as_bytes())
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// Where a TOML copy of a scene read from `path` goes by default (`scene.txt` →
/// `scene.toml`, `render.png` → `render.toml`).
pub fn toml_sibling(path: &Path) -> PathBuf {
    path.with_extension("toml")
}

/// The `scenes/` folder: in the current folder, beside the executable or above it (a
/// build tree), or in the source tree this was built from.
pub fn scenes_dir() -> Option<PathBuf> {
    let mut candidates = vec![PathBuf::from("scenes")];
    if let Ok(exe) = std::env::current_exe() {
        candidates.extend(exe.ancestors().skip(1).map(|d| d.join("scenes")));
    }
    candidates.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes"));
    candidates
        .into_iter()
        .find(|d| d.join("julia.toml").is_file())
        .map(|d| std::path::absolute(&d).unwrap_or(d))
}

/// Every scene under `dir`: TOML files and the seed's configuration files, sorted, as
/// paths relative to `dir`.
pub fn presets(dir: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, base: &Path, out: &mut Vec<PathBuf>, depth: usize) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() && depth < 4 {
                walk(&p, base, out, depth + 1);
            } else if is_preset(&p)
                && let Ok(rel) = p.strip_prefix(base)
            {
                out.push(rel.to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out, 0);
    out.sort();
    out
}

fn is_preset(p: &Path) -> bool {
    let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
    match p.extension().and_then(|e| e.to_str()) {
        Some("toml") => true,
        Some("txt") => name.starts_with("Configuration"),
        _ => false,
    }
}

/// One line of the file browser.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// File or folder name.
    pub name: String,
    /// Whether it is a folder.
    pub is_dir: bool,
}

/// The folders and the files with one of `extensions` in `dir`, folders first, each
/// group sorted; hidden entries left out.
pub fn list_dir(dir: &Path, extensions: &[&str]) -> std::io::Result<Vec<Entry>> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            continue;
        }
        let is_dir = e.path().is_dir();
        let ext = Path::new(&name)
            .extension()
            .and_then(|x| x.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        if is_dir || extensions.iter().any(|x| *x == ext) {
            out.push(Entry { name, is_dir });
        }
    }
    out.sort_by(|a, b| b.is_dir.cmp(&a.is_dir).then_with(|| a.name.cmp(&b.name)));
    Ok(out)
}

/// A file chooser drawn inside the window: a folder field, its listing, a file name.
pub struct Browser {
    /// The folder shown.
    pub dir: PathBuf,
    /// The file name typed or clicked.
    pub name: String,
    dir_text: String,
    listing: Option<(PathBuf, Result<Vec<Entry>, String>)>,
}

impl Browser {
    /// A browser showing `dir`.
    pub fn new(dir: PathBuf) -> Self {
        let dir_text = dir.display().to_string();
        Browser {
            dir,
            name: String::new(),
            dir_text,
            listing: None,
        }
    }

    /// Shows `dir` next time.
    pub fn go(&mut self, dir: PathBuf) {
        self.dir_text = dir.display().to_string();
        self.dir = dir;
    }

    /// The chosen path: the name, absolute or in the folder.
    pub fn chosen(&self) -> Option<PathBuf> {
        let name = self.name.trim();
        (!name.is_empty()).then(|| self.dir.join(name))
    }

    /// Draws the browser; returns a path when a file was double-clicked.
    pub fn show(&mut self, ui: &mut Ui, extensions: &[&str]) -> Option<PathBuf> {
        ui.horizontal(|ui| {
            ui.label("folder");
            let r = ui.add(egui::TextEdit::singleline(&mut self.dir_text).desired_width(320.0));
            if r.lost_focus() {
                let d = PathBuf::from(self.dir_text.trim());
                if d.is_dir() {
                    self.dir = d;
                } else {
                    self.dir_text = self.dir.display().to_string();
                }
            }
            if ui.button("⬆ up").clicked()
                && let Some(parent) = self.dir.parent()
            {
                let parent = parent.to_path_buf();
                self.go(parent);
            }
        });
        if self.listing.as_ref().is_none_or(|(d, _)| *d != self.dir) {
            let list = list_dir(&self.dir, extensions).map_err(|e| e.to_string());
            self.listing = Some((self.dir.clone(), list));
        }
        let mut picked = None;
        let mut enter = None;
        egui::ScrollArea::vertical()
            .max_height(260.0)
            .auto_shrink([false, true])
            .show(ui, |ui| match &self.listing {
                Some((_, Ok(entries))) => {
                    for e in entries {
                        let label = if e.is_dir {
                            format!("📁 {}", e.name)
                        } else {
                            e.name.clone()
                        };
                        let r = ui.selectable_label(!e.is_dir && e.name == self.name, label);
                        if e.is_dir && r.clicked() {
                            enter = Some(self.dir.join(&e.name));
                        } else if r.double_clicked() {
                            picked = Some(self.dir.join(&e.name));
                        } else if r.clicked() {
                            self.name = e.name.clone();
                        }
                    }
                }
                Some((_, Err(e))) => {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                None => {}
            });
        if let Some(d) = enter {
            self.go(d);
        }
        ui.horizontal(|ui| {
            ui.label("file");
            ui.add(egui::TextEdit::singleline(&mut self.name).desired_width(320.0));
        });
        picked
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("marcher-view-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn saving_then_opening_gives_the_same_scene_for_every_shipped_scene() {
        let dir = scenes_dir().expect("the scenes folder");
        let out = tmp("roundtrip");
        let presets = presets(&dir);
        assert!(presets.len() > 10, "{presets:?}");
        for rel in presets {
            let opened = open(&dir.join(&rel)).unwrap_or_else(|e| panic!("{e}"));
            let saved = out.join("saved.toml");
            save_toml(&opened.scene, opened.animation.as_ref(), &saved).unwrap();
            let again = open(&saved).unwrap();
            assert!(again.is_toml);
            assert_eq!(again.scene, opened.scene, "{}", rel.display());
        }
        std::fs::remove_dir_all(out).unwrap();
    }

    #[test]
    fn the_seeds_files_and_pngs_are_not_overwritten_by_save() {
        let dir = scenes_dir().unwrap();
        let legacy = open(&dir.join("legacy/Configuration_3_julia.txt")).unwrap();
        assert!(!legacy.is_toml);
        assert_eq!(
            toml_sibling(Path::new("a/Configuration.txt")),
            Path::new("a/Configuration.toml")
        );
        let out = tmp("png");
        let png = out.join("r.png");
        let mut scene = Scene::default();
        scene.image.width = 8;
        scene.image.height = 6;
        let film = marcher_render::render(&scene, &Default::default()).unwrap();
        let toml = marcher_scene::to_toml_string(&scene);
        marcher_render::write_png(&png, &film, scene.output.transfer(), 8, Some(&toml)).unwrap();
        let from_png = open(&png).unwrap();
        assert!(!from_png.is_toml);
        assert_eq!(from_png.scene, scene);
        std::fs::remove_dir_all(out).unwrap();
    }

    #[test]
    fn a_bad_file_is_refused_with_its_line_and_field() {
        let out = tmp("bad");
        let p = out.join("bad.toml");
        std::fs::write(&p, "[camera]\nfov_y_deg = 500\n").unwrap();
        let e = open(&p).unwrap_err();
        assert!(
            e.contains("bad.toml:2:") && e.contains("camera.fov_y_deg"),
            "{e}"
        );
        let e = open(&out.join("missing.toml")).unwrap_err();
        assert!(e.contains("missing.toml"), "{e}");
        let e = save_toml(&Scene::default(), None, &out.join("no/such/dir/x.toml")).unwrap_err();
        assert!(e.contains("cannot write"), "{e}");
        std::fs::remove_dir_all(out).unwrap();
    }

    #[test]
    fn the_listing_shows_folders_then_matching_files() {
        let d = tmp("list");
        std::fs::create_dir(d.join("sub")).unwrap();
        for f in ["b.toml", "a.PNG", "c.rs", ".hidden.toml"] {
            std::fs::write(d.join(f), "").unwrap();
        }
        let names: Vec<_> = list_dir(&d, &["toml", "png"])
            .unwrap()
            .into_iter()
            .map(|e| e.name)
            .collect();
        assert_eq!(names, ["sub", "a.PNG", "b.toml"]);
        assert!(list_dir(&d.join("nope"), &["toml"]).is_err());
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn presets_include_the_seeds_configurations_but_not_their_scene_files() {
        let dir = scenes_dir().unwrap();
        let p = presets(&dir);
        assert!(p.contains(&PathBuf::from("julia.toml")));
        assert!(p.contains(&PathBuf::from("legacy/Configuration_3_julia.txt")));
        assert!(p.iter().all(|x| !x.to_string_lossy().contains("scene_")));
    }
}

//! Marcher's core: formulas, quaternions, sphere tracing, normals, shading, the camera,
//! sampling and the per-pixel kernel. No I/O, no threads, no allocation per pixel.
#![warn(missing_docs)]

pub mod camera;
pub mod environment;
pub mod fractal;
pub mod lane;
pub mod march;
pub mod normal;
pub mod packet;
pub mod palette;
pub mod params;
pub mod pixel;
pub mod quat;
pub mod rotation;
pub mod sample;
pub mod scene;
pub mod shade;
pub mod simd;
pub mod texture;

pub use fractal::{FORMULAS, Fractal};
pub use pixel::{Kernel, PixelValue, Tile};
pub use scene::Scene;

#[cfg(test)]
mod layers {
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::Path;

    /// The crate's modules that each top-level module's code names (`crate::x`, or an item
    /// the crate root re-exports), outside comments and tests.
    fn imports() -> BTreeMap<String, BTreeSet<String>> {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let root = std::fs::read_to_string(src.join("lib.rs")).unwrap();
        let modules: Vec<String> = root
            .lines()
            .filter_map(|l| l.strip_prefix("pub mod "))
            .map(|m| m.trim_end_matches(';').to_string())
            .collect();
        let reexports = [
            ("crate::Fractal", "fractal"),
            ("crate::FORMULAS", "fractal"),
            ("crate::Kernel", "pixel"),
            ("crate::PixelValue", "pixel"),
            ("crate::Tile", "pixel"),
            ("crate::Scene", "scene"),
        ];
        let mut graph = BTreeMap::new();
        for m in &modules {
            let mut text = String::new();
            let file = src.join(format!("{m}.rs"));
            let dir = src.join(m);
            let mut files = vec![];
            if file.exists() {
                files.push(file);
            }
            let mut stack = vec![dir];
            while let Some(d) = stack.pop() {
                for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
                    let p = e.path();
                    if p.is_dir() {
                        stack.push(p);
                    } else if p.extension().is_some_and(|x| x == "rs") {
                        files.push(p);
                    }
                }
            }
            // Tests may reach across layers: a file's test module (at its end, by the
            // crate's convention) and the `tests.rs` files are left out.
            files.retain(|f| !f.ends_with("tests.rs"));
            for f in files {
                let code = std::fs::read_to_string(f).unwrap();
                let code = code.split("#[cfg(test)]").next().unwrap_or_default();
                for line in code.lines() {
                    if !line.trim_start().starts_with("//") {
                        text.push_str(line);
                        text.push('\n');
                    }
                }
            }
            let mut uses = BTreeSet::new();
            for other in modules.iter().filter(|o| *o != m) {
                let named = text.contains(&format!("crate::{other}::"))
                    || text.contains(&format!("crate::{other}}}"))
                    || text.contains(&format!("crate::{{{other}"));
                if named {
                    uses.insert(other.clone());
                }
            }
            for (item, owner) in reexports {
                if *owner != **m && text.contains(item) {
                    uses.insert(owner.to_string());
                }
            }
            graph.insert(m.clone(), uses);
        }
        graph
    }

    /// No module of the crate imports, directly or through others, one that imports it:
    /// the lane trait, the formulas, the lanes layer (`packet`), the pixel kernel and the
    /// band layer (`simd`) stack up without a cycle.
    #[test]
    fn modules_import_each_other_without_a_cycle() {
        let graph = imports();
        assert!(graph["simd"].contains("packet") && graph["simd"].contains("pixel"));
        assert!(graph["pixel"].contains("packet"));
        for start in graph.keys() {
            // Every module reachable from `start`, with the path that reaches it.
            let mut seen = BTreeMap::new();
            let mut stack = vec![(start.clone(), vec![start.clone()])];
            while let Some((m, path)) = stack.pop() {
                for next in &graph[&m] {
                    let mut longer = path.clone();
                    longer.push(next.clone());
                    assert_ne!(next, start, "import cycle: {}", longer.join(" → "));
                    if seen.insert(next.clone(), ()).is_none() {
                        stack.push((next.clone(), longer));
                    }
                }
            }
        }
    }
}

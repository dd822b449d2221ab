//! Writes a fuzz target's seed corpus (see `marcher_fuzz::corpus`) into a folder:
//! `cargo run -p marcher-fuzz --example write_corpus -- <toml|seed|png|render> <folder>`.

use marcher_fuzz::{Target, corpus};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [name, dir] = args.as_slice() else {
        eprintln!("usage: write_corpus <toml|seed|png|render> <folder>");
        std::process::exit(2);
    };
    let Some(target) = Target::from_name(name) else {
        eprintln!("write_corpus: unknown target `{name}`");
        std::process::exit(2);
    };
    let dir = std::path::Path::new(dir);
    std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let seeds = corpus(target);
    for s in &seeds {
        let path = dir.join(format!("seed-{}", s.name));
        std::fs::write(&path, &s.data).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    println!("{}: {} seeds in {}", name, seeds.len(), dir.display());
}

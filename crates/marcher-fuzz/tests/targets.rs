//! Every fuzz target's body over its seed corpus and a fixed set of mutated inputs, on
//! stable, so the harness stays alive between fuzzing runs (the long runs are
//! `fuzz/run.sh`, on nightly).

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

use marcher_fuzz::{SEED_SPLIT, Seed, Target, corpus, exercise, exercise_body};

/// Mutated inputs per reader target; the render target runs a quarter as many, as most of
/// its inputs that read render a pixel.
const MUTATIONS: usize = 60_000;

fn run(target: Target, mutations: usize) {
    let seed = 0x6d61_7263_6865_7200 | target as u64;
    match exercise(target, mutations, seed) {
        Ok(runs) => eprintln!("{}: {runs} inputs", target.name()),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn toml_reader_survives_its_corpus_and_mutations() {
    run(Target::Toml, MUTATIONS);
}

#[test]
fn seed_reader_survives_its_corpus_and_mutations() {
    run(Target::Seed, MUTATIONS);
}

#[test]
fn png_reader_survives_its_corpus_and_mutations() {
    run(Target::Png, MUTATIONS);
}

#[test]
fn one_pixel_render_survives_its_corpus_and_mutations() {
    run(Target::Render, MUTATIONS / 4);
}

#[test]
fn every_corpus_is_there_and_read() {
    for t in Target::ALL {
        let n = corpus(t).len();
        assert!(n >= 10, "{}: {n} inputs", t.name());
    }
    // The bodies pass over what their readers refuse, so the seeds must be accepted, or
    // the runs above would try only the refusals.
    let toml = corpus(Target::Toml);
    let read = toml
        .iter()
        .filter(|s| {
            marcher_scene::from_toml_str(&String::from_utf8_lossy(&s.data), "c.toml").is_ok()
        })
        .count();
    assert!(
        read * 4 >= toml.len() * 3,
        "{read} of {} TOML scenes read",
        toml.len()
    );
    let png = corpus(Target::Png);
    let embedded = png
        .iter()
        .filter(|s| matches!(marcher_scene::embedded_scene(&s.data), Ok(Some(_))))
        .count();
    assert!(
        embedded >= 10,
        "{embedded} of {} PNGs carry a scene",
        png.len()
    );
    let seed = corpus(Target::Seed);
    let read = seed
        .iter()
        .filter(|s| {
            let i = s.data.iter().position(|&b| b == SEED_SPLIT);
            let (config, scene) = match i {
                Some(i) => (&s.data[..i], &s.data[i + 1..]),
                None => (&s.data[..], &[][..]),
            };
            let scene = String::from_utf8_lossy(scene).into_owned();
            marcher_scene::legacy::read_with(
                std::path::Path::new("Configuration.txt"),
                &String::from_utf8_lossy(config),
                |_| Ok(scene),
            )
            .is_ok()
        })
        .count();
    assert!(read >= 10, "{read} of {} seed inputs read", seed.len());
}

#[test]
fn a_panicking_body_fails_the_run_and_keeps_its_input() {
    let corpus = [Seed {
        name: "a".into(),
        data: b"version = 1\n".to_vec(),
    }];
    // Panics on the third mutated input.
    let count = std::sync::atomic::AtomicUsize::new(0);
    let body = |_: &[u8]| {
        if count.fetch_add(1, std::sync::atomic::Ordering::Relaxed) == 3 {
            panic!("found");
        }
    };
    let e = exercise_body("demo", &corpus, body, 10, 1).unwrap_err();
    assert!(e.contains("mutation 2") && e.ends_with(": found"), "{e}");
    let path = e
        .split("saved to ")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .unwrap();
    assert!(std::fs::metadata(path).is_ok(), "{e}");
    let _ = std::fs::remove_file(path);
    assert_eq!(exercise_body("demo", &corpus, |_| {}, 10, 1), Ok(11));
}

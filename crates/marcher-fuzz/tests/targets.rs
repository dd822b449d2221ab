//! Every fuzz target's body over its seed corpus and a fixed set of mutated inputs, on
//! stable, so the harness stays alive between fuzzing runs (the long runs are
//! `fuzz/run.sh`, on nightly).

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

use marcher_fuzz::{SEED_SPLIT, Seed, Target, corpus, exercise, exercise_body};

/// Mutated inputs per reader target; the render target runs a quarter as many, as most of
/// its inputs that read render a pixel.
const MUTATIONS: usize = 60_000;

/// Runs `target` over its corpus and `mutations` mutated inputs, of which at least
/// `accepted_percent` must be accepted by its reader (or the mutations test only its
/// refusals, and the harness has rotted).
///
/// `MARCHER_FUZZ_MUTATIONS` and `MARCHER_FUZZ_SEED` change the count (every target then
/// runs that many) and the seed, for a longer hunt on stable.
fn run(target: Target, mutations: usize, accepted_percent: usize) {
    let env = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<u64>().ok());
    let mutations = env("MARCHER_FUZZ_MUTATIONS").map_or(mutations, |n| n as usize);
    let seed = env("MARCHER_FUZZ_SEED").unwrap_or(0x6d61_7263_6865_7200) ^ target as u64;
    match exercise(target, mutations, seed) {
        Ok(e) => {
            eprintln!(
                "{}: {} inputs, {} mutations accepted, {} open bugs met",
                target.name(),
                e.runs,
                e.accepted,
                e.open_bugs
            );
            assert!(
                e.accepted * 100 >= mutations * accepted_percent,
                "{}: only {} of {mutations} mutations accepted",
                target.name(),
                e.accepted
            );
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn toml_reader_survives_its_corpus_and_mutations() {
    run(Target::Toml, MUTATIONS, 2);
}

#[test]
fn seed_reader_survives_its_corpus_and_mutations() {
    run(Target::Seed, MUTATIONS, 10);
}

#[test]
fn png_reader_survives_its_corpus_and_mutations() {
    run(Target::Png, MUTATIONS, 10);
}

#[test]
fn one_pixel_render_survives_its_corpus_and_mutations() {
    run(Target::Render, MUTATIONS / 4, 2);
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
        true
    };
    let e = exercise_body("demo", &corpus, body, |_| false, 10, 1).unwrap_err();
    assert!(e.contains("mutation 2") && e.ends_with(": found"), "{e}");
    let path = e
        .split("saved to ")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .unwrap();
    assert!(std::fs::metadata(path).is_ok(), "{e}");
    let _ = std::fs::remove_file(path);
    let all = exercise_body("demo", &corpus, |_| true, |_| false, 10, 1).unwrap();
    assert_eq!((all.runs, all.accepted, all.open_bugs), (11, 10, 0));
    // A panic on an open bug is counted, not failed.
    let known = exercise_body("demo", &corpus, |_| panic!("open"), |_| true, 10, 1).unwrap();
    assert_eq!((known.runs, known.accepted, known.open_bugs), (11, 0, 11));
}

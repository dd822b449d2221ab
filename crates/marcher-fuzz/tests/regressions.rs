//! The inputs on which a fuzz target once failed, replayed: every file of
//! `regressions/<target>/` (bugs fixed). Reproducers of bugs not fixed yet sit in
//! `regressions/open/<target>/`, each replayed by an ignored test of its own below until
//! the fix moves it up to `regressions/<target>/` (none is open now).

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

use marcher_fuzz::{Target, open_bug, regressions_dir, replay};
use std::path::{Path, PathBuf};

#[test]
fn fixed_bugs_stay_fixed() {
    let mut failures = Vec::new();
    for t in Target::ALL {
        match replay(t, &regressions_dir(t)) {
            Ok(n) => eprintln!("{}: {n} reproducers", t.name()),
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// With `MARCHER_FUZZ_CORPUS=1`, every input that libFuzzer kept in `fuzz/corpus/<target>/`
/// (not in git) is replayed too: after a change, the code still survives the inputs of the
/// last campaign, without nightly.
#[test]
fn fuzz_corpora_replay_when_asked() {
    if std::env::var_os("MARCHER_FUZZ_CORPUS").is_none() {
        return;
    }
    let mut failures = Vec::new();
    for t in Target::ALL {
        let dir = marcher_fuzz::repo_root().join("fuzz/corpus").join(t.name());
        match replay(t, &dir) {
            Ok(n) => eprintln!("{}: {n} corpus inputs", t.name()),
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn open(target: Target) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("regressions/open")
        .join(target.name())
}

#[test]
fn the_open_reproducers_still_fail_and_are_recognised() {
    // Each open reproducer is recognised by `open_bug` (so the mutation tests pass over
    // it, and only it) and still fails; once it passes, its bug is fixed: move the file to
    // `regressions/<target>/` and delete its entry in `open_bug` and its ignored test.
    for t in Target::ALL {
        for p in marcher_fuzz::files_in(&open(t)) {
            let data = std::fs::read(&p).unwrap();
            assert!(
                open_bug(t, &data).is_some(),
                "{}: not recognised",
                p.display()
            );
            let result = marcher_fuzz::caught(|| t.run(&data));
            assert!(
                result.is_err(),
                "{} passes now, so its bug is fixed: move it to regressions/{}/, and delete \
                 its case of `open_bug` and its ignored test",
                p.display(),
                t.name()
            );
        }
    }
}

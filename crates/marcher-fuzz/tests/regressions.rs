//! The inputs on which a fuzz target once failed, replayed: every file of
//! `regressions/<target>/` (bugs fixed). Reproducers of bugs not fixed yet sit in
//! `regressions/open/<target>/`, each replayed by an ignored test of its own below until
//! the fix moves it up to `regressions/<target>/`.

#[global_allocator]
static ALLOC: marcher_fuzz::LimitedAlloc = marcher_fuzz::LimitedAlloc;

use marcher_fuzz::{Target, regressions_dir, replay};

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

#!/usr/bin/env bash
# Fuzzes Marcher with cargo-fuzz (libFuzzer, nightly): seeds each target's corpus from the
# repository's scenes and PNGs, builds the targets, then runs them one after the other, one
# process each (no -jobs, no -fork), for SECONDS each, and prints every run's executions.
# A crash, a hang (an input over 10 s), an allocation over 1 GiB or a process over 2 GiB
# stops that target's run and leaves the input in fuzz/artifacts/<target>/ (see
# fuzz/README.md for what to do with it).
#
#   fuzz/run.sh [SECONDS] [TARGET...]      (default: 60 seconds; toml seed png render)
#
# Needs a nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`). Environment:
#   FUZZ_SANITIZER  none (the default: five times the executions per second; the targets'
#                   allocator still aborts on an allocation over 1 GiB) or address
#                   (AddressSanitizer, for the unsafe SIMD code under the render target)
#   FUZZ_RUNS       stop a target after this many executions instead (still at most SECONDS)
#   FUZZ_NO_BUILD   1: run the targets as last built (a campaign keeps one build of the
#                   code while the working tree changes)
#   FUZZ_ARGS       more libFuzzer flags
#   FUZZ_LOG        file that gets one line per run (default fuzz/runs.log)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(toml seed png render)
sanitizer=${FUZZ_SANITIZER:-none}
log=${FUZZ_LOG:-runs.log}

if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "fuzz/run.sh: needs a nightly toolchain and cargo-fuzz (cargo install cargo-fuzz)" >&2
  exit 2
fi
host=$(rustc +nightly -vV | sed -n 's/^host: //p')
bin=target/$sanitizer/$host/release

# The seeds, written by marcher-fuzz's example on stable (built apart from the main
# target folder, so as not to wait on other builds there). libFuzzer adds what it finds
# to the same folders.
for t in "${targets[@]}"; do
  CARGO_TARGET_DIR=target/stable cargo run -q --manifest-path ../Cargo.toml \
    -p marcher-fuzz --example write_corpus -- "$t" "corpus/$t"
done

# Debug assertions (and so overflow checks) on, as in the test and dev profiles.
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  cargo +nightly fuzz build -a -s "$sanitizer" --target-dir "target/$sanitizer"
fi

failed=0
for t in "${targets[@]}"; do
  mkdir -p "artifacts/$t"
  out=$(mktemp)
  limits=(-max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10)
  [ -z "${FUZZ_RUNS:-}" ] || limits+=(-runs="$FUZZ_RUNS")
  start=$(date +%s)
  set +e
  # The dictionary holds the formats' keys, values and extreme numbers.
  # shellcheck disable=SC2086 # FUZZ_ARGS is a list of flags
  "$bin/$t" "corpus/$t" "${limits[@]}" -dict="dict/$t.dict" -print_final_stats=1 \
    -artifact_prefix="artifacts/$t/" ${FUZZ_ARGS:-} >"$out" 2>&1
  status=$?
  set -e
  took=$(($(date +%s) - start))
  grep -E "DONE|ERROR|panicked|SUMMARY|Test unit written|deadly signal|timeout|out-of-memory|malloc" "$out" | head -20 || true
  [ "$status" = 0 ] || { failed=1; tail -60 "$out" > "artifacts/$t/last-failure.log"; }
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out" | tail -1)
  [ -n "$execs" ] || execs=$(grep -Eo '^#[0-9]+' "$out" | tail -1 | tr -d '#')
  rate=$(( ${execs:-0} / (took > 0 ? took : 1) ))
  line="$(date -u +%Y-%m-%dT%H:%M:%SZ) $t ($sanitizer): ${execs:-?} executions in ${took}s ($rate exec/s), exit $status, corpus $(find "corpus/$t" -type f | wc -l) files"
  echo "$line" | tee -a "$log"
  rm -f "$out"
done
exit $failed

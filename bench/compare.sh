#!/usr/bin/env bash
# Peer benchmark: time Marcher against Mandelbulber2 and POV-Ray on the shared peer
# scenes, on this machine, in one run, and compare the pictures.
#
# For each scene in scenes/peers/ among julia_quat, sierpinski, mandelbulb, mandelbox: REPS+1
# rounds (the first a dropped warm-up), each one render of
#   - Marcher on every core and Marcher with --threads 1 (per-core speed),
#   - Mandelbulber2 and POV-Ray through the shared run.sh scripts (POV-Ray only has
#     julia_quat),
# all whole-process wall time, interleaved so that the machine's drift during the run
# falls on every program alike; then marcher compare of Marcher's PNG against each
# peer's PNG.
# Plus REPS 16x12 Marcher renders (fixed costs: start-up, scene parse, PNG write), and
# REPS renders of the first scene with precision = "f64".
# Plus REPS rounds of each scene at 1280x960 on every core and on one thread (thread
# scaling where the process's fixed costs weigh less).
# Plus REPS rounds of each light-effect scene (scenes/mandelbox_ao, kifs_menger_ao_rays,
# mandelbox_fog_glow) with and without its ambient occlusion, fog and glow: their cost as
# a multiple of the plain frame (the render's own time).
# Plus REPS rounds of scenes/peers/julia_quat.toml path traced (render.mode = "path", 16
# paths per pixel, 4 bounces) beside the same scene lit directly: paths per second against
# camera rays per second.
# Prints medians (sort/awk) as a plain-text table, then the 1 -> N thread scaling of each
# scene: of the whole process, and of the render alone (its time from --timings), and of
# the whole process at 1280x960.
#
# Usage:  bench/compare.sh
# Env:    REPS        timed runs per measurement (default 7)
#         OUT         output folder (default ${TMPDIR:-/tmp}/marcher-compare)
#         PEER_BENCH  shared peer scene folder (default <repo>/../shared/bench)
#         MANDELBULBER, POVRAY, POV_THREADS   passed through to the peer run.sh scripts
# Exit:   0 Marcher built and rendered every scene (missing or failing peers are
#         reported and skipped); 1 Marcher failed to build or render, or no scene found;
#         2 bad settings.
set -u
export LC_ALL=C   # '.' decimal point in $EPOCHREALTIME, awk and the peers' output

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
reps="${REPS:-7}"
out="${OUT:-${TMPDIR:-/tmp}/marcher-compare}"
peer_bench="${PEER_BENCH:-$repo/../shared/bench}"
mb_bin="${MANDELBULBER:-mandelbulber2}"
pov_bin="${POVRAY:-povray}"
all_scenes=(julia_quat sierpinski mandelbulb mandelbox)

case "$reps" in
  '' | *[!0-9]* | 0) echo "compare.sh: REPS must be a positive integer (got '$reps')" >&2; exit 2 ;;
esac
mkdir -p "$out" || { echo "compare.sh: cannot create $out" >&2; exit 2; }
out="$(cd "$out" && pwd)"
cd "$repo" || exit 2

note() { echo "compare.sh: $*" >&2; }

# Sets the variable named $1 to the time now, in seconds. No subshell: a command
# substitution's fork would fall inside the interval timed.
stamp() {
  if [ -n "${EPOCHREALTIME:-}" ]; then printf -v "$1" '%s' "$EPOCHREALTIME"
  else printf -v "$1" '%s' "$(date +%s.%N)"; fi
}

# Median of the numbers given as arguments, with as many decimals as the most precise
# of them (at least 3).
median() {
  printf '%s\n' "$@" | sort -g |
    awk '{ a[NR] = $1; d = index($1, ".") ? length($1) - index($1, ".") : 0
           if (d > dec) dec = d }
         END { if (NR == 0) exit 1
               m = (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2
               printf "%.*f\n", (dec > 3 ? dec : 3), m }'
}

# Peer median / Marcher median as "12.3x" (the third argument, if any, is the decimals),
# or "-" when either is not a number.
ratio() {
  awk -v p="$1" -v m="$2" -v d="${3:-1}" 'BEGIN {
    if (p ~ /^[0-9.]+$/ && m ~ /^[0-9.]+$/ && m + 0 > 0) printf ("%." d "fx\n"), p / m
    else print "-" }'
}

# ---------------------------------------------------------------- build
marcher="$repo/target/release/marcher"
if ! cargo build --release -p marcher-cli --quiet >"$out/build.log" 2>&1; then
  note "cargo build --release -p marcher-cli failed:"
  cat "$out/build.log" >&2
  exit 1
fi
[ -x "$marcher" ] || { note "no binary at $marcher after the build"; exit 1; }

# One timed Marcher render: prints the wall seconds and the render's own milliseconds
# (from --timings: the render with its rows' encoding, without start-up, the scene, the
# end of the PNG, fsync and rename); fails when marcher fails or writes no image.
# Args: log file, output PNG, then extra marcher arguments.
marcher_run() {
  local log="$1" png="$2" t0 t1 rc said render
  shift 2
  rm -f "$png"
  # Into a file, not a command substitution: that would add a fork to the time taken.
  stamp t0
  "$marcher" render "$@" -o "$png" --quiet --timings >"$out/said.txt" 2>&1
  rc=$?
  stamp t1
  said="$(cat "$out/said.txt")"
  printf '%s\n' "$said" >>"$log"
  if [ "$rc" -ne 0 ] || [ ! -s "$png" ]; then
    note "marcher render $* -o $png failed (exit $rc, log: $log):"
    tail -n 5 "$log" | sed 's/^/    /' >&2
    return 1
  fi
  render="$(printf '%s\n' "$said" | sed -n 's/^timings (ms):.* render \([0-9.]*\),.*/\1/p')"
  # Seconds to 0.1 ms: a 640x480 render takes under 20 ms, so whole milliseconds would
  # move a ratio of two medians by several per cent.
  awk -v a="$t0" -v b="$t1" -v r="${render:--}" 'BEGIN { printf "%.4f %s\n", b - a, r }'
}

# REPS timed Marcher renders; the times go into the global array runs.
# Args: log, PNG, extra marcher arguments.
runs=()
marcher_reps() {
  local log="$1" png="$2" i t
  shift 2
  runs=()
  for ((i = 0; i < reps; i++)); do
    t="$(marcher_run "$log" "$png" "$@")" || return 1
    runs+=("${t%% *}")
  done
}

# ---------------------------------------------------------------- peers available?
install_hint=0
mb_ok=0 pov_ok=0
mb_script="$peer_bench/peer/run.sh"
pov_script="$peer_bench/povray/run.sh"
if ! command -v "$mb_bin" >/dev/null 2>&1; then
  note "mandelbulber2 not found ('$mb_bin'): skipping it"; install_hint=1
elif [ ! -r "$mb_script" ]; then
  note "no $mb_script (set PEER_BENCH to the shared bench folder): skipping mandelbulber2"
else
  mb_ok=1
fi
if ! command -v "$pov_bin" >/dev/null 2>&1; then
  note "povray not found ('$pov_bin'): skipping it"; install_hint=1
elif [ ! -r "$pov_script" ]; then
  note "no $pov_script (set PEER_BENCH to the shared bench folder): skipping povray"
else
  pov_ok=1
fi

# One timed render of one scene through a peer's run.sh: prints its seconds; fails when
# the script fails or prints no time for the scene. Args: script, log, scene.
peer_once() {
  local script="$1" log="$2" scene="$3" rc lines t
  lines="$(bash "$script" "$scene" 2>>"$log")"
  rc=$?
  t="$(printf '%s\n' "$lines" | awk -v s="$scene" '$1 == s { print $2 }')"
  if [ "$rc" -ne 0 ] || [ -z "$t" ]; then
    note "$(basename "$(dirname "$script")")/run.sh $scene failed (exit $rc; see $log):"
    sed 's/^/    /' "$log" >&2
    return 1
  fi
  echo "$t"
}

# "agreement grey" from marcher compare A B, or "? ?" on failure.
compare_png() {
  local res agree grey
  if ! res="$("$marcher" compare "$1" "$2" 2>&1)"; then
    note "marcher compare $1 $2 failed: $res"; echo "? ?"; return
  fi
  agree="$(printf '%s\n' "$res" | sed -n 's/.*agreement \([0-9.]*\) %.*/\1/p')"
  grey="$(printf '%s\n' "$res" | sed -n 's/.*difference \([0-9.]*\) levels.*/\1/p')"
  if [ -z "$agree" ] || [ -z "$grey" ]; then
    note "cannot read marcher compare output: $res"; echo "? ?"; return
  fi
  echo "$agree $grey"
}

# ---------------------------------------------------------------- scenes
scenes=()
for s in "${all_scenes[@]}"; do
  if [ -r "scenes/peers/$s.toml" ]; then scenes+=("$s"); else note "no scenes/peers/$s.toml: skipping $s"; fi
done
[ "${#scenes[@]}" -gt 0 ] || { note "no peer scene in $repo/scenes/peers"; exit 1; }

status=0
rows=()
scaling=()
t_all=() t_one=()
samples=()
for s in "${scenes[@]}"; do
  scene="scenes/peers/$s.toml"
  log="$out/$s.marcher.log"
  : >"$log"
  # Rounds: Marcher on every core, Marcher on one thread, then each peer once, so that
  # the machine's drift over the run falls on every program alike. REPS+1 rounds, the
  # first a warm-up.
  mb_on=0 pov_on=0
  [ "$mb_ok" = 1 ] && [ -r "$peer_bench/peer/$s.fract" ] && mb_on=1
  [ "$pov_ok" = 1 ] && [ -r "$peer_bench/povray/$s.pov" ] && pov_on=1
  : >"$out/$s.mandelbulber2.log"
  : >"$out/$s.povray.log"
  t_all=() t_one=() t_mb=() t_pov=() r_all=() r_one=()
  failed=0
  note "$s: $((reps + 1)) rounds of marcher (every core, one thread)$([ "$mb_on" = 1 ] && echo ", mandelbulber2")$([ "$pov_on" = 1 ] && echo ", povray")"
  for ((round = 0; round <= reps; round++)); do
    if ! a="$(marcher_run "$log" "$out/$s.marcher.png" "$scene")" ||
       ! o="$(marcher_run "$log" "$out/$s.marcher-1t.png" "$scene" --threads 1)"; then
      failed=1
      break
    fi
    read -r a a_render <<<"$a"
    read -r o o_render <<<"$o"
    if [ "$mb_on" = 1 ]; then
      if m="$(PEER_OUT="$out/mandelbulber2" peer_once "$mb_script" "$out/$s.mandelbulber2.log" "$s")"; then
        [ "$round" -gt 0 ] && t_mb+=("$m")
      else
        mb_on=2
      fi
    fi
    if [ "$pov_on" = 1 ]; then
      if p="$(POV_OUT="$out/povray" peer_once "$pov_script" "$out/$s.povray.log" "$s")"; then
        [ "$round" -gt 0 ] && t_pov+=("$p")
      else
        pov_on=2
      fi
    fi
    [ "$round" -gt 0 ] && t_all+=("$a") && t_one+=("$o") && r_all+=("$a_render") && r_one+=("$o_render")
  done
  if [ "$failed" = 1 ]; then
    status=1
    rows+=("$s FAIL FAIL - - - - - - - -")
    continue
  fi
  m_all="$(median "${t_all[@]}")"
  m_one="$(median "${t_one[@]}")"
  samples+=("$s marcher:${t_all[*]}" "$s marcher-1t:${t_one[*]}")
  samples+=("$s marcher render ms:${r_all[*]}" "$s marcher-1t render ms:${r_one[*]}")
  # 1 -> every core: whole process, and the render alone (its own timings).
  scaling+=("$s $(ratio "$m_one" "$m_all" 2) $(ratio "$(median "${r_one[@]}")" "$(median "${r_all[@]}")" 2)")

  m_mb="-" m_pov="-" c_mb="- -" c_pov="- -"
  case "$mb_on" in
    1) m_mb="$(median "${t_mb[@]}")"
       samples+=("$s mandelbulber2:${t_mb[*]}")
       c_mb="$(compare_png "$out/$s.marcher.png" "$out/mandelbulber2/$s.png")" ;;
    2) m_mb="failed" ;;
    *) [ "$mb_ok" = 0 ] && m_mb="n/a" ;;
  esac
  case "$pov_on" in
    1) m_pov="$(median "${t_pov[@]}")"
       samples+=("$s povray:${t_pov[*]}")
       c_pov="$(compare_png "$out/$s.marcher.png" "$out/povray/$s.png")" ;;
    2) m_pov="failed" ;;
    *) [ "$pov_ok" = 0 ] && m_pov="n/a" ;;
  esac
  rows+=("$s $m_all $m_one $m_mb $m_pov $(ratio "$m_mb" "$m_all") $(ratio "$m_pov" "$m_all") $c_mb $c_pov")
done

# Fixed costs: a 16x12 render of the first scene that rendered.
tiny="-"
tiny_scene="${scenes[0]}"
if [ "$status" = 0 ]; then
  note "16x12 fixed cost"
  if marcher_reps "$out/tiny.marcher.log" "$out/tiny.marcher.png" \
       "scenes/peers/$tiny_scene.toml" --width 16 --height 12; then
    tiny="$(median "${runs[@]}")"
    samples+=("16x12 marcher:${runs[*]}")
  else
    status=1
  fi
fi

# Double precision: the first scene again with precision = "f64", every core.
f64_time="-"
if [ "$status" = 0 ]; then
  note "$tiny_scene: marcher, precision = \"f64\""
  awk '{ print } /^\[march\]/ { print "precision = \"f64\"" }' "scenes/peers/$tiny_scene.toml" >"$out/$tiny_scene.f64.toml"
  if grep -q '^precision = "f64"' "$out/$tiny_scene.f64.toml" &&
     marcher_reps "$out/f64.marcher.log" "$out/$tiny_scene.f64.marcher.png" "$out/$tiny_scene.f64.toml"; then
    f64_time="$(median "${runs[@]}")"
    samples+=("$tiny_scene marcher-f64:${runs[*]}")
  else
    note "the f64 render failed (see $out/f64.marcher.log)"
    status=1
  fi
fi

# Thread scaling of the whole process at 1280x960 (4x the pixels, so the process's fixed
# costs weigh a quarter as much): interleaved rounds of every core and one thread, per
# scene, REPS+1 rounds, the first a warm-up.
big_scaling=()
if [ "$status" = 0 ]; then
  : >"$out/big.marcher.log"
  for s in "${scenes[@]}"; do
    note "$s at 1280x960: $((reps + 1)) rounds of marcher (every core, one thread)"
    b_all=() b_one=()
    for ((round = 0; round <= reps; round++)); do
      if ! a="$(marcher_run "$out/big.marcher.log" "$out/$s.1280.marcher.png" "scenes/peers/$s.toml" --width 1280 --height 960)" ||
         ! o="$(marcher_run "$out/big.marcher.log" "$out/$s.1280.marcher-1t.png" "scenes/peers/$s.toml" --width 1280 --height 960 --threads 1)"; then
        status=1
        break 2
      fi
      [ "$round" -gt 0 ] && b_all+=("${a%% *}") && b_one+=("${o%% *}")
    done
    b_m_all="$(median "${b_all[@]}")"
    b_m_one="$(median "${b_one[@]}")"
    samples+=("$s 1280x960 marcher:${b_all[*]}" "$s 1280x960 marcher-1t:${b_one[*]}")
    big_scaling+=("$s $(ratio "$b_m_one" "$b_m_all" 2) $b_m_one $b_m_all")
  done
fi

# The cost of the light's effects: each effect scene as shipped against the same scene with
# its ambient occlusion, fog and glow turned off, interleaved rounds at 640x480 on every
# core, REPS+1 rounds, the first a warm-up.
effect_scenes=(mandelbox_ao kifs_menger_ao_rays mandelbox_fog_glow)
effects=()
if [ "$status" = 0 ]; then
  : >"$out/effects.marcher.log"
  for s in "${effect_scenes[@]}"; do
    [ -r "scenes/$s.toml" ] || { note "no scenes/$s.toml: skipping it"; continue; }
    awk '/^\[/ { table = $1 }
         table == "[ao]" && /^mode *=/ { print "mode = \"off\""; next }
         table == "[fog]" && /^density *=/ { print "density = 0.0"; next }
         table == "[glow]" && /^intensity *=/ { print "intensity = 0.0"; next }
         { print }' "scenes/$s.toml" >"$out/$s.plain.toml"
    note "$s: $((reps + 1)) rounds of marcher with and without its effects"
    e_on=() e_off=()
    for ((round = 0; round <= reps; round++)); do
      if ! a="$(marcher_run "$out/effects.marcher.log" "$out/$s.marcher.png" "scenes/$s.toml" --width 640 --height 480)" ||
         ! o="$(marcher_run "$out/effects.marcher.log" "$out/$s.plain.marcher.png" "$out/$s.plain.toml" --width 640 --height 480)"; then
        status=1
        break 2
      fi
      [ "$round" -gt 0 ] && e_on+=("${a#* }") && e_off+=("${o#* }")
    done
    m_on="$(median "${e_on[@]}")"
    m_off="$(median "${e_off[@]}")"
    samples+=("$s render ms:${e_on[*]}" "$s plain render ms:${e_off[*]}")
    effects+=("$s $(ratio "$m_on" "$m_off" 2) $m_on $m_off")
  done
fi

# The path tracer's speed: the Julia peer scene path traced beside the same scene lit
# directly, interleaved rounds at 640x480 on every core.
path_rate="-"
if [ "$status" = 0 ] && [ -r scenes/peers/julia_quat.toml ]; then
  : >"$out/path.marcher.log"
  path_spp=16
  { cat scenes/peers/julia_quat.toml
    printf '\n[render]\nmode = "path"\nsamples = %s\nbounces = 4\n' "$path_spp"
  } >"$out/julia_quat.path.toml"
  note "julia_quat: $((reps + 1)) rounds of marcher path traced ($path_spp paths per pixel) and lit directly"
  p_on=() p_off=()
  for ((round = 0; round <= reps; round++)); do
    if ! a="$(marcher_run "$out/path.marcher.log" "$out/julia_quat.path.marcher.png" "$out/julia_quat.path.toml" --width 640 --height 480)" ||
       ! o="$(marcher_run "$out/path.marcher.log" "$out/julia_quat.direct.marcher.png" scenes/peers/julia_quat.toml --width 640 --height 480)"; then
      status=1
      break
    fi
    [ "$round" -gt 0 ] && p_on+=("${a#* }") && p_off+=("${o#* }")
  done
  if [ "$status" = 0 ]; then
    m_path="$(median "${p_on[@]}")"
    m_direct="$(median "${p_off[@]}")"
    samples+=("julia_quat path render ms:${p_on[*]}" "julia_quat direct render ms:${p_off[*]}")
    # Paths per second and camera rays per second (the peer scene's samples per pixel).
    n="$(sed -n 's/^samples *= *\([0-9]*\).*/\1/p' scenes/peers/julia_quat.toml | head -n 1)"
    path_rate="$(awk -v t="$m_path" -v spp="$path_spp" 'BEGIN { printf "%.3f", 640 * 480 * spp / (t / 1000) / 1e6 }')"
    direct_rate="$(awk -v t="$m_direct" -v n="${n:-1}" 'BEGIN { printf "%.3f", 640 * 480 * n * n / (t / 1000) / 1e6 }')"
  fi
fi

# ---------------------------------------------------------------- report
ncpu="$(nproc 2>/dev/null || echo '?')"
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1)"
[ -n "$cpu" ] || cpu="$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)"
[ -n "$cpu" ] || cpu="unknown"

echo "Marcher peer benchmark: median whole-process wall time of $reps runs after 1 warm-up, 640x480"
echo "CPU: $cpu, nproc $ncpu ($(uname -m))"
echo "marcher: $("$marcher" --version 2>/dev/null)"
echo
fmt='%-12s %9s %9s %9s %9s %8s %8s  %9s %9s  %9s %9s\n'
# shellcheck disable=SC2059  # the format is a constant
{
  printf "$fmt" "" "marcher" "marcher" "mandel-" "povray" "ratio" "ratio" "mb2" "mb2" "povray" "povray"
  printf "$fmt" "scene" "${ncpu}thr s" "1thr s" "bulber2 s" "s" "mb2/m" "pov/m" "agree %" "grey lvl" "agree %" "grey lvl"
  printf "$fmt" "------------" "---------" "---------" "---------" "---------" "--------" "--------" \
    "---------" "---------" "---------" "---------"
  for r in "${rows[@]}"; do
    read -r -a f <<<"$r"
    printf "$fmt" "${f[@]}"
  done
}
echo
for r in "${scaling[@]}"; do
  read -r -a f <<<"$r"
  printf 'thread scaling %s, 1 -> %s threads (1-thread median / %s-thread median): whole process %s, render alone %s\n' \
    "${f[0]}" "$ncpu" "$ncpu" "${f[1]}" "${f[2]}"
done
for r in "${big_scaling[@]}"; do
  read -r -a f <<<"$r"
  printf 'thread scaling %s at 1280x960, 1 -> %s threads: whole process %s (%s s / %s s)\n' \
    "${f[0]}" "$ncpu" "${f[1]}" "${f[2]}" "${f[3]}"
done
if [ "$tiny" = "-" ]; then
  echo "marcher fixed cost (16x12): not measured (a render failed)"
else
  printf 'marcher fixed cost (16x12 %s, %s threads): %s s median\n' "$tiny_scene" "$ncpu" "$tiny"
fi
if [ "$f64_time" != "-" ]; then
  printf 'marcher %s with precision = "f64" (%s threads): %s s median\n' "$tiny_scene" "$ncpu" "$f64_time"
fi
for r in "${effects[@]}"; do
  read -r -a f <<<"$r"
  printf 'effects %s at 640x480: the render takes %s the time without ambient occlusion, fog and glow (%s ms / %s ms)\n' \
    "${f[0]}" "${f[1]}" "${f[2]}" "${f[3]}"
done
if [ "$path_rate" != "-" ]; then
  printf 'path tracer julia_quat at 640x480 (%s paths per pixel, 4 bounces, %s threads): %s Mpaths/s (%s ms); lit directly %s Mrays/s (%s ms)\n' \
    "$path_spp" "$ncpu" "$path_rate" "$m_path" "$direct_rate" "$m_direct"
fi
echo
echo "ratio = peer median / marcher ${ncpu}-thread median (the peers use every core too)."
echo "agree = per-pixel hit/miss agreement, grey = mean grey difference (0-255) where both"
echo "hit, from 'marcher compare' of Marcher's PNG against the peer's."
echo "n/a = peer not available, - = no such peer scene, failed = peer run failed (see stderr)."
echo
echo "runs (s):"
for x in "${samples[@]}"; do
  printf '  %-32s %s\n' "${x%%:*}" "${x#*:}"
done
echo "images and logs: $out"
if [ "$install_hint" = 1 ]; then
  echo
  echo "Some peers are not installed. On Debian/Ubuntu: apt-get install mandelbulber2 povray"
fi
exit "$status"

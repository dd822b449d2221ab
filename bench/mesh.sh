#!/usr/bin/env bash
# Mesh benchmark: `marcher mesh` against Mandelbulber2's voxel export (`-V ply`) of the same
# scene (the shared Sierpinski peer scene, over the box [-1.1, 1.1]^3), at each grid size,
# in one run on this machine: whole-process wall time and peak resident memory
# (/usr/bin/time), and the vertex and triangle counts of each mesh. Then Marcher alone on
# the Menger sponge (scenes/kifs_menger.toml) at 512 and 1024 cells, for the growth of its
# memory with the grid.
#
# Mandelbulber2 counts samples per axis (voxel_samples_x/y/z); Marcher counts cells
# (--resolution N samples N+1 per axis).
#
# Usage:  bench/mesh.sh [SIZES...]      (default: 256 512)
# Env:    MARCHER      the marcher binary (default: target/release/marcher, else
#                      target/debug/marcher)
#         MANDELBULBER the Mandelbulber2 binary (default mandelbulber2)
#         OUT          output folder (default ${TMPDIR:-/tmp}/marcher-mesh-bench)
#         SPONGE       1024 cells of the sponge too (default 1; 0 skips the 1024 run)
# Exit:   0 Marcher meshed every size (a missing Mandelbulber2 is reported and skipped);
#         1 otherwise.
set -u
export LC_ALL=C
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${OUT:-${TMPDIR:-/tmp}/marcher-mesh-bench}"
mb="${MANDELBULBER:-mandelbulber2}"
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(256 512)
marcher="${MARCHER:-}"
if [ -z "$marcher" ]; then
  marcher="$repo/target/release/marcher"
  [ -x "$marcher" ] || marcher="$repo/target/debug/marcher"
fi
[ -x "$marcher" ] || { echo "mesh.sh: no marcher binary at $marcher (cargo build first)" >&2; exit 1; }
mkdir -p "$out/home" || exit 1
fract="$repo/../shared/bench/peer/sierpinski.fract"

# Runs a command under /usr/bin/time; prints "seconds peak_MB".
timed() {
  /usr/bin/time -f '%e %M' -o "$out/time.txt" "$@" >"$out/cmd.log" 2>&1 || {
    echo "mesh.sh: failed: $*" >&2
    tail -5 "$out/cmd.log" >&2
    return 1
  }
  awk '{ printf "%.2f %.0f", $1, $2 / 1024 }' "$out/time.txt"
}

# The vertex and triangle counts in a PLY's header.
ply_counts() {
  head -c 4096 "$1" | tr -d '\r' | awk '/^element vertex/ { v = $3 } /^element face/ { f = $3 } END { print v, f }'
}

printf '%-34s %6s %9s %8s %11s %11s\n' "run" "grid" "wall s" "peak MB" "vertices" "triangles"
status=0
for n in "${sizes[@]}"; do
  if command -v "$mb" >/dev/null 2>&1; then
    ply="$out/home/.mandelbulber/slices/output.ply"
    rm -f "$ply"
    overrides="voxel_custom_limit_enabled=1#voxel_limit_min=-1.1 -1.1 -1.1#voxel_limit_max=1.1 1.1 1.1"
    overrides="$overrides#voxel_samples_x=$n#voxel_samples_y=$n#voxel_samples_z=$n#voxel_max_iter=12"
    if r=$(HOME="$out/home" QT_QPA_PLATFORM=offscreen timed "$mb" --nogui -V ply -O "$overrides" "$fract"); then
      # shellcheck disable=SC2086 # two words
      printf '%-34s %6s %9s %8s %11s %11s\n' "mandelbulber2 -V ply sierpinski" "$n" $r $(ply_counts "$ply")
    fi
  else
    echo "mesh.sh: $mb not found; skipping Mandelbulber2" >&2
  fi
  mine="$out/sierpinski_$n.ply"
  if r=$(timed "$marcher" mesh "$repo/scenes/peers/sierpinski.toml" -o "$mine" -r "$n" \
    --bounds=-1.1,-1.1,-1.1,1.1,1.1,1.1 --quiet); then
    # shellcheck disable=SC2086
    printf '%-34s %6s %9s %8s %11s %11s\n' "marcher mesh sierpinski" "$n" $r $(ply_counts "$mine")
  else
    status=1
  fi
done
sponge=(512)
[ "${SPONGE:-1}" = 1 ] && sponge+=(1024)
for n in "${sponge[@]}"; do
  mine="$out/menger_$n.ply"
  if r=$(timed "$marcher" mesh "$repo/scenes/kifs_menger.toml" -o "$mine" -r "$n" --quiet); then
    # shellcheck disable=SC2086
    printf '%-34s %6s %9s %8s %11s %11s\n' "marcher mesh kifs_menger" "$n" $r $(ply_counts "$mine")
  else
    status=1
  fi
  rm -f "$mine"
done
exit $status

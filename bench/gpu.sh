#!/usr/bin/env bash
# The GPU back end's speed: frames per second at 1920×1080 for the peer scenes and the time
# of an 8K poster (7680×4320), each beside the CPU engine's time for the same image, on the
# first adapter wgpu finds (a software one such as lavapipe gives only a functional run).
# FRAMES=N frames are averaged after one that compiles the pipeline (default 20).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q -p marcher-gpu --example gpu_fps
bin=target/release/examples/gpu_fps
frames=${FRAMES:-20}
for scene in scenes/peers/*.toml; do
  "$bin" "$scene" 1920 1080 "$frames"
done
"$bin" scenes/peers/julia_quat.toml 7680 4320 1

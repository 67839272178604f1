#!/usr/bin/env bash
# Builds the simulator and runs the default scene headless, writing frames,
# summary.json and a PNG preview (the windowed app comes with the rendering
# work). Arguments go to `sph run` (e.g. `./run.sh --device pocl`).
set -euo pipefail
cd "$(dirname "$0")"

tools/setup.sh
cargo build --release -p game
sph="${CARGO_TARGET_DIR:-target}/release/sph"

# The windowed app (`sph app`) is not built yet: until it is, every machine
# gets the headless run.
echo "Running the default scene headless (the windowed app is not built yet)."
"$sph" run data/scenes/thesis_default.ron --headless --until 1.0 --out out/default "$@"
echo
echo "Preview: out/default/preview.png"
echo "Summary: out/default/summary.json"

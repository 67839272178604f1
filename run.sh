#!/usr/bin/env bash
# Builds the simulator and runs the default scene headless, writing frames,
# summary.json and a PNG preview; with a display, then opens the sample app
# (`sph app`) on it. Arguments go to `sph run` (e.g. `./run.sh --device pocl`).
set -euo pipefail
cd "$(dirname "$0")"

tools/setup.sh
cargo build --release -p game
sph="${CARGO_TARGET_DIR:-target}/release/sph"

scene=data/scenes/thesis_default.ron
echo "Running the default scene headless."
"$sph" run "$scene" --headless --until 1.0 --out out/default "$@"
echo
echo "Preview: out/default/preview.png"
echo "Summary: out/default/summary.json"

if [[ -n "${DISPLAY:-}" ]]; then
    echo
    echo "Opening the sample app (Escape quits)."
    "$sph" app "$scene"
else
    echo "No display: the sample app (sph app) needs one; the headless run above is the result."
fi

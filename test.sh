#!/usr/bin/env bash
# Everything CI checks: formatting, lints, and the whole test suite (under
# Xvfb, so the OpenGL tests have a display). Stops at the first failure.
set -euo pipefail
cd "$(dirname "$0")"

step() { printf '\n==> %s\n' "$*"; }

step "System packages (with Open MPI, for the distributed runs' tests)"
tools/setup.sh --mpi

step "Formatting (cargo fmt --check)"
cargo fmt --all -- --check

step "Lints (cargo clippy, warnings are errors)"
cargo clippy --workspace --all-targets -- -D warnings

step "Lints with the salva peer and MPI (cargo clippy -p game --features salva,mpi)"
cargo clippy -p game --features salva,mpi --all-targets -- -D warnings

step "Tests (cargo test, with the salva peer and MPI, under xvfb-run)"
xvfb-run -a -s "-screen 0 1280x1024x24" cargo test --workspace --features game/salva,game/mpi

step "All checks passed"

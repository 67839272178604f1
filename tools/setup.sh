#!/usr/bin/env bash
# Installs the system packages the project needs, if any are missing, and
# checks that Rust is there. A second run installs nothing and takes a moment.
# Debian/Ubuntu (apt); on other systems it lists what to install by hand.
#   tools/setup.sh          what `sph` needs
#   tools/setup.sh --mpi    and Open MPI, to build `--features mpi` (test.sh does)
set -euo pipefail

packages=(
    # OpenCL: PoCL (a CPU device, always there), the ICD loader and libOpenCL.so to link against, clinfo
    pocl-opencl-icd ocl-icd-opencl-dev clinfo
    # OpenGL without a screen: Xvfb (for xvfb-run), Mesa's software renderer over GLX and EGL, glxinfo
    xvfb xauth libgl1-mesa-dri libegl1 libegl-mesa0 mesa-utils
    # libraries winit opens at run time for an X11 window
    libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0
    # a TrueType font for the text of charts (game/src/plot reads DejaVuSans.ttf; no fontconfig needed)
    fonts-dejavu-core
)
if [ "${1:-}" = "--mpi" ]; then
    # Open MPI to run and link against, and libclang for rsmpi's bindings
    packages+=(libopenmpi-dev openmpi-bin libclang-dev)
fi
if ! command -v cc >/dev/null 2>&1; then
    packages+=(pkg-config build-essential) # a C compiler and linker for cargo
fi

if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
    echo "setup: no apt/dpkg here (not Debian or Ubuntu); skipping system packages." >&2
    echo "setup: install the equivalents of these yourself: ${packages[*]}" >&2
else
    missing=()
    for package in "${packages[@]}"; do
        if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed'; then
            missing+=("$package")
        fi
    done

    if [ ${#missing[@]} -eq 0 ]; then
        echo "setup: system packages already installed."
    else
        if [ "$(id -u)" -eq 0 ]; then
            sudo=()
        elif command -v sudo >/dev/null 2>&1; then
            sudo=(sudo)
        else
            echo "setup: these packages are missing: ${missing[*]}" >&2
            echo "setup: installing them needs root, and sudo is not available; run this script as root." >&2
            exit 1
        fi
        started=$(date +%s)
        apt=("${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get)
        "${apt[@]}" update -q
        # what apt will do, counted from a dry run: new packages (ours and their
        # dependencies) and upgrades of installed ones that a dependency needs
        flags=(--no-install-recommends --no-upgrade)
        plan=$("${apt[@]}" install -s "${flags[@]}" "${missing[@]}" 2>/dev/null | grep '^Inst ' || true)
        new=$(grep -c '^Inst [^ ]* (' <<<"$plan" || true)
        upgrades=$(grep -c '^Inst [^ ]* \[' <<<"$plan" || true)
        echo "setup: ${#missing[@]} packages are missing (${missing[*]}); apt will install $new new packages" \
            "(with their dependencies) and upgrade $upgrades that they need newer"
        "${apt[@]}" install -y -q "${flags[@]}" "${missing[@]}"
        echo "setup: installed in $(($(date +%s) - started)) s."
    fi
fi

if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo not found." >&2
    if [ -x "$HOME/.cargo/bin/cargo" ]; then
        echo "setup: it is in ~/.cargo/bin but not on PATH: run '. \"\$HOME/.cargo/env\"' (or open a new shell) and try again." >&2
    else
        echo "setup: install Rust with rustup (https://rustup.rs):" >&2
        echo "    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh" >&2
        echo "then open a new shell and try again." >&2
    fi
    exit 1
fi
echo "setup: $(cargo --version)"

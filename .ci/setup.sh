#!/usr/bin/env bash
# Installs what the tests need on a fresh machine, with apt and pip (nothing cached by hand),
# the two side by side (both wait on the network):
#  - .venv with the pinned Python test dependencies (fmpy, pytest and pytest-xdist, numpy,
#    scipy, matplotlib, pandas, dask.distributed, mkdocs) and the build tools of the platforms
#    (maturin, cargo-zigbuild, ziglang, auditwheel): tests/requirements.txt;
#  - valgrind (tests/valgrind.sh); the win64 toolchain and its test bench: Debian's rustc-web,
#    cargo-web and rust-web-src (a Rust whose standard library builds for Windows),
#    mingw-w64 and wine64.
# The Python package's wheel is .ci/wheel.sh's (it needs the sources built, not only set up).
# (The plots' font is embedded in the binary: no system font is needed.)
set -euo pipefail
cd "$(dirname "$0")/.."

venv() {
    if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, pytest, xdist, numpy, scipy, matplotlib, pandas, distributed, ziglang, mkdocs" 2>/dev/null; then
        python3 -m venv .venv
        .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt
    fi
}

apt_packages() {
    local packages=(valgrind rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 g++-mingw-w64-x86-64 wine64)
    local missing=()
    for p in "${packages[@]}"; do
        dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        # A fresh machine's unattended upgrades hold apt's lock in its first minutes: wait for it
        # (up to 10 minutes) rather than fail with "Could not get lock".
        apt-get -o DPkg::Lock::Timeout=600 update -qq \
            && DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq "${missing[@]}" >/dev/null
    else
        echo "error: the tests need ${missing[*]} (Debian: apt-get install ${missing[*]})" >&2
        return 1
    fi
}

apt_packages &
apt_pid=$!
venv
wait "$apt_pid"

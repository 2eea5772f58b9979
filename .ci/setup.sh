#!/usr/bin/env bash
# Installs what the tests need on a fresh machine, with apt and pip (nothing cached by hand):
#  - .venv with the pinned Python test dependencies (fmpy, pytest, numpy, scipy, matplotlib,
#    pandas, dask.distributed) and the build tools of the platforms (maturin, cargo-zigbuild,
#    ziglang, auditwheel): tests/requirements.txt;
#  - the Python package as a manylinux2014 wheel (maturin --zig: glibc 2.17), installed into
#    .venv as a user installs it, with no Rust on the PATH; the Python tests run against it;
#  - valgrind (tests/valgrind.sh); the win64 toolchain and its test bench: Debian's rustc-web,
#    cargo-web and rust-web-src (a Rust whose standard library builds for Windows),
#    mingw-w64 and wine64.
# (The plots' font is embedded in the binary: no system font is needed.)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, pytest, numpy, scipy, matplotlib, pandas, distributed, ziglang, mkdocs" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi
packages=(valgrind rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 g++-mingw-w64-x86-64 wine64)
missing=()
for p in "${packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        # A fresh machine's unattended upgrades hold apt's lock in its first minutes: wait for it
        # (up to 10 minutes) rather than fail with "Could not get lock".
        apt-get -o DPkg::Lock::Timeout=600 update -qq \
            && DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq "${missing[@]}" >/dev/null
    else
        echo "error: the tests need ${missing[*]} (Debian: apt-get install ${missing[*]})" >&2
        exit 1
    fi
fi
# Always: the wheel is built from this checkout (its sources may have changed).
rm -f target/wheels/wormgear-*.whl
PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin build --quiet --release --zig --compatibility manylinux2014 \
    --manifest-path python/Cargo.toml --out target/wheels
env -i PATH="$PWD/.venv/bin" HOME="$HOME" .venv/bin/python -m pip install --quiet --disable-pip-version-check \
    --force-reinstall --no-deps target/wheels/wormgear-*.whl

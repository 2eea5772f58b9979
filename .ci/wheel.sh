#!/usr/bin/env bash
# The Python package as a manylinux2014 wheel (maturin --zig: glibc 2.17), built from this
# checkout and installed into .venv as a user installs it, with no Rust on the PATH; the
# Python tests run against it. Needs .venv (.ci/setup.sh). Its target directory is the
# linux64 platform build's (target/x86_64-unknown-linux-gnu), whose dependencies it shares.
set -euo pipefail
cd "$(dirname "$0")/.."
rm -f target/wheels/wormgear-*.whl
PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin build --quiet --release --zig --compatibility manylinux2014 \
    --manifest-path python/Cargo.toml --out target/wheels
env -i PATH="$PWD/.venv/bin" HOME="$HOME" .venv/bin/python -m pip install --quiet --disable-pip-version-check \
    --force-reinstall --no-deps target/wheels/wormgear-*.whl

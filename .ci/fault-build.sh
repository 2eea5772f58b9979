#!/usr/bin/env bash
# The fault-injection libraries for tests/python/test_state_table.py: the FMU binary and the C library built
# with `--features fault-injection` (FFI_FAULT_INJECT=<function> then panics inside that
# function's boundary) in the same target directory as every other build, so that no
# dependency is built twice, and copied to target/fault/release/; then the normal library
# is built again (its artifacts are cached) so that target/release holds the shipped one.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
cargo build --release -q -p wormgear-fmu -p wormgear-capi --lib --features fault-injection
mkdir -p "$target/fault/release"
cp "$target/release/libwormgear_fmu.so" "$target/release/libwormgear.so" "$target/fault/release/"
cargo build --release -q -p wormgear-fmu -p wormgear-capi --lib

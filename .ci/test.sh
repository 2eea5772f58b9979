#!/usr/bin/env bash
# The README's test command: formatting, lints, and every test.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --check
cargo clippy --all-targets -- -D warnings
cargo test --release

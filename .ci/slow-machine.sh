#!/usr/bin/env bash
# Runs every test that interrupts, resumes, streams, kills a worker or runs threads against
# each other on a machine half as fast as this one: one core (taskset -c 0) shared with a
# CPU hog on the same core. They wait for what they need (a streamed row, a finished column,
# a callback), never for a guessed time, so they must pass here as they do on an idle
# machine. Needs the release build and .venv (run .ci/test.sh once first).
set -euo pipefail
cd "$(dirname "$0")/.."
taskset -c 0 sh -c 'while :; do :; done' &
hog=$!
trap 'kill $hog 2>/dev/null' EXIT
status=0
taskset -c 0 cargo test --release -q -p wormgear-cli --test cli || status=1
taskset -c 0 .venv/bin/python -m pytest -q tests/python/test_package.py tests/python/test_dask.py tests/python/test_hardening.py || status=1
exit $status

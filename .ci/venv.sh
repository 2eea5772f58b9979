#!/usr/bin/env bash
# Creates .venv with the pinned Python test dependencies (fmpy, pytest, numpy, scipy).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, pytest, numpy, scipy" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi

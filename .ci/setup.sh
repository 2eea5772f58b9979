#!/usr/bin/env bash
# Installs what the tests need on a fresh machine:
#  - .venv with the pinned Python test dependencies (fmpy, pytest, numpy, scipy, matplotlib);
#  - valgrind, for tests/valgrind.sh.
# (The plots' font is embedded in the binary: no system font is needed.)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, pytest, numpy, scipy, matplotlib" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi
if ! command -v valgrind >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq && apt-get install -y -qq valgrind >/dev/null
    else
        echo "error: valgrind is needed by tests/valgrind.sh (Debian: apt-get install valgrind)" >&2
        exit 1
    fi
fi

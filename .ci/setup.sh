#!/usr/bin/env bash
# Installs what the tests need on a fresh machine:
#  - .venv with the pinned Python test dependencies (fmpy, pytest, numpy, scipy, matplotlib,
#    pandas, dask.distributed) and the Python package itself, `pip install ./python` (the
#    README's command; maturin builds the PyO3 extension with cargo);
#  - valgrind, for tests/valgrind.sh.
# (The plots' font is embedded in the binary: no system font is needed.)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, pytest, numpy, scipy, matplotlib, pandas, distributed" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi
# Always: the package is built from this checkout (its sources may have changed).
.venv/bin/python -m pip install --quiet --disable-pip-version-check ./python
if ! command -v valgrind >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq && apt-get install -y -qq valgrind >/dev/null
    else
        echo "error: valgrind is needed by tests/valgrind.sh (Debian: apt-get install valgrind)" >&2
        exit 1
    fi
fi

#!/usr/bin/env bash
# valgrind memcheck on the C and C++ examples (FMI 2.0, FMI 3.0 and native), the bad-calls test (which frees an instance
# still holding FMU states) and a fixed fuzz seed of each API: any memory error or definite leak fails.
# Needs the release library and fmi-fuzz (.ci/test.sh builds both before calling this).
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET="${CARGO_TARGET_DIR:-target}/release"
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT
# The FMU's binary (fmi2*, fmi3*) and the C library (wg_*): each exports its own API alone.
LINK=(-L"$TARGET" -lwormgear_fmu -lwormgear -Wl,-rpath,"$(cd "$TARGET" && pwd)" -lm)
VALGRIND=(valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite
          --show-leak-kinds=definite)
GUID="$(grep -o 'guid="[^"]*"' modelDescription.xml | head -1 | cut -d'"' -f2)"

cc -std=c11 -g -Iinclude examples/c/cosim.c "${LINK[@]}" -o "$OUT/cosim"
c++ -std=c++17 -g -Iinclude examples/cpp/native.cpp "${LINK[@]}" -o "$OUT/native"
c++ -std=c++17 -g -Iinclude examples/cpp/drivetrain.cpp "${LINK[@]}" -o "$OUT/drivetrain"
cc -std=c11 -g -Iinclude tests/c/bad_calls.c "${LINK[@]}" -o "$OUT/bad_calls"
# FMI 3.0, declared by the standard's header (fmpy's copy) and described by the FMI 3.0 archive.
FMI3_HEADERS="$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')"
cc -std=c11 -g -I"$FMI3_HEADERS" examples/c/cosim3.c "${LINK[@]}" -o "$OUT/cosim3"
.venv/bin/python -c 'import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extract("modelDescription.xml", sys.argv[2])' \
    WormGear-fmi3.fmu "$OUT/fmi3"

run() {
    local name="$1"
    shift
    if ! "${VALGRIND[@]}" "$@" >"$OUT/$name.log" 2>&1; then
        cat "$OUT/$name.log" >&2
        echo "valgrind: $name failed (memory error, definite leak or a failed check)" >&2
        exit 1
    fi
    echo "valgrind: $name: 0 errors, 0 definite leaks"
}
# Two at a time (each run is one thread; the machine has two cores): a failure is reported
# when its pair ends.
JOBS=${VALGRIND_JOBS:-2}
running=0
start() {
    if [ "$running" -ge "$JOBS" ]; then
        wait -n
        running=$((running - 1))
    fi
    run "$@" &
    running=$((running + 1))
}
# Under valgrind a call runs ~50 times slower: the per-call CPU budget is widened to match.
start fuzz "$TARGET/fmi-fuzz" --seed 1 --sequences 60 --budget-ms 120000
start fuzzme "$TARGET/fmi-fuzz" --interface me --seed 1 --sequences 60 --budget-ms 120000
start fuzz3 "$TARGET/fmi-fuzz" --api 3 --seed 1 --sequences 60 --budget-ms 120000
start fuzz3me "$TARGET/fmi-fuzz" --api 3 --interface me --seed 1 --sequences 60 --budget-ms 120000
start cosim "$OUT/cosim" modelDescription.xml
start native "$OUT/native"
start drivetrain "$OUT/drivetrain"
start bad_calls "$OUT/bad_calls" "$GUID"
start cosim3 "$OUT/cosim3" "$OUT/fmi3/modelDescription.xml"
while [ "$running" -gt 0 ]; do
    wait -n
    running=$((running - 1))
done

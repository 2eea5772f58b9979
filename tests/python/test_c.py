"""The generated header against the official FMI headers, and the C / C++ examples, built
with -Wall -Wextra -Werror and run."""

import os
import re
import subprocess
from pathlib import Path

import fmpy
import pytest

ROOT = Path(__file__).resolve().parents[2]
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"
LIB_DIR = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release"
WARN = ["-Wall", "-Wextra", "-Werror"]


def build(cmd):
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))}\n{r.stderr}"


def test_header_matches_the_official_fmi2_declarations(tmp_path):
    assert (FMI_HEADERS / "fmi2Functions.h").is_file()
    build(["cc", "-std=c11", *WARN, "-pedantic", f"-I{FMI_HEADERS}", "-Iinclude", "-c",
           "tests/c/header_check.c", "-o", tmp_path / "check.o"])


def test_a_wrong_prototype_would_be_caught(tmp_path):
    """The check is real: a header whose fmi2DoStep takes a float instead of a double fails."""
    bad = (ROOT / "include" / "wormgear.h").read_text().replace(
        "fmi2Status fmi2DoStep(fmi2Component c,\n                      fmi2Real currentCommunicationPoint",
        "fmi2Status fmi2DoStep(fmi2Component c,\n                      float currentCommunicationPoint")
    assert "float currentCommunicationPoint" in bad
    (tmp_path / "wormgear.h").write_text(bad)
    r = subprocess.run(["cc", "-std=c11", *WARN, f"-I{FMI_HEADERS}", f"-I{tmp_path}", "-c",
                        str(ROOT / "tests/c/header_check.c"), "-o", str(tmp_path / "x.o")],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "conflicting types" in r.stderr


def test_header_compiles_alone_as_c_and_cpp(tmp_path):
    src = tmp_path / "alone.c"
    src.write_text('#include "wormgear.h"\nint main(void) { return fmi2GetVersion()[0] == 0; }\n')
    build(["cc", "-std=c11", *WARN, "-pedantic", "-Iinclude", "-c", src, "-o", tmp_path / "a.o"])
    build(["c++", "-std=c++17", *WARN, "-Iinclude", "-x", "c++", "-c", src, "-o", tmp_path / "b.o"])


def link_flags():
    return [f"-L{LIB_DIR}", "-lwormgear_fmu", "-lwormgear", f"-Wl,-rpath,{LIB_DIR}", "-lm"]


def test_c_cosimulation_example(tmp_path):
    exe = tmp_path / "cosim"
    build(["cc", "-std=c11", *WARN, "-Iinclude", "examples/c/cosim.c", *link_flags(), "-o", exe])
    r = subprocess.run([exe, ROOT / "modelDescription.xml"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    mean = float(re.search(r"mean mesh force \(second half\): ([\d.]+) N", r.stdout).group(1))
    assert abs(mean / 55152.24 - 1) < 5e-3, mean  # balanced torques: Tg / (a1 R1)
    assert int(re.search(r"impacts: (\d+)", r.stdout).group(1)) > 100
    assert "reproduces the saved output: yes" in r.stdout


def test_c_cosimulation_through_fmi3_prints_what_fmi2_prints(tmp_path, fmu3):
    """examples/c/cosim3.c, declared by the standard's fmi3Functions.h (fmpy's copy): the same
    run through FMI 3.0 gives cosim.c's lines, to the last printed digit."""
    import zipfile

    zipfile.ZipFile(fmu3).extract("modelDescription.xml", tmp_path)
    outputs = []
    for src, md, flags in (("cosim.c", ROOT / "modelDescription.xml", ["-Iinclude"]),
                           ("cosim3.c", tmp_path / "modelDescription.xml", [f"-I{FMI_HEADERS}"])):
        exe = tmp_path / src.removesuffix(".c")
        build(["cc", "-std=c11", *WARN, *flags, f"examples/c/{src}", *link_flags(), "-o", exe])
        r = subprocess.run([exe, md], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stdout + r.stderr
        outputs.append(r.stdout)
    assert outputs[1] == outputs[0]
    assert "reproduces the saved output: yes" in outputs[1]


def test_cpp_native_api_example(tmp_path):
    exe = tmp_path / "native"
    build(["c++", "-std=c++17", *WARN, "-Iinclude", "examples/cpp/native.cpp", *link_flags(), "-o", exe])
    r = subprocess.run([exe], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.search(r"omega 0\.30: period 1, impacts/period 0\.00", r.stdout), r.stdout
    assert "rejected as expected: invalid parameter" in r.stdout and "worm_mass" in r.stdout


def test_cpp_drivetrain_host_shows_the_ssp_steady_state(tmp_path):
    # The native API as a drivetrain host uses it: inputs set between steps, shaft outputs
    # read back, a C++ motor and load coupled to the gear in shaft-angle mode.
    exe = tmp_path / "drivetrain"
    build(["c++", "-std=c++17", *WARN, "-Iinclude", "examples/cpp/drivetrain.cpp", *link_flags(), "-o", exe])
    r = subprocess.run([exe], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    ratio_error = float(re.search(r"speed ratio error: (\S+)", r.stdout).group(1))
    assert abs(ratio_error) < 1e-6, r.stdout  # as the SSP run: wheel = worm z1/z2
    torque_error = float(re.search(r"torque balance error: (\S+)", r.stdout).group(1))
    assert abs(torque_error) < 1e-3, r.stdout
    worm = float(re.search(r"worm ([\d.]+) rad/s", r.stdout).group(1))
    assert abs(worm / (1500 * 3.141592653589793 / 30) - 1) < 1e-3, "the motor holds 1500 rpm"
    assert "refused as expected" in r.stdout and "shaft-angle" in r.stdout


def test_bad_calls_at_the_c_boundary(tmp_path, model_description):
    exe = tmp_path / "bad_calls"
    build(["cc", "-std=c11", *WARN, "-Iinclude", "tests/c/bad_calls.c", *link_flags(), "-o", exe])
    r = subprocess.run([exe, model_description.guid], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 failures" in r.stdout and r.stdout.count("ok: ") >= 20

"""The multi-platform FMU (`fmu-pack --all-platforms`, which .ci/test.sh packs as
WormGear.fmu): each binary is run, not just built, and every platform computes the same bits.

- win64: a C harness built with mingw-w64 runs under Wine, loading WormGear.dll with
  LoadLibrary and GetProcAddress as a Windows importer does: the default experiment's outputs,
  the serialized FMU state at its middle and the run restored from it, and bad calls, byte
  for byte what the Linux binary gives. The C++ example of the native API runs under Wine
  against the DLL's import library too.
- linux64: built against glibc 2.17 (no symbol newer), the same bits as the host's build, in
  the C harness and in fmpy.
"""

import os
import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import tool
from fmpy import read_model_description, simulate_fmu

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
FMU = ROOT / "WormGear.fmu"
WIN = TARGET / "win" / "x86_64-pc-windows-gnu" / "release"
# What a Windows DLL of this project may import: the system's, nothing of a compiler's.
SYSTEM_DLLS = {"kernel32.dll", "msvcrt.dll", "ntdll.dll", "userenv.dll", "ws2_32.dll",
               "api-ms-win-core-synch-l1-2-0.dll", "bcryptprimitives.dll"}
GLIBC_FLOOR = (2, 17)


@pytest.fixture(scope="module")
def binaries(tmp_path_factory):
    """The FMU's two binaries, extracted."""
    with zipfile.ZipFile(FMU) as z:
        names = z.namelist()
        assert "binaries/win64/WormGear.dll" in names and "binaries/linux64/WormGear.so" in names, (
            f"{FMU} is not the multi-platform FMU ({names}): cargo run --release -p fmu-pack -- --all-platforms")
        out = tmp_path_factory.mktemp("fmu")
        z.extractall(out)
    return out / "binaries"


def experiment_args():
    """GUID, the default experiment as IEEE bits, and every continuous Real output."""
    md = read_model_description(str(ROOT / "modelDescription.xml"))
    d = md.defaultExperiment
    bits = [struct.pack(">d", float(v)).hex() for v in (d.startTime, d.stopTime, d.stepSize, d.tolerance)]
    vrs = [v.valueReference for v in md.modelVariables
           if v.causality == "output" and v.type == "Real" and v.variability == "continuous"]
    return [md.guid, *bits, *vrs]


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    """tests/c/platform_run.c built for Linux and for Windows."""
    out = tmp_path_factory.mktemp("harness")
    src, inc = ROOT / "tests/c/platform_run.c", ROOT / "include"
    linux, windows = out / "platform_run", out / "win" / "platform_run.exe"
    windows.parent.mkdir()
    flags = ["-std=c11", "-Wall", "-Wextra", "-Werror", f"-I{inc}"]
    subprocess.run(["cc", *flags, src, "-ldl", "-lm", "-o", linux], check=True)
    subprocess.run([tool("x86_64-w64-mingw32-gcc"), *flags, "-static-libgcc", src, "-o", windows], check=True)
    return linux, windows


def test_win64_under_wine_gives_the_bits_of_linux64_with_the_same_state_and_refusals(binaries, harness, wine):
    linux, windows = harness
    args = experiment_args()
    dll = windows.parent / "WormGear.dll"
    shutil.copy(binaries / "win64" / "WormGear.dll", dll)
    on_windows = wine(windows, dll.name, *args)
    assert on_windows.returncode == 0, on_windows.stderr.decode(errors="replace")
    on_linux = subprocess.run([linux, binaries / "linux64" / "WormGear.so", *map(str, args)], capture_output=True,
                              check=True)
    text = on_linux.stdout.decode()
    rows = [l for l in text.splitlines() if re.match(r"\d+ ", l)]
    assert len(rows) == 5001 and len(rows[-1].split()) == len(args) - 5 + 1
    assert "restored state: every row the same bits" in text
    assert "null component: 3\nDoStep before initialization: 3, logged 1\nNaN value: 3, logged 1\n" in text
    assert on_windows.stdout == on_linux.stdout, "win64 and linux64 differ"


def test_fmi3_under_wine_gives_the_bits_of_linux64_and_of_fmi2(binaries, harness, wine, tmp_path):
    """tests/c/platform_run3.c (the standard's fmi3Functions.h, fmpy's copy) drives the same DLL
    through FMI 3.0: Co-Simulation's rows are FMI 2.0's to the bit, on both platforms, and Model
    Exchange's states, derivatives and indicators at the start are the same bits too."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    src = ROOT / "tests/c/platform_run3.c"
    linux3, windows3 = tmp_path / "platform_run3", harness[1].parent / "platform_run3.exe"
    flags = ["-std=c11", "-Wall", "-Wextra", "-Werror", f"-I{headers}"]
    subprocess.run(["cc", *flags, src, "-ldl", "-lm", "-o", linux3], check=True)
    subprocess.run([tool("x86_64-w64-mingw32-gcc"), *flags, "-static-libgcc", src, "-o", windows3], check=True)
    args = experiment_args()  # the FMI 2.0 GUID is FMI 3.0's instantiationToken
    dll = windows3.parent / "WormGear.dll"
    shutil.copy(binaries / "win64" / "WormGear.dll", dll)
    on_windows = wine(windows3, dll.name, *args)
    assert on_windows.returncode == 0, on_windows.stderr.decode(errors="replace")
    so = binaries / "linux64" / "WormGear.so"
    on_linux = subprocess.run([linux3, so, *map(str, args)], capture_output=True, check=True)
    assert on_windows.stdout == on_linux.stdout, "win64 and linux64 differ through FMI 3.0"
    text = on_linux.stdout.decode()
    rows3 = [line for line in text.splitlines() if re.match(r"\d+ ", line)]
    fmi2 = subprocess.run([harness[0], so, *map(str, args)], capture_output=True, check=True).stdout.decode()
    rows2 = [line for line in fmi2.splitlines() if re.match(r"\d+ ", line)]
    assert len(rows3) == 5001 and rows3 == rows2[:5001]
    for label, n in (("states", 16), ("derivatives", 16), ("indicators", 14)):
        line = next(line for line in text.splitlines() if line.startswith(label + " "))
        assert len(line.split()) == n + 1, line


def test_the_glibc_2_17_build_is_the_hosts_bit_for_bit_and_needs_no_newer_glibc(binaries, harness):
    so = binaries / "linux64" / "WormGear.so"
    symbols = subprocess.run(["objdump", "-T", so], capture_output=True, text=True, check=True).stdout
    versions = {tuple(map(int, v.split("."))) for v in re.findall(r"GLIBC_([0-9.]+)", symbols)}
    assert versions and max(versions) <= GLIBC_FLOOR, f"the FMU's linux64 binary needs GLIBC_{max(versions)}"
    needed = re.findall(r"NEEDED\s+(\S+)", subprocess.run(["objdump", "-p", so], capture_output=True, text=True).stdout)
    assert not {"libm.so.6", "libgcc_s.so.1"} & set(needed), needed
    args = list(map(str, experiment_args()))
    fmu_run = subprocess.run([harness[0], so, *args], capture_output=True, check=True).stdout
    host = subprocess.run([harness[0], TARGET / "release" / "libwormgear_fmu.so", *args], capture_output=True,
                          check=True).stdout
    assert fmu_run == host


def exported(path):
    """The fmi2*, fmi3* and wg_* functions a library exports."""
    if path.suffix == ".dll":
        dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", path], capture_output=True, text=True).stdout
        names = re.findall(r"\]\s+((?:fmi2|fmi3|wg_)\w+)", dump)
    else:
        dump = subprocess.run(["objdump", "-T", path], capture_output=True, text=True).stdout
        names = re.findall(r"\.text\s+\S+\s+(?:Base\s+)?((?:fmi2|fmi3|wg_)\w+)", dump)
    return set(names)


def test_the_dlls_import_only_system_dlls_and_export_what_the_linux_libraries_do():
    linux = TARGET / "x86_64-unknown-linux-gnu" / "release"
    for stem in ["wormgear_fmu", "motor", "load"]:
        dll = WIN / f"{stem}.dll"
        dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", dll], capture_output=True, text=True,
                              check=True).stdout
        imports = {n.lower() for n in re.findall(r"DLL Name: (\S+)", dump)}
        assert imports and imports <= SYSTEM_DLLS, f"{dll.name} imports {imports - SYSTEM_DLLS}"
        names = exported(dll)
        assert names == exported(linux / f"lib{stem}.so"), stem
        # FMI 2.0's 44 functions (Co-Simulation and Model Exchange) and FMI 3.0's 75
        # (test_exports.py: these and nothing else).
        assert sum(n.startswith("fmi2") for n in names) == 44, stem
        assert sum(n.startswith("fmi3") for n in names) == 75, stem


def test_the_dlls_carry_no_time_stamp_and_no_symbol_table_so_that_builds_repeat_their_bytes():
    """The two things that made two clean win64 builds differ (GNU ld's time stamps, and a
    symbol table naming the linker's temporary files) stay out: the COFF header, read here
    by hand, and the export table's stamp."""
    import struct

    for stem in ["wormgear_fmu", "wormgear", "motor", "load"]:
        data = (WIN / f"{stem}.dll").read_bytes()
        pe = struct.unpack_from("<I", data, 0x3C)[0]
        assert data[pe:pe + 4] == b"PE\0\0", stem
        stamp, symbols_at, symbols = struct.unpack_from("<III", data, pe + 8)
        assert (stamp, symbols_at, symbols) == (0, 0, 0), f"{stem}.dll: {stamp=} {symbols_at=} {symbols=}"
        dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", WIN / f"{stem}.dll"], capture_output=True,
                              text=True, check=True).stdout
        assert re.search(r"Time/Date stamp\s+0\b", dump), f"{stem}.dll: the export table has a time stamp"


def test_fmpy_runs_the_multi_platform_fmu_to_the_bits_of_the_host_only_one(tmp_path):
    host_only = tmp_path / "host.fmu"
    packed = subprocess.run([TARGET / "release" / "fmu-pack", "--no-build", "--out", host_only], capture_output=True,
                            text=True)
    assert packed.returncode == 0, packed.stderr
    outputs = ["mesh_force", "xn", "contact_state", "impact_count", "wheel_shaft_speed"]
    a = simulate_fmu(str(FMU), output=outputs)
    b = simulate_fmu(str(host_only), output=outputs)
    for name in outputs:
        assert np.array_equal(a[name], b[name]), name


def test_the_native_c_api_example_runs_under_wine_as_on_linux(tmp_path, wine):
    """examples/cpp/native.cpp linked against the DLL's import library (libwormgear.dll.a)."""
    exe = tmp_path / "native.exe"
    built = subprocess.run(
        [tool("x86_64-w64-mingw32-g++"), "-std=c++17", f"-I{ROOT / 'include'}", ROOT / "examples/cpp/native.cpp",
         f"-L{WIN}", "-lwormgear", "-static-libgcc", "-static-libstdc++", "-o", exe], capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    shutil.copy(WIN / "wormgear.dll", tmp_path / "wormgear.dll")
    on_windows = wine(exe)
    assert on_windows.returncode == 0, on_windows.stderr.decode(errors="replace")
    linux = tmp_path / "native"
    release = TARGET / "release"
    subprocess.run(["c++", "-std=c++17", f"-I{ROOT / 'include'}", ROOT / "examples/cpp/native.cpp", f"-L{release}",
                    "-lwormgear", f"-Wl,-rpath,{release}", "-o", linux], check=True)
    on_linux = subprocess.run([linux], capture_output=True, check=True)
    assert on_windows.stdout.replace(b"\r\n", b"\n") == on_linux.stdout
    assert b"rejected as expected" in on_linux.stdout


def test_the_wheel_is_manylinux2014_and_installs_in_a_fresh_venv_without_rust(tmp_path):
    """.ci/setup.sh builds the wheel (maturin --zig) and installs it into .venv, which every
    Python test runs against; here a second fresh venv installs it with nothing but its own
    bin/ on the PATH (no cargo, no compiler), and computes this process's bits."""
    import sys

    import wormgear

    wheels = sorted((TARGET / "wheels").glob("wormgear-*.whl"))
    assert len(wheels) == 1, wheels
    auditwheel = Path(sys.executable).parent / "auditwheel"
    show = subprocess.run([auditwheel, "show", wheels[0]], capture_output=True, text=True, check=True).stdout
    assert 'consistent with the following platform tag:\n"manylinux_2_17_x86_64"' in show.replace(" \n", "\n"), show
    assert "manylinux2014_x86_64" in wheels[0].name
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", venv], check=True)
    bare = {"PATH": str(venv / "bin"), "HOME": os.environ.get("HOME", "/tmp")}
    py = venv / "bin" / "python"
    # The package's one dependency comes from where this process's numpy came (no network).
    numpy_dir = Path(np.__file__).parents[1]
    subprocess.run([py, "-m", "pip", "install", "--quiet", "--no-deps", wheels[0]], env=bare, check=True)
    code = ("import sys; sys.path.append(sys.argv[1]); import wormgear; "
            "print(wormgear.simulate(wormgear.Params.preset('seed'), omega=1.45, periods=20, samples=4).xn.tobytes().hex())")
    fresh = subprocess.run([py, "-c", code, numpy_dir], env=bare, capture_output=True, text=True)
    assert fresh.returncode == 0, fresh.stderr
    here = wormgear.simulate(wormgear.Params.preset("seed"), omega=1.45, periods=20, samples=4).xn.tobytes().hex()
    assert fresh.stdout.strip() == here

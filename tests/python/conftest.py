"""Shared fixtures: the packed FMU, the native library through ctypes, helpers."""

import ctypes
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _fmu_path() -> Path:
    return Path(os.environ.get("WORMGEAR_FMU", ROOT / "WormGear.fmu"))


@pytest.fixture(scope="session")
def fmu() -> str:
    path = _fmu_path()
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `cargo run --release -p fmu-pack` first")
    return str(path)


@pytest.fixture(scope="session")
def fmu3() -> str:
    """WormGear-fmi3.fmu, the FMI 3.0 archive fmu-pack writes beside WormGear.fmu."""
    path = Path(os.environ.get("WORMGEAR_FMU3", ROOT / "WormGear-fmi3.fmu"))
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `cargo run --release -p fmu-pack` first")
    return str(path)


@pytest.fixture(scope="session")
def model_description(fmu):
    from fmpy import read_model_description

    return read_model_description(fmu)


@pytest.fixture(scope="session")
def vr(model_description):
    """Value reference by variable name."""
    table = {v.name: v.valueReference for v in model_description.modelVariables}
    return lambda name: table[name]


def _struct_from_header(name: str) -> type:
    """A ctypes mirror of `typedef struct {...} name;` parsed from the generated header, so
    that the Python view cannot drift from the C declaration."""
    header = (ROOT / "include" / "wormgear.h").read_text()
    m = re.search(r"typedef struct \{([^{}]*)\}\s*" + name + ";", header)
    assert m, f"{name} not in the header"
    ctypes_of = {"double": ctypes.c_double, "int32_t": ctypes.c_int32, "uint32_t": ctypes.c_uint32,
                 "uint64_t": ctypes.c_uint64, "size_t": ctypes.c_size_t}
    # The header's C enums (`typedef enum {...} Name;`) are ints.
    for enum in re.findall(r"typedef enum \{[^{}]*\}\s*(\w+);", header):
        ctypes_of[enum] = ctypes.c_int
    fields = []
    for ty, field, n in re.findall(r"^\s*(\w+)\s+(\w+)(?:\[(\d+)\])?;", m.group(1), re.M):
        t = ctypes_of[ty]
        fields.append((field, t * int(n) if n else t))
    return type(name, (ctypes.Structure,), {"_fields_": fields})


class Native:
    """The native wg_* API of libwormgear.so."""

    def __init__(self, path: Path):
        self.lib = ctypes.CDLL(str(path))
        self.Params = _struct_from_header("WgParams")
        self.Options = _struct_from_header("WgSolverOptions")
        self.Outputs = _struct_from_header("WgOutputs")
        self.Summary = _struct_from_header("WgPointSummary")
        L = self.lib
        L.wg_params_default.argtypes = [ctypes.POINTER(self.Params)]
        L.wg_model_new.argtypes = [ctypes.POINTER(self.Params), ctypes.POINTER(self.Options),
                                   ctypes.POINTER(ctypes.c_void_p)]
        L.wg_model_step.argtypes = [ctypes.c_void_p, ctypes.c_double]
        L.wg_model_outputs.argtypes = [ctypes.c_void_p, ctypes.POINTER(self.Outputs)]
        L.wg_model_free.argtypes = [ctypes.c_void_p]
        L.wg_model_free.restype = None
        L.wg_last_error.restype = ctypes.c_char_p
        L.wg_bifurcation_point.argtypes = [ctypes.POINTER(self.Params), ctypes.c_double, ctypes.c_uint32,
                                           ctypes.c_uint32, ctypes.POINTER(ctypes.c_double),
                                           ctypes.POINTER(ctypes.c_double), ctypes.c_size_t,
                                           ctypes.POINTER(self.Summary)]

    def params(self, **changes):
        p = self.Params()
        assert self.lib.wg_params_default(ctypes.byref(p)) == 0
        for k, v in changes.items():
            setattr(p, k, v)
        return p

    def error(self) -> str:
        return self.lib.wg_last_error().decode()


@pytest.fixture(scope="session")
def native() -> Native:
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    path = target / "release" / "libwormgear.so"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `cargo build --release -p wormgear-capi` first")
    return Native(path)


@pytest.fixture(scope="session")
def binary(fmu, tmp_path_factory):
    """The packed FMU's binary, loaded for raw FMI calls (tests/python/fmi_raw.py)."""
    import zipfile

    from fmi_raw import Binary

    d = tmp_path_factory.mktemp("fmu")
    zipfile.ZipFile(fmu).extractall(d)
    return Binary(d / "binaries" / "linux64" / "WormGear.so", d / "modelDescription.xml")


@pytest.fixture(scope="session")
def fault_binary():
    """The FMU binary built with the `fault-injection` feature (.ci/test.sh builds it): with
    FFI_FAULT_INJECT=<fmi2 function> that function panics inside its boundary (the C
    library of the same build is beside it, `fault_native_path`)."""
    from fmi_raw import Binary

    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    path = target / "fault" / "release" / "libwormgear_fmu.so"
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} is missing: run `bash .ci/fault-build.sh` first")
    return Binary(path, ROOT / "modelDescription.xml")


_DEFAULT_LOGGER = []


def fault_native_path() -> Path:
    """The C library built with the `fault-injection` feature (.ci/fault-build.sh)."""
    return Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "fault" / "release" / "libwormgear.so"


@pytest.fixture(autouse=True)
def fmpy_default_logger():
    """After every test, points fmpy's default FMI 2.0 logger back at its own printer.

    fmpy formats variadic log messages through one process-wide native proxy: every
    `simulate_fmu(logger=...)` re-aims it at that call's logger, which is freed when the call
    returns, and the next FMU object on fmpy's default callbacks that logs anything crashes the
    process. Re-installing the proxy on the default callbacks (with a logger kept alive here)
    undoes that, so no test depends on which ran before it."""
    yield
    from ctypes import byref

    from fmpy import fmi2
    from fmpy.logging import addLoggerProxy

    if not _DEFAULT_LOGGER:
        _DEFAULT_LOGGER.append(fmi2.fmi2CallbackLoggerTYPE(fmi2.printLogMessage))
    fmi2.defaultCallbacks.logger = _DEFAULT_LOGGER[0]
    addLoggerProxy(byref(fmi2.defaultCallbacks))


def tool(name):
    """The path of a program the tests need."""
    path = shutil.which(name)
    assert path, f"{name} is needed (.ci/setup.sh installs it: apt-get install gcc-mingw-w64-x86-64 wine64)"
    return path


@pytest.fixture(scope="module")
def wine(tmp_path_factory):
    """Runs a Windows program under Wine in a prefix of its own, with the stand-in for
    ProcessPrng (Wine 8 lacks it; Windows 10 and later have it) beside the program."""
    prefix = tmp_path_factory.mktemp("wineprefix")
    wine_exe = tool("wine")
    cc = tool("x86_64-w64-mingw32-gcc")

    def run(exe, *args):
        prng = exe.parent / "bcryptprimitives.dll"
        if not prng.exists():
            subprocess.run([cc, "-shared", "-static-libgcc", "-o", prng, ROOT / "tests/c/process_prng.c", "-ladvapi32"],
                           check=True)
        env = {**os.environ, "WINEPREFIX": str(prefix), "WINEDEBUG": "-all", "WINEDLLOVERRIDES": "bcryptprimitives=n"}
        return subprocess.run([wine_exe, exe, *map(str, args)], cwd=exe.parent, env=env, capture_output=True,
                              timeout=600)

    return run



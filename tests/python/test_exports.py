"""Each binary exports its own API and nothing else, and runs its own model whatever the
process loaded before it (issue 29, defect 1).

On 543e885 every FMU binary (WormGear, Motor, Load) and the C library exported
`fmi_registered_fmu` beside the standard's functions, and each binary's fmi2Instantiate
called it through the dynamic linker: a process that had loaded another of them with global
binding made WormGear.so run that one's model ("GUID ... does not match this binary's
{...}"). Now the exports are defined by `fmi::register_fmu!` in the crate that builds each
binary, and nothing is looked up through the dynamic linker.

- The symbol tables: every defined dynamic symbol (ELF) or export (PE) of the host's
  builds, of the glibc 2.17 builds and of the win64 DLLs is a function the standard's
  headers declare (fmpy's fmi2FunctionTypes.h and fmi3FunctionTypes.h, 44 + 75 of them), or
  for the C library a wg_* function that include/wormgear.h declares; all of them, nothing
  else.
- The replay: tests/c/interpose.c preloads, with global binding, a stub exporting
  `fmi_registered_fmu` (it aborts if called), the other FMU binaries and the C library, then
  loads one FMU binary locally and instantiates it through FMI 2.0 and 3.0 with its own GUID:
  for each FMU, on Linux and on Windows (Wine).
- LD_DEBUG=bindings on that run: no symbol an FMU binary asks for is bound to another
  binary of this project, only to the system's libraries.
"""

import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from conftest import tool

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
HOST = TARGET / "release"
LINUX64 = TARGET / "x86_64-unknown-linux-gnu" / "release"
WIN = TARGET / "win" / "x86_64-pc-windows-gnu" / "release"
# The FMU binaries by crate library stem, and the FMU whose description gives the GUID.
FMUS = {"wormgear_fmu": ROOT / "WormGear.fmu", "motor": ROOT / "examples/drivetrain/Motor.fmu",
        "load": ROOT / "examples/drivetrain/Load.fmu"}
C_LIBRARY = "wormgear"


def fmpy_headers():
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def standard_functions():
    """The 44 + 75 functions of FMI 2.0 and FMI 3.0, as the standard's headers declare them."""
    names = set()
    for header in ("fmi2FunctionTypes.h", "fmi3FunctionTypes.h"):
        names |= set(re.findall(r"(fmi[23]\w+)TYPE\s*\(", (fmpy_headers() / header).read_text()))
    assert sum(n.startswith("fmi2") for n in names) == 44 and sum(n.startswith("fmi3") for n in names) == 75
    return names


def c_library_functions():
    """The wg_* functions include/wormgear.h declares."""
    names = set(re.findall(r"\b(wg_\w+)\(", (ROOT / "include/wormgear.h").read_text()))
    assert {"wg_model_new", "wg_model_step", "wg_last_error"} <= names
    return names


def exports(path):
    """Every symbol a shared library defines for others: ELF's defined dynamic symbols, or a
    DLL's export table."""
    if path.suffix == ".dll":
        dump = subprocess.run([tool("x86_64-w64-mingw32-objdump"), "-p", path], capture_output=True, text=True,
                              check=True).stdout
        table = dump.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
        return set(re.findall(r"\[\s*\d+\]\s+(\S+)", table))
    dump = subprocess.run(["nm", "-D", "--defined-only", path], capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in dump.splitlines() if line.strip()}


def library(directory, stem):
    return directory / (f"{stem}.dll" if directory == WIN else f"lib{stem}.so")


@pytest.mark.parametrize("directory", [HOST, LINUX64, WIN], ids=["host", "linux64-glibc2.17", "win64"])
def test_every_binary_exports_its_api_and_nothing_else(directory):
    fmi = standard_functions()
    for stem in FMUS:
        names = exports(library(directory, stem))
        assert names == fmi, f"{stem}: extra {sorted(names - fmi)}, missing {sorted(fmi - names)}"
    native = exports(library(directory, C_LIBRARY))
    wanted = c_library_functions()
    assert native == wanted, f"{C_LIBRARY}: extra {sorted(native - wanted)}, missing {sorted(wanted - native)}"


def guid(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml")).get("guid")


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    """tests/c/interpose.c and the stub, built for Linux and for Windows."""
    out = tmp_path_factory.mktemp("interpose")
    src, stub = ROOT / "tests/c/interpose.c", ROOT / "tests/c/registered_stub.c"
    flags = ["-std=c11", "-Wall", "-Wextra", "-Werror", f"-I{fmpy_headers()}"]
    win = out / "win"
    win.mkdir()
    subprocess.run(["cc", *flags, src, "-ldl", "-o", out / "interpose"], check=True)
    subprocess.run(["cc", "-shared", "-fPIC", stub, "-o", out / "libstub.so"], check=True)
    mingw = tool("x86_64-w64-mingw32-gcc")
    subprocess.run([mingw, *flags, "-static-libgcc", src, "-o", win / "interpose.exe"], check=True)
    subprocess.run([mingw, "-shared", "-static-libgcc", stub, "-o", win / "stub.dll"], check=True)
    return out


def replay(stem, directory, stub):
    """The harness's arguments for FMU `stem` in `directory`: the target, its GUID, a step,
    then the preloads (the stub, the other FMUs, the C library)."""
    others = [library(directory, s) for s in FMUS if s != stem] + [library(directory, C_LIBRARY)]
    step = "1e-5" if stem == "wormgear_fmu" else "1e-3"
    return [library(directory, stem), guid(FMUS[stem]), step, stub, *others]


@pytest.mark.parametrize("stem", list(FMUS))
def test_an_fmu_binary_runs_its_own_model_whatever_was_loaded_before_it_on_linux(harness, stem):
    for directory in (HOST, LINUX64):
        args = replay(stem, directory, harness / "libstub.so")
        r = subprocess.run([harness / "interpose", *args], capture_output=True, text=True, timeout=120,
                           env={**os.environ, "LD_DEBUG": "bindings"})
        assert r.returncode == 0 and r.stdout.endswith("ok\n"), f"{directory}: {r.stdout}\n{r.stderr[-3000:]}"
        # Every binding the FMU binary asked for went to the system's libraries.
        target = Path(args[0]).name
        ours = {Path(a).name for a in args[3:]} | {target}
        bound = re.findall(rf"binding file \S*{re.escape(target)} \[\d+\] to (\S+) \[\d+\]: \w+ symbol `([^']+)'",
                           r.stderr)
        assert bound, "LD_DEBUG=bindings printed the FMU binary's bindings"
        foreign = [(Path(to).name, sym) for to, sym in bound if Path(to).name in ours - {target}]
        assert not foreign, f"{target} bound to another binary of this project: {foreign}"
        # (The harness's own dlsym lookups show as the binary binding its fmi* functions to
        # itself; nothing may name the model's old registration symbol.)
        assert all(Path(to).name == target for to, sym in bound if sym.startswith(("fmi2", "fmi3"))), bound
        assert not any("registered" in sym for _, sym in bound), bound


@pytest.mark.parametrize("stem", list(FMUS))
def test_an_fmu_binary_runs_its_own_model_whatever_was_loaded_before_it_under_wine(harness, wine, stem):
    win = harness / "win"
    args = replay(stem, WIN, win / "stub.dll")
    # Windows finds a DLL's dependencies beside the program: copy each there.
    local = []
    for a in args:
        if isinstance(a, Path) and a.suffix == ".dll" and a.parent != win:
            shutil.copy(a, win / a.name)
            local.append(a.name)
        else:
            local.append(a.name if isinstance(a, Path) else a)
    r = wine(win / "interpose.exe", *local)
    out = r.stdout.decode(errors="replace").replace("\r\n", "\n")
    assert r.returncode == 0 and out.endswith("ok\n"), out + r.stderr.decode(errors="replace")[-3000:]

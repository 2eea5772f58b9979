"""fmu-pack: deterministic archive, documented layout, clear failures."""

import hashlib
import os
import subprocess
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RELEASE = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release"
LIB = RELEASE / "libwormgear_fmu.so"


def pack(*args):
    """The fmu-pack the workspace build made (.ci/test.sh builds it with everything else)."""
    return subprocess.run([str(RELEASE / "fmu-pack"), "--no-build", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_same_input_gives_the_same_bytes(tmp_path):
    a, b = tmp_path / "a.fmu", tmp_path / "b.fmu"
    for out in (a, b):
        r = pack("--out", str(out))
        assert r.returncode == 0, r.stderr
        fmi3 = out.with_name(out.stem + "-fmi3.fmu")
        assert r.stdout.split() == [str(out.resolve()), str(fmi3.resolve())], "prints the paths of both FMUs"
    for x, y in ((a, b), (tmp_path / "a-fmi3.fmu", tmp_path / "b-fmi3.fmu")):
        assert hashlib.sha256(x.read_bytes()).digest() == hashlib.sha256(y.read_bytes()).digest()


def test_layout_and_contents(tmp_path):
    out = tmp_path / "w.fmu"
    assert pack("--out", str(out)).returncode == 0
    with zipfile.ZipFile(out) as z:
        assert z.namelist() == ["binaries/linux64/WormGear.so", "modelDescription.xml", "documentation/index.html"]
        assert z.read("binaries/linux64/WormGear.so") == LIB.read_bytes()
        assert z.read("modelDescription.xml") == (ROOT / "modelDescription.xml").read_bytes()
        doc = z.read("documentation/index.html").decode()
        assert "<h2>The FMU (FMI 2.0 Co-Simulation and Model Exchange)</h2>" in doc and "<h2>Model Exchange (" in doc and "mesh_damping_ratio" in doc and "<table>" in doc
        assert {i.date_time for i in z.infolist()} == {(1980, 1, 1, 0, 0, 0)}
    # The FMI 3.0 archive: the same binary under FMI 3.0's platform name, the same documentation.
    with zipfile.ZipFile(tmp_path / "w-fmi3.fmu") as z, zipfile.ZipFile(out) as z2:
        assert z.namelist() == ["binaries/x86_64-linux/WormGear.so", "modelDescription.xml", "documentation/index.html"]
        assert z.read("binaries/x86_64-linux/WormGear.so") == LIB.read_bytes()
        assert b'fmiVersion="3.0"' in z.read("modelDescription.xml")
        assert z.read("documentation/index.html") == z2.read("documentation/index.html")


def test_missing_library_is_a_clear_error(tmp_path):
    r = pack("--lib", str(tmp_path / "nope.so"), "--out", str(tmp_path / "x.fmu"))
    assert r.returncode != 0
    assert "nope.so is missing" in r.stderr
    assert not (tmp_path / "x.fmu").exists()


def test_run_writes_the_default_experiment(tmp_path):
    r = pack("--out", str(tmp_path / "w.fmu"), "--run", "--results", str(tmp_path / "res"))
    assert r.returncode == 0, r.stderr
    csv = Path(r.stdout.strip().splitlines()[-1])
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("time,mesh_deflection,xn,")
    assert len(lines) == 1 + 5001
    assert lines[-1].startswith("0.05,")

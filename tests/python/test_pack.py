"""fmu-pack: deterministic archive, documented layout, clear failures."""

import hashlib
import os
import subprocess
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RELEASE = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release"
LIB = RELEASE / "libwormgear.so"


def pack(*args):
    """The fmu-pack the workspace build made (.ci/test.sh builds it with everything else)."""
    return subprocess.run([str(RELEASE / "fmu-pack"), "--no-build", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_same_input_gives_the_same_bytes(tmp_path):
    a, b = tmp_path / "a.fmu", tmp_path / "b.fmu"
    for out in (a, b):
        r = pack("--out", str(out))
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip() == str(out.resolve()), "prints the path of the FMU"
    assert hashlib.sha256(a.read_bytes()).digest() == hashlib.sha256(b.read_bytes()).digest()


def test_layout_and_contents(tmp_path):
    out = tmp_path / "w.fmu"
    assert pack("--out", str(out)).returncode == 0
    with zipfile.ZipFile(out) as z:
        assert z.namelist() == ["binaries/linux64/WormGear.so", "modelDescription.xml", "documentation/index.html"]
        assert z.read("binaries/linux64/WormGear.so") == LIB.read_bytes()
        assert z.read("modelDescription.xml") == (ROOT / "modelDescription.xml").read_bytes()
        doc = z.read("documentation/index.html").decode()
        assert "<h2>User guide</h2>" in doc and "mesh_damping_ratio" in doc and "<table>" in doc
        assert {i.date_time for i in z.infolist()} == {(1980, 1, 1, 0, 0, 0)}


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

"""The front door and the book say what the code does (issue 33).

- The README stays a front door: at most 300 lines, and every relative link it has (files,
  and headings in the book's chapters, by MkDocs's anchors) leads somewhere.
- Counts the text states are the code's: the FMI functions a binary exports (44 `fmi2*`, of
  which 34 act on a Co-Simulation instance and 10 are Model Exchange's; 75 `fmi3*`), the
  states and event indicators of Model Exchange. On 543e885 "34 `fmi2*` exports" stood in
  three files, where there were 44.
- The book builds with `mkdocs build --strict` in the lints stage of .ci/test.sh (every link
  and anchor inside it checked); the chapters an FMU user needs are the FMU's
  documentation/index.html (test_pack.py).
"""

import re
import unicodedata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
TEXTS = [README, *sorted((ROOT / "docs").glob("*.md"))]


def slug(heading):
    """A heading's anchor as MkDocs's toc extension makes it (Python-Markdown's slugify)."""
    s = unicodedata.normalize("NFKD", heading).encode("ascii", "ignore").decode()
    s = re.sub(r"[^\w\s-]", "", s).strip().lower()
    return re.sub(r"[-\s]+", "-", s)


def anchors(md):
    fence = False
    out = set()
    for line in md.read_text().splitlines():
        if line.startswith("```"):
            fence = not fence
        elif not fence and line.startswith("#"):
            out.add(slug(line.lstrip("#").strip()))
    return out


def test_the_readme_is_a_front_door_of_at_most_300_lines():
    n = len(README.read_text().splitlines())
    assert n <= 300, f"README.md has {n} lines"


def test_every_relative_link_of_the_readme_leads_somewhere():
    text = README.read_text()
    links = re.findall(r"\]\(([^)#\s]*)(#[^)\s]*)?\)", text)
    assert links, "the README links to the book"
    for target, anchor in links:
        if target.startswith(("http:", "https:")):
            continue
        path = ROOT / target
        assert path.exists(), f"README links to {target}, which does not exist"
        if anchor:
            assert anchor[1:] in anchors(path), f"README links to {target}{anchor}: no such heading"


def test_the_counts_the_text_states_are_the_codes():
    exports = (ROOT / "fmi/src/exports.rs").read_text()
    listed = re.findall(r"\$crate::__fmi_export! \{ \$fmu; [a-z ]*?(fmi[23]\w+)\(", exports)
    fmi2 = sum(n.startswith("fmi2") for n in listed)
    fmi3 = sum(n.startswith("fmi3") for n in listed)
    assert (fmi2, fmi3) == (44, 75)
    stated = {"fmi2": fmi2, "fmi3": fmi3}
    claims = 0
    for md in TEXTS:
        for m in re.finditer(r"\b(\d+) `?(fmi[23])\*?`? (?:functions|exports)", md.read_text()):
            claims += 1
            assert int(m.group(1)) == stated[m.group(2)], f"{md.name}: '{m.group(0)}', the code has {stated[m.group(2)]}"
        for m in re.finditer(r"\b(\d+) (?:functions )?(?:a|of a|on a) Co-Simulation instance has", md.read_text()):
            assert int(m.group(1)) == 34, f"{md.name}: '{m.group(0)}'"
    assert claims >= 2, "the book states the export counts somewhere"
    me = (ROOT / "docs/model-exchange.md").read_text()
    assert re.search(r"\*\*States\*\* \(16,", me) and re.search(r"\*\*Event indicators\*\* \(14;", me)

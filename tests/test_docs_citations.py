"""Every section of the evaluation law the code cites exists in docs/semantics.md."""
from __future__ import annotations

import glob
import os
import re
from pathlib import Path

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CITE = re.compile(r"\bsections? (\d+(?:\.\d+)?(?:(?:,| and| to| or|-) ?\d+(?:\.\d+)?)*)")
NUMBER = re.compile(r"\d+(?:\.\d+)?")


def law_sections():
    text = Path(os.path.join(ROOT, "docs", "semantics.md")).read_text(encoding="utf-8")
    return set(re.findall(r"^## (\d+)\. ", text, re.M)) | set(re.findall(r"^### (\d+\.\d+) ", text, re.M))


def citations():
    files = glob.glob(os.path.join(ROOT, "maxpath", "**", "*.py"), recursive=True)
    files += [os.path.join(ROOT, "tests", "scalar_reference.py")]
    for path in files:
        for lineno, line in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), 1):
            for m in CITE.finditer(line):
                for n in NUMBER.findall(m.group(1)):
                    yield os.path.relpath(path, ROOT), lineno, n


def test_every_cited_section_exists():
    sections = law_sections()
    assert {"1", "6", "6.5", "9", "10", "11"} <= sections
    found = list(citations())
    assert len(found) > 40  # the code does cite the law
    missing = [f"{p}:{ln}: section {n}" for p, ln, n in found if n not in sections]
    assert missing == []


def test_the_pattern_reads_lists_of_sections():
    got = [NUMBER.findall(m.group(1)) for m in CITE.finditer("sections 3, 5, 6 and 7; section 6.5")]
    assert got == [["3", "5", "6", "7"], ["6.5"]]


def test_the_complete_example_in_scene_format_md_bakes():
    """docs/scene-format.md's complete example is a scene, as written (no '...')."""
    import re

    import maxpath
    from maxpath.readers import loads_scene
    text = Path(os.path.join(ROOT, "docs", "scene-format.md")).read_text(encoding="utf-8")
    block = re.search(r"## A complete example.*?```json\n(.*?)```", text, re.S).group(1)
    ev = maxpath.evaluate(loads_scene(block.encode()))
    p = ev.objects["Box001"].positions
    assert p[0].tolist() == [0, 0, 0] and abs(p[25][0] - 1000) < 1e-9 and abs(p[50][1] - 1000) < 1e-9

"""The corpus of broken and hostile scenes: each gives exit 2, one line naming the file and what
was expected, no traceback, and no output file (run as real subprocesses)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HERE = os.path.dirname(__file__)
CORPUS = os.path.join(HERE, "bad_inputs")
EXPECTED = {k: v for k, v in json.loads(Path(os.path.join(CORPUS, "expected.json")).read_text()).items()
            if not k.startswith("_")}
EXE = [sys.executable, "-m", "maxpath.cli"]


def bake(scene, out, *extra):
    return subprocess.run(EXE + ["bake", str(scene), "-o", str(out), *extra],
                          capture_output=True, text=True, timeout=120, check=False)


@pytest.mark.parametrize("name", sorted(EXPECTED))
@pytest.mark.parametrize("ext", ["usda", "glb"])
def test_corpus(name, ext, tmp_path):
    src = tmp_path / name
    shutil.copy(os.path.join(CORPUS, name), src)
    out = tmp_path / "out" / f"scene.{ext}"
    out.parent.mkdir()
    p = bake(src, out)
    expected = EXPECTED[name]
    if expected is None:
        assert p.returncode == 0, p.stderr
        assert out.exists()
        return
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert "Traceback" not in p.stderr
    assert lines[0].startswith(f"maxpath: error: {src}: "), lines[0]
    assert expected in lines[0], lines[0]
    assert os.listdir(out.parent) == []  # no output, no temporary
    assert src.read_bytes() == Path(os.path.join(CORPUS, name)).read_bytes()


def test_external_entity_content_never_appears(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-1234")
    text = Path(os.path.join(CORPUS, "xml_external_entity.xml")).read_text()
    text = text.replace("SECRET_PATH", str(secret))
    src = tmp_path / "xxe.xml"
    src.write_text(text)
    for cmd in (["bake", str(src), "-o", str(tmp_path / "x.usda")], ["eval", str(src)],
                ["validate", str(src)], ["--debug", "eval", str(src)]):
        p = subprocess.run(EXE + cmd, capture_output=True, text=True, check=False)
        assert p.returncode != 0
        assert "TOP-SECRET" not in p.stdout + p.stderr
    assert sorted(os.listdir(tmp_path)) == ["secret.txt", "xxe.xml"]


def test_a_very_large_file_is_refused_before_reading(tmp_path):
    big = tmp_path / "big.json"
    with open(big, "wb") as fh:  # sparse: 600 MB that take no disk
        fh.truncate(600 * 1024 * 1024)
    p = bake(big, tmp_path / "x.usda")
    assert p.returncode == 2
    assert "file too large: 629145600 bytes (limit 536870912; raise it with --max-file-size)" in p.stderr
    small = tmp_path / "s.json"
    shutil.copy(os.path.join(HERE, "..", "samples", "quickstart.json"), small)
    p = bake(small, tmp_path / "x.usda", "--max-file-size", "100")
    assert p.returncode == 2 and "limit 100" in p.stderr


def test_limits_can_be_raised(tmp_path):
    src = os.path.join(CORPUS, "absurd_frame_count.json")
    p = bake(src, tmp_path / "x.usda", "--frames", "0:10")
    assert p.returncode == 0, p.stderr  # an explicit range is within the limit
    quick = os.path.join(HERE, "..", "samples", "quickstart.json")
    p = bake(quick, tmp_path / "y.usda", "--max-knots", "3")
    assert p.returncode == 2 and "too many knots: 4 (limit 3)" in p.stderr
    p = bake(quick, tmp_path / "y.usda", "--max-frames", "50")
    assert p.returncode == 2 and "101 samples per object is over the limit of 50" in p.stderr
    p = bake(quick, tmp_path / "y.usda", "--max-frames", "101")
    assert p.returncode == 0


def test_lenient_turns_unknown_fields_into_warnings(tmp_path):
    src = os.path.join(CORPUS, "unknown_field.json")
    p = bake(src, tmp_path / "x.usda", "--lenient")
    assert p.returncode == 0
    assert "warning" in p.stderr and "folow" in p.stderr

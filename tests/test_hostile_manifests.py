"""Self-test manifests of the wrong shape (issue 35, class 13): each field verify reads is
checked, as a scene's are, and a manifest that does not have it is one line naming the manifest,
the field (a JSON pointer) and what was expected; a scene's own source.selftest probes the same."""
from __future__ import annotations

import json
import os
import shutil

import pytest
from click.testing import CliRunner

from maxpath.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SELFTEST = os.path.join(ROOT, "samples", "selftest")


def cli(*args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    return r.exit_code, r.stdout, r.stderr


def folder(tmp_path, edit):
    dst = tmp_path / "st"
    shutil.copytree(SELFTEST, dst)
    manifest = json.loads((dst / "selftest.json").read_text())
    edit(manifest)
    (dst / "selftest.json").write_text(json.dumps(manifest))
    return dst


def case(k, **fields):
    def edit(m):
        m["cases"][k].update(fields)
    return edit


@pytest.mark.parametrize("edit, pointer, expected", [
    (case(0, probes=[1, 2]), "/cases/0/probes/0", "expected a string, got a number"),
    (case(1, probes="shape_copy"), "/cases/1/probes", "expected an array of strings, got a string"),
    (case(0, probes=[None]), "/cases/0/probes/0", "expected a string, got null"),
    (case(0, case=7), "/cases/0/case", "expected a string, got a number"),
    (case(0, file=["a.json"]), "/cases/0/file", "expected a string (the scene's file), got an array"),
    (case(0, refused_as_expected="yes"), "/cases/0/refused_as_expected", "expected true or false"),
    (case(0, scene_untouched=1), "/cases/0/scene_untouched", "expected true, false or null, got a number"),
    (lambda m: m["cases"].insert(1, 3), "/cases/1", "expected an object, got a number"),
    (lambda m: m.update(measured=[1]), "/measured", "expected an object, got an array"),
    (lambda m: m.update(application=3), "/application", "expected a string, got a number"),
])
def test_a_manifest_field_of_the_wrong_type_is_one_line(tmp_path, edit, pointer, expected):
    st = folder(tmp_path, edit)
    report = tmp_path / "r.md"
    code, _, err = cli("verify", st, "--report", report)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "internal error" not in err, err
    assert f"{st / 'selftest.json'}: {pointer}: {expected}" in lines[0], lines[0]
    assert not report.exists()


def test_a_scene_whose_own_probes_are_not_strings_is_that_scene_s_error(tmp_path):
    st = folder(tmp_path, lambda m: None)
    scene = st / "line_linear.json"
    d = json.loads(scene.read_text())
    d.setdefault("source", {})["selftest"] = {"case": "line_linear", "probes": [{"x": 1}]}
    scene.write_text(json.dumps(d))
    manifest = json.loads((st / "selftest.json").read_text())
    for c in manifest["cases"]:
        c.pop("probes", None)
    (st / "selftest.json").write_text(json.dumps(manifest))
    report = tmp_path / "r.md"
    code, out, err = cli("verify", st, "--report", report)
    assert "internal error" not in err and code in (1, 2), err
    assert "/source/selftest/probes/0: expected a string, got an object" in out + err + report.read_text()


def test_the_sample_manifest_still_verifies(tmp_path):
    code, out, err = cli("verify", SELFTEST, "--report", tmp_path / "r.md")
    assert code == 0, out + err

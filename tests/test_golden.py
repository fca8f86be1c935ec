"""Golden baselines: committed outputs of maxpath 0.1 for three samples, so that a refactor that
changes numbers is seen. Each folder of ``tests/golden`` holds ``scene.json`` and what maxpath
wrote for it: ``expected.eval.json`` (``eval --format json``) and ``expected.usda`` (``bake``).
``python tools/update_golden.py`` rewrites them, on purpose only (the diff is then reviewed).
"""
from __future__ import annotations

import glob
import json
import os
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from pxr import Usd, UsdGeom

from maxpath.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = sorted(glob.glob(os.path.join(ROOT, "tests", "golden", "*")))


@pytest.mark.parametrize("case", CASES, ids=os.path.basename)
def test_eval_json_matches_the_baseline(case):
    expected = json.loads(Path(os.path.join(case, "expected.eval.json")).read_text())
    r = CliRunner().invoke(main, ["eval", os.path.join(case, "scene.json"), "--format", "json"])
    assert r.exit_code == 0, r.output
    got = json.loads(r.stdout)
    assert got["fps"] == expected["fps"]
    assert list(got["objects"]) == list(expected["objects"])
    for name, e in expected["objects"].items():
        g = got["objects"][name]
        assert g["frames"] == e["frames"]
        em, gm = np.array(e["matrices"]), np.array(g["matrices"])
        np.testing.assert_allclose(gm, em, rtol=0, atol=1e-9 * (1.0 + np.abs(em).max()))


def _object_worlds(stage):
    """sourceName -> (times, world matrices) of every prim with time-sampled xform ops."""
    out = {}
    for prim in stage.Traverse():
        name = prim.GetCustomDataByKey("maxpath:sourceName")
        if not name or not prim.IsA(UsdGeom.Xformable) or prim.IsA(UsdGeom.Gprim):
            continue
        if prim.GetCustomDataByKey("maxpath:role") not in (None, "object"):
            continue
        times = np.arange(stage.GetStartTimeCode(), stage.GetEndTimeCode() + 0.5)
        mats = np.array([np.array(UsdGeom.XformCache(Usd.TimeCode(t)).GetLocalToWorldTransform(prim))
                         for t in times])
        out[name] = (times, mats)
    return out


@pytest.mark.parametrize("case", CASES, ids=os.path.basename)
def test_usda_matches_the_baseline(case, tmp_path):
    out = str(tmp_path / "got.usda")
    r = CliRunner().invoke(main, ["bake", os.path.join(case, "scene.json"), "-o", out, "-q"])
    assert r.exit_code == 0, r.output
    exp, got = Usd.Stage.Open(os.path.join(case, "expected.usda")), Usd.Stage.Open(out)
    for key in ("upAxis", "metersPerUnit", "timeCodesPerSecond", "framesPerSecond",
                "startTimeCode", "endTimeCode", "defaultPrim"):
        assert got.GetMetadata(key) == exp.GetMetadata(key), key
    ew, gw = _object_worlds(exp), _object_worlds(got)
    assert sorted(gw) == sorted(ew)
    for name, (times, em) in ew.items():
        np.testing.assert_array_equal(gw[name][0], times)
        np.testing.assert_allclose(gw[name][1], em, rtol=0, atol=1e-9 * (1.0 + np.abs(em).max()))
    # the guide curves: same control points
    for prim in exp.Traverse():
        if prim.IsA(UsdGeom.BasisCurves):
            other = got.GetPrimAtPath(prim.GetPath())
            assert other, prim.GetPath()
            np.testing.assert_allclose(np.array(UsdGeom.BasisCurves(other).GetPointsAttr().Get()),
                                       np.array(UsdGeom.BasisCurves(prim).GetPointsAttr().Get()),
                                       rtol=1e-6)

"""Valid but extreme rigs (issue 35, classes 1 and 6): every evaluated world transform leaves the
evaluator finite and within MAX_RESULT, or the command refuses naming the entity and the frame,
with no numpy warning shown; validate runs the evaluation's checks, so it says "valid" only
where the bake would write."""
from __future__ import annotations

import copy
import json
import os
import warnings

import pytest
from click.testing import CliRunner

from maxpath.cli import main
from maxpath.errors import MaxpathError
from maxpath.evaluation import check, evaluate
from maxpath.readers import load_scene, validate_file

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
with open(os.path.join(ROOT, "samples", "quickstart.json"), encoding="utf-8") as _fh:
    QUICK = json.load(_fh)


def cli(*args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    return r.exit_code, r.stdout, r.stderr


def write(tmp_path, d, name="s.json"):
    path = tmp_path / name
    path.write_text(json.dumps(d))
    return path


def chain(tmp_path, scale=1e10, n=40):
    """A long chain of computed nodes, each scaling its parent: 1e10^k passes float64 at k = 31."""
    d = copy.deepcopy(QUICK)
    d["maxpath"], d["time"]["end"] = 3, 3
    local = [[scale, 0, 0], [0, scale, 0], [0, 0, scale], [1, 2, 3]]
    d["nodes"] = [dict({"name": f"n{i}", "local_transform": local}, **({"parent": f"n{i - 1}"} if i else {}))
                  for i in range(n)]
    d["objects"][0]["parent"] = f"n{n - 1}"
    return write(tmp_path, d)


def weights(tmp_path):
    """Layers' weights, values and a parent's scale at the inputs' 1e15 that multiply past 1e30."""
    d = copy.deepcopy(QUICK)
    d["maxpath"], d["time"]["end"] = 3, 3
    o = d["objects"][0]
    del o["path_constraint"]
    x = {"type": "linear", "keys": [{"time": 0, "value": 1e15}, {"time": 3, "value": 1e15}]}
    o["position_list"] = {"layers": [{"position": {"type": "xyz", "x": x}, "weight": 1e15}] * 3}
    o["local_scale"] = [1e15, 1e15, 1e15]
    d["nodes"] = [{"name": "P", "local_transform": [[1e15, 0, 0], [0, 1e15, 0], [0, 0, 1e15], [0, 0, 0]]}]
    o["parent"] = "P"
    return write(tmp_path, d)


OVERFLOW = "its world transform overflows (a component beyond 1e30 or not finite"


@pytest.mark.parametrize("make, entity", [(chain, "n3"), (weights, "Box001")])
def test_an_overflowing_rig_is_refused_naming_the_entity_and_frame(tmp_path, make, entity):
    path = make(tmp_path)
    for cmd in (["bake", path, "-o", tmp_path / "o.usda"], ["bake", path, "-o", tmp_path / "o.glb"],
                ["eval", path], ["eval", path, "--format", "json"]):
        code, out, err = cli(*cmd)
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1, err
        assert f"{path}: {entity}: {OVERFLOW}" in lines[0] and lines[0].endswith("(frame 0)"), lines[0]
        assert "Warning" not in err and "nan" not in out.lower() and "inf" not in out.lower()
    assert not (tmp_path / "o.usda").exists() and not (tmp_path / "o.glb").exists()


def test_the_library_raises_and_numpy_never_warns(tmp_path):
    scene = load_scene(chain(tmp_path))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning would raise here
        with pytest.raises(MaxpathError, match="n3: its world transform overflows"):
            evaluate(scene)
        with pytest.raises(MaxpathError, match="n3: its world transform overflows"):
            check(scene)


def test_a_chain_within_the_bound_evaluates_as_before(tmp_path):
    scene = load_scene(chain(tmp_path, scale=2.0, n=40))  # 2^40: large, finite, within
    result = evaluate(scene)
    assert len(result.entities) == 41
    assert check(scene) == result.warnings


def mirrored_parent(tmp_path):
    """A computed node under a mirrored parent with an inheritance flag off: the law refuses it
    at every frame (semantics 12.3)."""
    d = copy.deepcopy(QUICK)
    d["maxpath"], d["time"]["end"] = 3, 5
    d["nodes"] = [{"name": "Mirror", "local_transform": [[-1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]]},
                  {"name": "Child", "parent": "Mirror", "local_transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1],
                                                                            [5, 0, 0]],
                   "inherit": {"rotate": [False, True, True]}}]
    return write(tmp_path, d)


@pytest.mark.parametrize("make, expected", [
    (mirrored_parent, "Child: its parent is sheared or mirrored at this frame"),
    (chain, f"n3: {OVERFLOW}"),
])
def test_validate_refuses_what_the_bake_refuses(tmp_path, make, expected):
    path = make(tmp_path)
    code, _, err = cli("bake", path, "-o", tmp_path / "o.usda")
    assert code == 2 and expected in err, err
    problems = validate_file(str(path))
    assert len(problems) == 1 and expected in str(problems[0]) and "(frame 0)" in str(problems[0])
    code, out, _ = cli("validate", path)
    assert code == 2 and expected in out
    code, out, _ = cli("validate", path, "--json")
    doc = json.loads(out)
    assert doc["valid"] is False and expected in doc["files"][0]["problems"][0]["message"]
    assert validate_file(str(path), evaluate=False) == []  # the reader alone finds nothing


def test_validate_still_says_valid_for_the_samples():
    for name in ("quickstart.json", "car_with_wheels.json", "bobbing_boat.json"):
        assert validate_file(os.path.join(ROOT, "samples", name)) == []


def test_validate_refuses_a_range_over_the_bake_s_limit_before_any_allocation(tmp_path):
    d = copy.deepcopy(QUICK)
    d["time"]["end"] = 1e12
    path = write(tmp_path, d)
    (problem,) = validate_file(str(path))
    assert "1000000000001 samples per object is over the limit of 10000000" in str(problem)
    code, out, _ = cli("validate", path)
    assert code == 2 and "over the limit" in out

"""Fuzzing the loader: mutated and corrupted scenes are either accepted or refused with the
project's own error, never another exception, never a hang; accepted ones evaluate to finite
numbers."""
from __future__ import annotations

import json
import os

import numpy as np
from hypothesis import HealthCheck, given, settings

import maxpath
from fuzzing import corrupted_bytes, mutated_trees
from maxpath.errors import MaxpathError, SceneError
from maxpath.readers import loads_scene

# 2 x 5000 cases in the suite (about 20 s); tools/fuzz.py runs many more
FAST = settings(max_examples=int(os.environ.get("MAXPATH_FUZZ_EXAMPLES", "5000")), deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _check(data: bytes, fmt="auto"):
    try:
        scene = loads_scene(data, fmt, file="fuzz")
    except SceneError as e:
        assert "\n" not in str(e)
        return
    frames = [scene.time.start, (scene.time.start + scene.time.end) / 2, scene.time.end]
    if scene.time.unit == "tick":
        frames = [f * scene.time.fps / 4800 for f in frames]
    try:
        ev = maxpath.evaluate(scene, frames=np.array(frames))
    except MaxpathError as e:  # a refusal of the law (a sheared parent with a flag off...): one line
        assert "\n" not in str(e)
        return
    for m in ev.objects.values():
        assert np.isfinite(m.positions).all() and np.isfinite(m.rotations).all()


@FAST
@given(mutated_trees())
def test_mutated_trees(tree):
    try:
        data = json.dumps(tree).encode()
    except (ValueError, OverflowError):
        return
    _check(data, "json")


@FAST
@given(corrupted_bytes())
def test_corrupted_bytes(data):
    _check(data)

"""Evaluation in a worker process beside USD authoring: the same file as evaluating in process,
errors from the worker surface as themselves, and a refused bake leaves nothing behind."""
from __future__ import annotations

import os

import pytest

import maxpath
from maxpath.errors import MaxpathError, SceneError
from maxpath.pipeline import bake
from maxpath.worker import available, made_in_worker

SAMPLES = os.path.join(os.path.dirname(__file__), "..", "samples")
needs_fork = pytest.mark.skipif(not available(), reason="the worker process needs fork (Linux)")


@needs_fork
@pytest.mark.parametrize("sample", ["vehicle_on_rig.json", "walkthrough_camera.json",
                                    "blend_two_paths.json", "aircraft_circuit.json"])
def test_a_bake_evaluated_in_a_worker_writes_the_same_file(tmp_path, sample):
    scene = maxpath.load_scene(os.path.join(SAMPLES, sample))
    a, b = tmp_path / "worker.usda", tmp_path / "here.usda"
    ra = bake(scene, str(a), worker=True)
    rb = bake(scene, str(b), worker=False)
    assert a.read_text().replace("worker.usda", "X") == b.read_text().replace("here.usda", "X")
    assert (ra.objects, ra.samples, ra.warnings) == (rb.objects, rb.samples, rb.warnings)


@needs_fork
def test_items_come_in_order_and_a_worker_error_is_raised_as_itself():
    def produce():
        yield from range(5)
        raise SceneError("expected a number", "/objects/3/percent", "shot.json")

    got = []
    with pytest.raises(SceneError, match=r"^shot.json: /objects/3/percent: expected a number$"):
        for item in made_in_worker(produce, ahead=2):
            got.append(item)
    assert got == [0, 1, 2, 3, 4]


@needs_fork
def test_an_exception_that_does_not_pickle_comes_back_as_its_text():
    class Local(Exception):  # a local class cannot be pickled
        pass

    def produce():
        yield 1
        raise Local("deep trouble")

    with pytest.raises(MaxpathError, match="Local: deep trouble"):
        list(made_in_worker(produce))


@needs_fork
def test_a_worker_that_dies_is_reported():
    def produce():
        yield 1
        os._exit(3)

    with pytest.raises(MaxpathError, match=r"stopped unexpectedly \(exit code 3\)"):
        list(made_in_worker(produce))


@needs_fork
def test_warnings_as_errors_with_a_worker_leaves_no_file(tmp_path):
    scene = maxpath.load_scene(os.path.join(SAMPLES, "vehicle_on_rig.json"))
    seen = []

    def refuse(warnings):
        seen.append(list(warnings))
        raise MaxpathError("refused")

    out = tmp_path / "out.usdc"
    with pytest.raises(MaxpathError, match="refused"):
        bake(scene, str(out), worker=True, check=refuse)
    assert seen and not out.exists() and os.listdir(tmp_path) == []


@needs_fork
@pytest.mark.parametrize("ext", ["usdc", "usdz"])
def test_binary_and_packaged_usd_with_options_are_the_same_through_the_worker(tmp_path, ext):
    from pxr import Usd
    from maxpath.options import BakeOptions, FrameOptions, ReduceOptions
    scene = maxpath.load_scene(os.path.join(SAMPLES, "walkthrough_camera.json"))
    options = BakeOptions(frames=FrameOptions(range=(10.0, 200.0, 2.0)), reduce=ReduceOptions(enabled=True))
    a, b = tmp_path / f"worker.{ext}", tmp_path / f"here.{ext}"
    bake(scene, str(a), options, worker=True)
    bake(scene, str(b), options, worker=False)
    stages = [Usd.Stage.Open(str(p)) for p in (a, b)]  # kept alive while their layers are read
    text = [s.Flatten().ExportToString() for s in stages]

    def strip(t):
        return "\n".join(line for line in t.splitlines() if "worker." not in line and "here." not in line)
    assert strip(text[0]) == strip(text[1])

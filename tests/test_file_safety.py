"""Never a partial file, never a lost one: injected writer failures, interrupted batches,
unwritable folders (output.md "Both")."""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import maxpath
from maxpath.errors import OutputError

ROOT = os.path.dirname(os.path.dirname(__file__))
QUICK = os.path.join(ROOT, "samples", "quickstart.json")
EXE = [sys.executable, "-m", "maxpath.cli"]


class Boom(RuntimeError):
    pass


@pytest.mark.broken_gltf  # the "previous bake" it keeps is not a glTF
@pytest.mark.parametrize("ext,target", [
    ("usda", "maxpath.formats.usd.write.build_layer"),
    ("usdc", "maxpath.formats.usd.write.build_layer"),
    ("usdz", "pxr.UsdUtils.CreateNewUsdzPackage"),
    ("glb", "maxpath.formats.gltf.container.glb_parts"),
    ("gltf", "maxpath.formats.gltf.write.build"),
])
def test_a_writer_failing_midway_leaves_the_old_file(ext, target, tmp_path, monkeypatch):
    scene = maxpath.load_scene(QUICK)
    out = tmp_path / f"scene.{ext}"
    out.write_bytes(b"the user's previous bake")
    import importlib
    module_name, attr = target.rsplit(".", 1)
    module = importlib.import_module(module_name)
    real = getattr(module, attr)

    def failing(*a, **k):
        if attr == "build_layer":
            real(*a, **k)  # author everything, then fail before the rename
        raise Boom("disk full")

    if ext == "usdz":
        import maxpath.formats.usd.package as usdz
        monkeypatch.setattr(usdz.UsdUtils, "CreateNewUsdzPackage", failing)
    else:
        monkeypatch.setattr(module, attr, failing)
    with pytest.raises(Boom):
        maxpath.bake(scene, str(out))
    assert out.read_bytes() == b"the user's previous bake"
    assert sorted(os.listdir(tmp_path)) == [out.name]


@pytest.mark.broken_gltf
def test_side_bin_and_gltf_are_replaced_together(tmp_path, monkeypatch):
    scene = maxpath.load_scene(QUICK)
    out = tmp_path / "s.gltf"
    (tmp_path / "s.bin").write_bytes(b"old bin")
    out.write_bytes(b"old gltf")
    import maxpath.formats.gltf.container as g
    real = g._write_file
    calls = []

    def second_fails(path, data, target):
        calls.append(target)
        if len(calls) == 2:
            raise OutputError(f"{target}: cannot write: injected")
        real(path, data, target)

    monkeypatch.setattr(g, "_write_file", second_fails)
    with pytest.raises(OutputError):
        maxpath.bake(scene, str(out), maxpath.BakeOptions(outputs=(maxpath.GltfOptions(embed=False),)))
    assert (tmp_path / "s.bin").read_bytes() == b"old bin" and out.read_bytes() == b"old gltf"
    assert sorted(os.listdir(tmp_path)) == ["s.bin", "s.gltf"]


@pytest.mark.parametrize("target", ["/proc/maxpath-test.usda", "/proc/maxpath-test.glb",
                                    "{file}/inside.usdc", "{missing}/x.glb"])
def test_unwritable_output_gives_one_line_and_exit_2(target, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    target = target.format(file=f, missing=tmp_path / "no" / "such")
    p = subprocess.run(EXE + ["bake", QUICK, "-o", target], capture_output=True, text=True, check=False)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"maxpath: error: {target}: ")
    assert "Traceback" not in p.stderr


def test_the_input_is_never_overwritten(tmp_path):
    src = tmp_path / "scene.usda"  # a scene file named like an output
    shutil.copy(QUICK, src)
    before = src.read_bytes()
    p = subprocess.run(EXE + ["bake", str(src), "-o", str(src)], capture_output=True, text=True, check=False)
    assert p.returncode == 2 and "refusing to overwrite the input scene" in p.stderr
    os.symlink(src, tmp_path / "link.usda")
    p = subprocess.run(EXE + ["bake", str(src), "-o", str(tmp_path / "link.usda")], capture_output=True,
                       text=True, check=False)
    assert p.returncode == 2 and "refusing to overwrite the input scene" in p.stderr
    assert src.read_bytes() == before


def _long_batch_over_old_outputs(tmp_path, end_frame):
    """8 long scenes, their outputs pre-filled with an older bake, and a batch over them
    started in a session of its own: (sources, outputs, the process)."""
    src, out = tmp_path / "src", tmp_path / "out"
    src.mkdir()
    out.mkdir()
    big = Path(os.path.join(ROOT, "samples", "aircraft_circuit.json")).read_text().replace(
        '"end": 480', f'"end": {end_frame}').replace('"time": 480', f'"time": {end_frame}')
    for i in range(8):
        (src / f"s{i:02d}.json").write_text(big)
        (out / f"s{i:02d}.usdc").write_bytes(b"an older bake")
    p = subprocess.Popen(INTERRUPTIBLE + ["batch", str(src), "-o", str(out), "--format", "usdc",
                                          "--jobs", "2"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    return src, out, p


# The child takes Ctrl-C as a terminal gives it. A suite run in the background (a CI job,
# ``cmd &``) inherits SIGINT ignored, and a process that starts with SIGINT ignored keeps it so
# (POSIX; Python too): the test would then be asking an ignored signal to stop a batch. The child
# restores Python's own handler first thing (no preexec_fn: the test process has threads).
INTERRUPTIBLE = [sys.executable, "-c",
                 "import signal; signal.signal(signal.SIGINT, signal.default_int_handler);"
                 " from maxpath.cli import main; main()"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_batch_interrupted_leaves_every_output_untouched_or_complete_and_recorded(tmp_path, sig):
    """Ctrl-C (or SIGTERM) in a batch over outputs that exist already: afterwards each output is
    either the old file, byte for byte, or a complete new one recorded in the batch's record;
    no temporary is left; the exit is 130; the next run converts exactly the others. Whatever
    the moment the signal lands (the test waits for one finished output and one begun)."""
    import json
    src, out, p = _long_batch_over_old_outputs(tmp_path, 60000)

    def finished():
        return [n for n in os.listdir(out) if n.endswith(".usdc") and not n.startswith(".")
                and (out / n).read_bytes() != b"an older bake"]
    deadline = time.time() + 120
    while time.time() < deadline and not finished() and p.poll() is None:
        time.sleep(0.02)
    os.killpg(p.pid, sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "Traceback" not in err, err
    assert "interrupted" in err
    names = sorted(os.listdir(out))
    assert not [n for n in names if n.startswith(".") and n != ".maxpath-batch.json"], names
    record = json.loads((out / ".maxpath-batch.json").read_text())
    from pxr import Usd
    recorded = 0
    for i in range(8):
        n = f"s{i:02d}.usdc"
        data = (out / n).read_bytes()
        if data == b"an older bake":
            assert n not in record, n  # untouched, and not claimed
            continue
        assert n in record, n  # complete and recorded
        recorded += 1
        stage = Usd.Stage.Open(str(out / n))
        assert stage.GetPrimAtPath("/World/Cessna_172"), n
    assert recorded >= 1
    r = subprocess.run(EXE + ["batch", str(src), "-o", str(out), "--format", "usdc", "--jobs", "2"],
                       capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 0, r.stderr
    assert f"{8 - recorded} converted, {recorded} skipped" in r.stderr, r.stderr


def test_batch_killed_outright_leaves_no_partial_file_and_the_next_run_converts_only_the_rest(tmp_path):
    """SIGKILL (no handler runs, no record is written): every output is the old file or a
    complete new one; the outputs that finished are in the record's journal, so the next run
    skips exactly them, and removes the temporaries the killed workers left."""
    import json
    src, out, p = _long_batch_over_old_outputs(tmp_path, 40000)
    journal = out / ".maxpath-batch.journal.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None and (
            not journal.exists() or journal.read_text().count("\n") < 2):
        time.sleep(0.01)
    os.killpg(p.pid, signal.SIGKILL)
    p.communicate(timeout=60)
    assert p.returncode == -signal.SIGKILL
    assert not (out / ".maxpath-batch.json").exists()  # no handler ran
    journaled = set()
    for line in journal.read_text().splitlines():
        with contextlib.suppress(ValueError):  # the line the kill cut short: converted again
            journaled |= set(json.loads(line))
    assert len(journaled) >= 2
    from pxr import Usd
    for i in range(8):
        n = f"s{i:02d}.usdc"
        data = (out / n).read_bytes()
        if n in journaled or data != b"an older bake":
            assert Usd.Stage.Open(str(out / n)).GetPrimAtPath("/World/Cessna_172"), n
    r = subprocess.run(EXE + ["batch", str(src), "-o", str(out), "--format", "usdc", "--jobs", "2"],
                       capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 0, r.stderr
    assert f"{8 - len(journaled)} converted, {len(journaled)} skipped" in r.stderr, r.stderr
    names = sorted(os.listdir(out))
    assert [n for n in names if n.startswith(".")] == [".maxpath-batch.json"], names
    assert set(json.loads((out / ".maxpath-batch.json").read_text())) == {f"s{i:02d}.usdc" for i in range(8)}

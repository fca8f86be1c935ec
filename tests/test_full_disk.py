"""A full disk: one line, exit 2, the old output untouched and no temporary left, for every
format, the asset modes and batch. Each case runs in a private mount namespace on a tmpfs too
small for the output (``unshare``); where the machine allows no such namespace the tests are
skipped, saying so."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from asset_builders import gltf_model, usd_asset

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
AIRCRAFT = os.path.join(ROOT, "samples", "aircraft_circuit.json")
QUICK = os.path.join(ROOT, "samples", "quickstart.json")
OLD = b"the user's previous output\n"


def _namespace_available() -> str:
    if not shutil.which("unshare"):
        return "no unshare(1) on this machine"
    p = subprocess.run(["unshare", "-rm", "sh", "-c", "mount -t tmpfs -o size=16k tmpfs /mnt 2>/dev/null"
                        " || mount -t tmpfs -o size=16k tmpfs /tmp"], capture_output=True, check=False)
    return "" if p.returncode == 0 else "user and mount namespaces are not allowed here (unshare -rm)"


WHY_NOT = _namespace_available()
pytestmark = pytest.mark.skipif(bool(WHY_NOT), reason=WHY_NOT)


def on_a_full_disk(tmp_path, size_kb, args, prefill=()):
    """Run maxpath with ``DISK`` in args replaced by a fresh tmpfs of ``size_kb`` (prefilled with
    ``prefill`` files holding OLD); return (exit code, stderr, {name: bytes} left on the disk)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    script = tmp_path / "run.py"
    script.write_text(
        "import json, os, subprocess, sys\n"
        f"disk = {str(disk)!r}\n"
        f"for name in {list(prefill)!r}:\n"
        "    os.makedirs(os.path.dirname(os.path.join(disk, name)), exist_ok=True)\n"
        f"    open(os.path.join(disk, name), 'wb').write({OLD!r})\n"
        f"args = [a.replace('DISK', disk) for a in {list(map(str, args))!r}]\n"
        "p = subprocess.run([sys.executable, '-m', 'maxpath.cli', *args], capture_output=True, text=True)\n"
        "left = {}\n"
        "for root, _, names in os.walk(disk):\n"
        "    for n in names:\n"
        "        path = os.path.join(root, n)\n"
        "        left[os.path.relpath(path, disk)] = open(path, 'rb').read().decode('latin-1')\n"
        "print(json.dumps({'rc': p.returncode, 'err': p.stderr, 'left': left}))\n")
    p = subprocess.run(["unshare", "-rm", "sh", "-c",
                        f"mount -t tmpfs -o size={size_kb}k tmpfs {disk} && {sys.executable} {script}"],
                       capture_output=True, text=True, timeout=300, check=False,
                       env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    return doc["rc"], doc["err"], {k: v.encode("latin-1") for k, v in doc["left"].items()}


def assert_one_line(rc, err, *fragments):
    assert rc == 2, (rc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("maxpath: error: "), err
    assert "No space left on device" in lines[0] and "internal error" not in lines[0]
    for f in fragments:
        assert f in lines[0], lines[0]


@pytest.mark.parametrize("ext", ["usda", "usdc", "usdz", "glb", "gltf"])
def test_a_bake_onto_a_full_disk(tmp_path, ext):
    rc, err, left = on_a_full_disk(tmp_path, 24, ["bake", AIRCRAFT, "-o", f"DISK/plane.{ext}",
                                                  "--substeps", "8"], prefill=[f"plane.{ext}"])
    assert_one_line(rc, err, f"plane.{ext}")
    assert left == {f"plane.{ext}": OLD}  # the old output as it was, no temporary, no side file


def test_an_over_layer_and_a_model_onto_a_full_disk(tmp_path):
    asset = usd_asset(str(tmp_path / "asset.usda"))
    rc, err, left = on_a_full_disk(tmp_path, 24, ["bake", QUICK, "--over", asset, "-o", "DISK/motion.usda",
                                                  "--substeps", "16"], prefill=["motion.usda"])
    assert_one_line(rc, err, "motion.usda")
    assert left == {"motion.usda": OLD}
    model = gltf_model(str(tmp_path / "model.glb"))
    (tmp_path / "disk").rmdir()
    rc, err, left = on_a_full_disk(tmp_path, 24, ["bake", QUICK, "--onto", model, "-o", "DISK/shot.glb",
                                                  "--substeps", "16"], prefill=["shot.glb"])
    assert_one_line(rc, err, "shot.glb")
    assert left == {"shot.glb": OLD}


def test_a_batch_onto_a_full_disk_leaves_only_complete_recorded_outputs(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    for i in range(4):
        shutil.copy(AIRCRAFT, src / f"shot{i}.json")
    rc, err, left = on_a_full_disk(tmp_path, 96, ["batch", src, "-o", "DISK/out", "--format", "usda",
                                                  "--jobs", "2"], prefill=["out/shot0.usda"])
    assert rc == 1, err  # the scenes that did not fit failed, each on its own line
    failed = [line for line in err.splitlines() if line.startswith("failed: ")]
    assert failed and all("No space left on device" in line for line in failed), err
    assert "internal error" not in err and "Traceback" not in err
    assert not [n for n in left if ".maxpath-" in n and n.endswith(".tmp.usda")], left
    record = json.loads(left.get("out/.maxpath-batch.json", b"{}"))
    # the record itself may not fit: then batch says so, and the next run converts those again
    unrecorded = "the batch record could not be written" in err
    for name, data in left.items():
        if name.endswith(".usda") and data != OLD:  # a complete output, recorded unless said
            assert data.startswith(b"#usda 1.0") and data.rstrip().endswith(b")") or b"}" in data[-4:]
            assert unrecorded or os.path.relpath(name, "out") in record, (name, sorted(record))
    if left.get("out/shot0.usda") == OLD:  # not converted: never recorded as if it were
        assert "shot0.usda" not in record

"""A scene's range is counted, never allocated: ``info`` on a scene of 10^15 frames answers in
bounded memory, its warnings from frames spread over the range (and says so)."""
from __future__ import annotations

import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICK = os.path.join(ROOT, "samples", "quickstart.json")
# the program under a 1.5 GB address-space limit: an allocation of the range would fail
LIMITED = [sys.executable, "-c", "import resource; resource.setrlimit(resource.RLIMIT_AS, "
           "(3 << 29, 3 << 29)); from maxpath.cli import main; main()"]


def test_info_counts_a_range_of_a_quadrillion_frames(tmp_path):
    with open(QUICK) as fh:
        tree = json.load(fh)
    tree["time"]["end"] = 1e15
    scene = tmp_path / "huge.json"
    scene.write_text(json.dumps(tree))
    r = subprocess.run(LIMITED + ["info", str(scene), "--json"], capture_output=True, text=True,
                       timeout=300, check=False)
    assert r.returncode == 0, r.stderr
    frames = json.loads(r.stdout)["frames"]
    assert frames["count"] == 10**15 + 1 and frames["evaluated"] == 100_000
    r = subprocess.run(LIMITED + ["info", str(scene)], capture_output=True, text=True, timeout=300,
                       check=False)
    assert r.returncode == 0, r.stderr
    assert "(1,000,000,000,000,001 frames)" in r.stdout
    assert "from 100,000 frames spread over the range's 1,000,000,000,000,001" in r.stdout


def test_info_of_an_ordinary_range_evaluates_every_frame():
    r = subprocess.run([sys.executable, "-m", "maxpath.cli", "info", QUICK, "--json"], capture_output=True,
                       text=True, timeout=300, check=False)
    frames = json.loads(r.stdout)["frames"]
    assert frames["count"] == frames["evaluated"] == 101

"""First use: the README's tour runs as written, `maxpath info` tells what a scene holds, and
the preview shows direction, start, end, frame ticks and the percent keys."""
from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from maxpath.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def tour_commands():
    text = Path(os.path.join(ROOT, "README.md")).read_text(encoding="utf-8")
    block = re.search(r"## A five-minute tour\n\n```sh\n(.*?)```", text, re.S).group(1)
    return [ln for ln in block.splitlines() if ln.strip() and not ln.startswith("#")]


def test_the_readme_tour_runs_as_written(tmp_path):
    shutil.copytree(os.path.join(ROOT, "samples"), tmp_path / "samples")
    commands = tour_commands()
    assert len(commands) >= 10 and all(c.startswith("maxpath ") for c in commands)
    for command in commands:
        args, out = shlex.split(command), None
        if ">" in args:  # a redirection of stdout
            at = args.index(">")
            args, out = args[:at], args[at + 1]
        p = subprocess.run([sys.executable, "-m", "maxpath.cli", *args[1:]], cwd=tmp_path,
                           capture_output=True, text=True, timeout=300, check=False)
        assert p.returncode == 0, f"{command}: {p.stderr}"
        if out:
            (tmp_path / out).write_text(p.stdout)


def test_the_readme_says_where_the_tests_install():
    text = Path(os.path.join(ROOT, "README.md")).read_text(encoding="utf-8")
    assert "python3 -m venv" in text and "installs into the active" in text


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_info_tells_what_a_scene_holds(tmp_path):
    r = run("info", os.path.join(ROOT, "samples", "vehicle_on_rig.json"))
    assert r.exit_code == 0, r.output
    for text in ("format 2", "30 fps", "frames 0..120 (121 frames)", "1 unit = 0.0254 m (inch)",
                 "Road: 1 spline", "Rig: animated (121 samples) transform, under SetOffset",
                 "Truck, under Rig", "follow, bank, constant_velocity", "warnings: none"):
        assert text in r.stdout, text
    tree = json.loads(Path(os.path.join(ROOT, "samples", "quickstart.json")).read_text())
    tree["objects"][0]["path_constraint"]["paths"][0]["weight"] = 0
    p = tmp_path / "w.json"
    p.write_text(json.dumps(tree))
    r = run("info", p)
    assert "warnings (1):" in r.stdout and "every path weight is 0" in r.stdout
    doc = json.loads(run("info", p, "--json").stdout)
    assert doc["objects"][0]["name"] == "Box001" and doc["warnings"] and doc["fps"] == 30


def test_preview_shows_direction_start_end_ticks_and_keys(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "p.svg"
    r = run("preview", os.path.join(ROOT, "samples", "aircraft_circuit.json"), "-o", out)
    assert r.exit_code == 0, r.output
    svg = out.read_text()
    for text in ("start (0)", "end (480)", "percent keys", "axes every 30 frames",
                 "Cessna_172: every 30 frames"):
        assert text in svg, text

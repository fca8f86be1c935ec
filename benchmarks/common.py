"""What the benchmark scripts share: running a command with one checkout's maxpath, timed.

A checkout is chosen with PYTHONPATH, and every command runs in a neutral working folder: Python
puts the working folder first on ``sys.path`` (for ``-c`` and ``-m``), so run from a project
root it would import that root's maxpath whatever PYTHONPATH says, and a baseline would time the
code it is compared with. :func:`environment` checks which maxpath a command will import.
Bytecode is cached as on a user's machine (``PYTHONDONTWRITEBYTECODE`` is dropped: otherwise each
process would compile the package again and every figure would carry that).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from typing import Optional, Sequence

HERE = os.path.dirname(os.path.abspath(__file__))
PROJECT = os.path.dirname(HERE)
NEUTRAL = tempfile.mkdtemp(prefix="maxpath-bench-")  # the working folder of every command
# the floor every bake is measured against: a process that loads and evaluates the scene
EVAL_ONLY = "import sys, maxpath; maxpath.evaluate(maxpath.load_scene(sys.argv[1]))"


def arguments(doc: str, objects: int, frames: int, repeat: int,
              baseline: bool = False) -> argparse.ArgumentParser:
    """The options every benchmark of one crowd takes (the scene's size, the repeats, and a
    baseline checkout where it compares two)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--objects", type=int, default=objects)
    ap.add_argument("--frames", type=int, default=frames)
    ap.add_argument("--repeat", type=int, default=repeat)
    if baseline:
        ap.add_argument("--baseline", metavar="DIR", help="another maxpath checkout to time beside this one")
    return ap


def scene_file(folder: str, name: str, tree: dict) -> str:
    """``tree`` written as ``folder/name`` (a JSON scene), its path."""
    path = os.path.join(folder, name)
    with open(path, "w") as fh:
        json.dump(tree, fh)
    return path


def environment(checkout: Optional[str] = None) -> dict:
    """The environment that makes a command import ``checkout``'s maxpath (default: this one),
    checked once by importing it there."""
    root = os.path.realpath(checkout or PROJECT)
    env = dict(os.environ, PYTHONPATH=root)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    found = subprocess.run([sys.executable, "-c", "import maxpath, os; print(os.path.realpath("
                            "os.path.dirname(os.path.dirname(maxpath.__file__))))"],
                           check=True, capture_output=True, text=True, env=env, cwd=NEUTRAL).stdout.strip()
    if found != root:
        raise SystemExit(f"a command would import maxpath from {found}, not {root}")
    return env


def wall(cmd: Sequence[str], env: dict) -> float:
    """Wall time of one run of ``cmd`` (its output discarded)."""
    t0 = time.perf_counter()
    subprocess.run(list(cmd), check=True, stdout=subprocess.DEVNULL, env=env, cwd=NEUTRAL)
    return time.perf_counter() - t0


def output(cmd: Sequence[str], env: dict) -> str:
    """What one run of ``cmd`` prints."""
    return subprocess.run(list(cmd), check=True, capture_output=True, text=True, env=env,
                          cwd=NEUTRAL).stdout


def interleaved(run, checkouts: Sequence[Optional[str]], repeat: int) -> list:
    """The best (least) of ``repeat`` calls of ``run(env)`` per checkout, their runs interleaved
    (this one, the baseline, this one...) so that a noisy machine slows both alike."""
    envs = [environment(c) for c in checkouts]
    best = [float("inf")] * len(envs)
    for _ in range(repeat):
        for k, env in enumerate(envs):
            best[k] = min(best[k], run(env))
    return best

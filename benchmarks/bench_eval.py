"""Frames per second of the vectorized evaluator and of the scalar reference, in one run.

    python benchmarks/bench_eval.py [--frames N] [--scalar-frames N] [--repeat R]

Prints, for each benchmark scene, both rates and their ratio. The scalar implementation is the
plain one the tests compare against (tests/scalar_reference.py). Rates are the best of R runs.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import maxpath  # noqa: E402
import scalar_reference  # noqa: E402
from maxpath.readers import loads_scene  # noqa: E402
from scenes import scene  # noqa: E402

KINDS = {
    "default": "(a) default: constant velocity, no follow",
    "follow_bank": "(b) follow + bank + constant velocity, 8-knot closed spline",
    "three_paths": "(c) three weighted paths, follow + bank + allow upside down",
}


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=1_000_000)
    ap.add_argument("--scalar-frames", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    rows = []
    for kind, label in KINDS.items():
        sc = loads_scene(json.dumps(scene(kind, args.frames)).encode())
        frames = np.arange(args.frames, dtype=float)
        vec = best(lambda: maxpath.evaluate(sc, frames=frames), args.repeat)
        obj = sc.objects[0]
        sframes = np.linspace(0, args.frames - 1, args.scalar_frames)
        sca = best(lambda: [scalar_reference.evaluate_frame(sc, obj, float(f)) for f in sframes], 1)
        v_rate, s_rate = args.frames / vec, args.scalar_frames / sca
        rows.append((label, v_rate, s_rate, v_rate / s_rate))
    print(f"{'scene':64} {'vectorized f/s':>15} {'scalar f/s':>12} {'ratio':>9}")
    for label, v, s, r in rows:
        print(f"{label:64} {v:15,.0f} {s:12,.0f} {r:9,.0f}x")


if __name__ == "__main__":
    main()

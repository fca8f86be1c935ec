"""Object-frames per second of ``maxpath.evaluate``, against the scalar reference and, with
``--baseline``, another checkout, in one run.

    python benchmarks/bench_eval.py [--objects 100] [--frames 10000] [--repeat 5]
                                    [--scalar-frames 100] [--workers N] [--baseline DIR]

Each scene's evaluation is timed in a fresh process per checkout (the best of R evaluations in
it, after one to warm up; the checkouts' processes interleaved, so that a noisy machine slows
both alike); the scalar implementation is the plain one the tests compare against
(tests/scalar_reference.py), timed here on frames spread over the first object.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from common import PROJECT, arguments, environment, output  # noqa: E402
from scenes import scene  # noqa: E402

KINDS = {
    "default": "(a) default: constant velocity, no follow",
    "follow_bank": "(b) follow + bank + constant velocity, 8-knot closed spline",
    "three_paths": "(c) three weighted paths, follow + bank + allow upside down",
}


def measure(kind: str, objects: int, frames: int, repeat: int, workers) -> float:
    """Seconds of the best of ``repeat`` evaluations of the scene (run in the worker process)."""
    import numpy as np

    import maxpath
    from maxpath.readers import loads_scene
    sc = loads_scene(json.dumps(scene(kind, frames, objects)).encode())
    at = np.arange(frames, dtype=float)
    maxpath.evaluate(sc, frames=at, workers=workers)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        maxpath.evaluate(sc, frames=at, workers=workers)
        best = min(best, time.perf_counter() - t0)
    return best


def scalar_rate(kind: str, frames: int, count: int) -> float:
    """Frames per second of the scalar reference on the scene's first object."""
    sys.path.insert(0, os.path.join(PROJECT, "tests"))
    import numpy as np

    import scalar_reference
    from maxpath.readers import loads_scene
    sc = loads_scene(json.dumps(scene(kind, frames, 1)).encode())
    obj = sc.objects[0]
    at = np.linspace(0, frames - 1, count)
    t0 = time.perf_counter()
    for f in at:
        scalar_reference.evaluate_frame(sc, obj, float(f))
    return count / (time.perf_counter() - t0)


def main(argv=None):
    ap = arguments(__doc__, 100, 10_000, 5, baseline=True)
    ap.add_argument("--scalar-frames", type=int, default=100)
    ap.add_argument("--workers", type=int, default=None, help="threads (default: evaluate()'s choice)")
    ap.add_argument("--worker", nargs=2, metavar=("KIND", "REPEAT"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(measure(args.worker[0], args.objects, args.frames, int(args.worker[1]), args.workers))
        return
    checkouts = [None] + ([args.baseline] if args.baseline else [])
    envs = [environment(c) for c in checkouts]
    work = args.objects * args.frames
    print(f"{args.objects} objects x {args.frames:,} frames = {work:,} object-frames per scene; "
          f"best of {args.repeat} in each of {args.repeat} processes per checkout")
    head = f"{'scene':62} {'object-frames/s':>16} {'x scalar':>9}"
    print(head + (f" {'baseline':>12} {'speedup':>8}" if args.baseline else ""))
    for kind, label in KINDS.items():
        cmd = [sys.executable, os.path.abspath(__file__), "--objects", str(args.objects), "--frames",
               str(args.frames), "--worker", kind, str(args.repeat)]
        if args.workers:
            cmd += ["--workers", str(args.workers)]
        best = [float("inf")] * len(envs)
        for _ in range(args.repeat):  # processes interleaved: this code, the baseline, ...
            for k, env in enumerate(envs):
                best[k] = min(best[k], float(output(cmd, env).split()[-1]))
        rates = [work / t for t in best]
        scalar = scalar_rate(kind, args.frames, args.scalar_frames)
        line = f"{label:62} {rates[0] / 1e6:14.3f} M {rates[0] / scalar:8,.0f}x"
        if args.baseline:
            line += f" {rates[1] / 1e6:10.3f} M {rates[0] / rates[1]:7.2f}x"
        print(line)
    print(f"(scalar reference: {args.scalar_frames} frames of one object per scene, in this process)")


if __name__ == "__main__":
    main()

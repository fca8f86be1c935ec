"""Whole-process wall time of `maxpath bake` to .usdc and .glb, beside evaluation alone.

    python benchmarks/bench_bake.py [--objects 100] [--frames 10000] [--repeat 3]

Each figure is the best of R runs of a fresh process, measured in the same run so that they
can be compared as ratios on a shared, noisy machine.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from scenes import scene  # noqa: E402

EVAL_ONLY = ("import sys, maxpath; maxpath.evaluate(maxpath.load_scene(sys.argv[1]))")


def wall(cmd, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=100)
    ap.add_argument("--frames", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    exe = [sys.executable, "-m", "maxpath.cli"]
    with tempfile.TemporaryDirectory() as d:
        src = os.path.join(d, "bench.json")
        with open(src, "w") as fh:
            json.dump(scene("follow_bank", args.frames, args.objects), fh)
        rows = [
            ("python -c pass (interpreter start)", wall([sys.executable, "-c", "pass"], args.repeat)),
            ("maxpath --help", wall(exe + ["--help"], args.repeat)),
            ("load + evaluate only", wall([sys.executable, "-c", EVAL_ONLY, src], args.repeat)),
            ("bake -> .usdc", wall(exe + ["bake", src, "-o", os.path.join(d, "b.usdc"), "-q"], args.repeat)),
            ("bake -> .glb", wall(exe + ["bake", src, "-o", os.path.join(d, "b.glb"), "-q"], args.repeat)),
        ]
    ev = rows[2][1]
    print(f"{args.objects} objects x {args.frames} frames, follow + bank (best of {args.repeat})")
    for label, t in rows:
        extra = f"   {t / ev:5.2f}x evaluation" if label.startswith("bake") else ""
        print(f"  {label:38} {t:7.3f} s{extra}")


if __name__ == "__main__":
    main()

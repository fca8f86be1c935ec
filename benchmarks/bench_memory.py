"""Peak memory and wall time of a long bake, whole processes: every format at 10^7 object-frames.

    python benchmarks/bench_memory.py [--objects 100] [--frames 100000] [--repeat 1]

The figure that matters is each bake's peak resident memory (ru_maxrss of its own process),
against the 2 GB bound, and beside it the same .usdc written as one layer (--clip-frames 0,
what every USD bake was before value clips) and evaluation alone (the floor: the samples
themselves must exist once). Wall times are printed as ratios to evaluation alone.
"""
from __future__ import annotations

import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from bench_crowd import process  # noqa: E402
from common import EVAL_ONLY, arguments, scene_file  # noqa: E402
from scenes import scene  # noqa: E402


def main(argv=None):
    ap = arguments(__doc__, 100, 100_000, 1)
    ap.add_argument("--single-layer", action="store_true",
                    help="also bake .usdc as one layer (--clip-frames 0): slow, about 4 GB")
    args = ap.parse_args(argv)
    exe = [sys.executable, "-m", "maxpath.cli"]
    with tempfile.TemporaryDirectory() as d:
        src = scene_file(d, "long.json", scene("follow_bank", args.frames, args.objects))
        rows = [("load + evaluate only (the floor)",
                 process([sys.executable, "-c", EVAL_ONLY, src], args.repeat))]
        for label, out, extra in [(".usdc (value clips, the default)", "a.usdc", []),
                                  (".usda (value clips, the default)", "a.usda", []),
                                  (".glb", "a.glb", [])] + (
                [(".usdc as one layer (--clip-frames 0)", "one.usdc", ["--clip-frames", "0"])]
                if args.single_layer else []):
            target = os.path.join(d, out)
            rows.append((label, process(exe + ["bake", src, "-o", target, "-q", *extra], args.repeat,
                                        target)))
    ev_time, ev_peak = rows[0][1]
    print(f"{args.objects} objects x {args.frames} frames = {args.objects * args.frames:,} object-frames, "
          f"follow + bank (best of {args.repeat})")
    for label, (t, peak) in rows:
        print(f"  {label:40} {t:8.2f} s = {t / ev_time:5.2f}x evaluation   peak {peak:7.0f} MB "
              f"= {peak / ev_peak:5.2f}x evaluation's{'   OVER 2 GB' if peak > 2048 else ''}")


if __name__ == "__main__":
    main()

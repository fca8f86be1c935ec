"""Cost per object-frame across splits of the same work, and the .usdc bake beside pxr's floor.

    python benchmarks/bench_crowd.py [--work 100000] [--repeat 3] [--usd-objects 100 --usd-frames 10000]

1. Evaluation only (load excluded), follow + bank + constant velocity, ``--work`` object-frames
   split as 1 x N, 100 x N/100, 1,000 x N/1,000 and 10,000 x N/10,000: object-frames per second
   and the ratio to the single long object (best of R, measured in one run).
2. Loading and baking (.usdc and .glb) the same splits, whole processes: seconds, and the
   per-object overhead (the extra time of 10,000 short objects over one long one, per object).
3. ``maxpath bake`` to .usdc beside the floor: a script that authors the same number of
   translate/orient time samples through Sdf in one change block and saves the crate file,
   nothing else. Two floors: the same arrays for every prim (which the crate file stores once:
   its save is 4x cheaper than any real bake's), and distinct arrays per prim (what a bake
   writes). Whole processes, best of R, with their peak memory (ru_maxrss).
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
sys.path.insert(0, os.path.dirname(HERE))

from scenes import scene  # noqa: E402

FLOOR = r"""
import sys, numpy as np
from itertools import repeat
from pxr import Sdf, Vt
objects, frames, out, distinct = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4] == "distinct"
layer = Sdf.Layer.CreateNew(out)
times = [float(f) for f in range(frames)]
rng = np.random.default_rng(0)
def arrays():
    q = rng.random((frames, 4)); q /= np.linalg.norm(q, axis=1, keepdims=True)
    return Vt.Vec3dArray.FromNumpy(rng.random((frames, 3))), Vt.QuatdArray.FromNumpy(q)
pos, quat = arrays()
with Sdf.ChangeBlock():
    world = Sdf.PrimSpec(layer.pseudoRoot, "World", Sdf.SpecifierDef, "Xform")
    for i in range(objects):
        prim = Sdf.PrimSpec(world, f"O{i}", Sdf.SpecifierDef, "Xform")
        if distinct and i:  # every prim its own samples, as in any real bake
            pos, quat = arrays()
        for name, vtype, values in (("xformOp:translate", Sdf.ValueTypeNames.Double3, pos),
                                    ("xformOp:orient", Sdf.ValueTypeNames.Quatd, quat)):
            a = Sdf.AttributeSpec(prim, name, vtype)
            for _ in map(layer.SetTimeSample, repeat(a.path), times, values):  # the fastest idiom
                pass
layer.Save()
"""


def evaluation_rate(objects: int, frames: int, repeat: int) -> float:
    import maxpath
    from maxpath.readers import loads_scene
    tree = scene("follow_bank", frames, objects)
    sc = loads_scene(json.dumps(tree).encode())
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        maxpath.evaluate(sc)
        best = min(best, time.perf_counter() - t0)
    return objects * frames / best


PEAK = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, "
        "stdout=subprocess.DEVNULL); print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")


def process(cmd, repeat, output=None):
    """(best wall time, peak memory in MB) of a command run in a fresh process; the peak is
    read by a wrapper process of its own, so that each command's figure is its own. ``output``
    (a file the command writes) is removed before each run: maxpath never overwrites."""
    best, peak = float("inf"), 0.0
    for _ in range(repeat):
        if output and os.path.exists(output):
            os.remove(output)
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", PEAK, *cmd], check=True, capture_output=True, text=True)
        best = min(best, time.perf_counter() - t0)
        peak = max(peak, int(out.stdout.split()[-1]) / 1024)
    return best, peak


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--usd-objects", type=int, default=100)
    ap.add_argument("--usd-frames", type=int, default=10_000)
    args = ap.parse_args(argv)
    splits = [(objects, max(args.work // objects, 1)) for objects in (1, 100, 1_000, 10_000)]
    print(f"1. evaluation, follow + bank + constant velocity, {args.work:,} object-frames "
          f"(best of {args.repeat})")
    print(f"   {'split':>24} {'object-frames/s':>16} {'vs 1 object':>12}")
    single = None
    for objects, frames in splits:
        rate = evaluation_rate(objects, frames, args.repeat)
        single = single or rate
        print(f"   {f'{objects:,} x {frames:,}':>24} {rate / 1e6:14.3f} M {single / rate:11.2f}x")
    with tempfile.TemporaryDirectory() as d:
        print(f"2. load and bake, whole processes (best of {args.repeat}; a process starts in "
              f"about the time of the first row's load)")
        print(f"   {'split':>24} {'load':>8} {'-> .usdc':>9} {'-> .glb':>9}   peak (.usdc)")
        rows = []
        for objects, frames in splits:
            src = os.path.join(d, f"s{objects}.json")
            with open(src, "w") as fh:
                json.dump(scene("follow_bank", frames, objects), fh)
            load, _ = process([sys.executable, "-c", "import sys, maxpath; maxpath.load_scene(sys.argv[1])",
                               src], args.repeat)
            outs = [os.path.join(d, f"s{objects}.{ext}") for ext in ("usdc", "glb")]
            usdc, mem = process([sys.executable, "-m", "maxpath.cli", "bake", src, "-q", "-o", outs[0]],
                                args.repeat, outs[0])
            glb, _ = process([sys.executable, "-m", "maxpath.cli", "bake", src, "-q", "-o", outs[1]],
                             args.repeat, outs[1])
            rows.append((objects, load, usdc, glb))
            size = f"{objects:,} x {frames:,}"
            print(f"   {size:>24} {load:7.2f}s {usdc:8.2f}s {glb:8.2f}s   {mem:5.0f} MB")
        (o1, l1, u1, g1), (on, ln, un, gn) = rows[0], rows[-1]
        per = lambda a, b: (b - a) / (on - o1) * 1e6  # noqa: E731
        print(f"   per-object overhead: load {per(l1, ln):.0f} us, bake .usdc {per(u1, un):.0f} us, "
              f"bake .glb {per(g1, gn):.0f} us")

        print(f"3. .usdc, {args.usd_objects} objects x {args.usd_frames:,} frames (whole processes, "
              f"best of {args.repeat})")
        src = os.path.join(d, "crowd.json")
        with open(src, "w") as fh:
            json.dump(scene("follow_bank", args.usd_frames, args.usd_objects), fh)
        floors = {}
        for kind in ("same", "distinct"):
            out = os.path.join(d, f"floor_{kind}.usdc")
            floors[kind] = process([sys.executable, "-c", FLOOR, str(args.usd_objects), str(args.usd_frames),
                                    out, kind], args.repeat, out)
        ev, ev_mem = process([sys.executable, "-c", "import sys, maxpath; "
                              "maxpath.evaluate(maxpath.load_scene(sys.argv[1]))", src], args.repeat)
        out = os.path.join(d, "b.usdc")
        bake, bake_mem = process([sys.executable, "-m", "maxpath.cli", "bake", src, "-q", "-o", out],
                                 args.repeat, out)
    same, same_mem = floors["same"]
    distinct, distinct_mem = floors["distinct"]
    print(f"   pxr floor, one array for every prim   {same:7.2f} s   peak {same_mem:7.0f} MB")
    print(f"   pxr floor, distinct arrays per prim   {distinct:7.2f} s   peak {distinct_mem:7.0f} MB")
    print(f"   maxpath load + evaluate only          {ev:7.2f} s   peak {ev_mem:7.0f} MB")
    print(f"   maxpath bake -> .usdc                 {bake:7.2f} s   peak {bake_mem:7.0f} MB")
    print(f"   bake / distinct floor {bake / distinct:.2f}x, bake / (distinct floor + evaluation) "
          f"{bake / (distinct + ev):.2f}x, bake / one-array floor {bake / same:.2f}x")


if __name__ == "__main__":
    main()

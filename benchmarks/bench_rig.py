"""The cost of the rig (scene format version 3) per entity-frame, beside the same crowd without it.

    python benchmarks/bench_rig.py [--objects 1000] [--frames 200] [--repeat 3]

The crowd: ``--objects`` path-constrained objects (follow + bank + constant velocity). The rig:
each object's path in a Position List with an animated offset layer, four children (wheels with
static local transforms) and one Target camera aiming at the first object. Evaluation only
(``maxpath.evaluate``, load excluded) and whole bakes to .glb, best of R, measured in one run:
seconds, entity-frames per second (objects and computed nodes alike), and the ratio of the
rig's cost per entity-frame to the plain crowd's.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))

import maxpath  # noqa: E402
from maxpath.readers import loads_scene  # noqa: E402
from common import arguments  # noqa: E402
from scenes import rig  # noqa: E402


def best(fn, repeat):
    t = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t = min(t, time.perf_counter() - t0)
    return t


def main(argv=None):
    args = arguments(__doc__, 1000, 200, 3).parse_args(argv)
    cases = {"plain crowd": rig(args.frames, args.objects, 0, False, False),
             "lists only": rig(args.frames, args.objects, 0, True, False),
             "children only": rig(args.frames, args.objects, 4, False, False),
             "the whole rig": rig(args.frames, args.objects, 4, True, True)}
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for label, tree in cases.items():
            scene = loads_scene(json.dumps(tree).encode())
            entities = len(scene.objects) + sum(n.computed for n in scene.nodes)
            work = entities * args.frames
            ev = best(lambda s=scene: maxpath.evaluate(s), args.repeat)
            out = os.path.join(d, "b.glb")
            bake = best(lambda s=scene, o=out: maxpath.bake(s, o), args.repeat)
            rows.append((label, entities, work, ev, bake))
    base_ev, base_bake = rows[0][3] / rows[0][2], rows[0][4] / rows[0][2]
    print(f"{args.objects} objects x {args.frames} frames (best of {args.repeat}); ratios are per "
          "entity-frame against the plain crowd")
    print(f"   {'case':16} {'entities':>9} {'evaluate':>9} {'entity-frames/s':>16} {'ratio':>6}"
          f" {'bake .glb':>10} {'ratio':>6}")
    for label, entities, work, ev, bake in rows:
        print(f"   {label:16} {entities:9d} {ev:8.3f}s {work / ev / 1e6:14.3f} M {ev / work / base_ev:6.2f}x"
              f" {bake:9.3f}s {bake / work / base_bake:6.2f}x")


if __name__ == "__main__":
    main()

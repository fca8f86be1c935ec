"""Loading a crowd whose constants are solved from anchors (format version 4) against the same
crowd with the constants given.

Each object of ``scene("follow_bank")`` gets Relative on with its own offset and a look-at with
Keep Initial Offset on; the version 4 file writes both as "anchor" with one anchor at frame 0
(the object's world there, printed to 9 significant digits as the exporter does). The figures
are the ratio of the two loads, best of ``--repeat``, and the solve's own share: the same
version 4 file with the constants given beside its anchors (read, not solved) against it.

    python benchmarks/bench_anchors.py --objects 10000
"""
from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import arguments  # noqa: E402
from benchmarks.scenes import scene  # noqa: E402


def trees(objects: int, frames: int):
    import maxpath
    from maxpath.readers import loads_scene
    given = scene("follow_bank", frames, objects)
    given["maxpath"] = 3
    given["nodes"] = [{"name": "Aim", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 500]]}]
    for i, o in enumerate(given["objects"]):
        a = 0.01 * i
        o["path_constraint"].update(relative=True, relative_offset=[math.cos(a), math.sin(a), 5.0])
        o["look_at"] = {"targets": [{"node": "Aim"}], "relative": True,
                        "relative_offset": [0.0, 0.0, math.sin(a / 2), math.cos(a / 2)]}
    ev = maxpath.evaluate(loads_scene(json.dumps(given).encode()), frames=[0])
    anchored = json.loads(json.dumps(given))
    anchored["maxpath"] = 4
    for o in anchored["objects"]:
        m = ev.objects[o["name"]].matrices[0]
        o["anchors"] = [{"time": 0, "transform": [[float(f"{x:.9g}") for x in row] for row in m]}]
        o["path_constraint"]["relative_offset"] = "anchor"
        o["look_at"]["relative_offset"] = "anchor"
    recorded = json.loads(json.dumps(anchored))  # the anchors read, the constants given: no solve
    for o, g in zip(recorded["objects"], given["objects"], strict=True):
        o["path_constraint"]["relative_offset"] = g["path_constraint"]["relative_offset"]
        o["look_at"]["relative_offset"] = g["look_at"]["relative_offset"]
    return given, recorded, anchored


def main():
    ap = arguments(__doc__, objects=10_000, frames=100, repeat=5)
    args = ap.parse_args()
    from maxpath.readers import load_scene
    given, recorded, anchored = trees(args.objects, args.frames)
    folder = tempfile.mkdtemp(prefix="maxpath-anchors-")
    paths = {}
    for label, tree in (("constants given", given), ("anchors unused", recorded), ("anchors", anchored)):
        paths[label] = os.path.join(folder, label.replace(" ", "_") + ".json")
        with open(paths[label], "w") as fh:
            json.dump(tree, fh)
    best = {label: math.inf for label in paths}
    for _ in range(args.repeat):  # interleaved: a busy machine slows both alike
        for label, path in paths.items():
            t0 = time.perf_counter()
            load_scene(path)
            best[label] = min(best[label], time.perf_counter() - t0)
    for label, t in best.items():
        print(f"{label:16} {args.objects} objects: load {t:.3f} s (best of {args.repeat})")
    print(f"ratio anchors / constants given: {best['anchors'] / best['constants given']:.2f}; "
          f"the solve alone (anchors / anchors unused): {best['anchors'] / best['anchors unused']:.2f}")


if __name__ == "__main__":
    main()

"""Text renderings of evaluations for ``maxpath eval`` (table, CSV, JSON)."""
from __future__ import annotations

import io
import json

import numpy as np

from .convert import rows_to_quaternions


def _num(x: float):
    """A frame or fps as an int when it is one (JSON prints 30, not 30.0)."""
    x = float(x)
    return int(x) if x.is_integer() else x


def format_evaluation(ev, fmt: str) -> str:
    if fmt == "json":
        out = {"fps": _num(ev.fps), "objects": {}}
        for name, m in ev.objects.items():
            out["objects"][name] = {"frames": [_num(f) for f in m.frames],
                                    "matrices": m.matrices.tolist()}
        return json.dumps(out) + "\n"
    buf = io.StringIO()
    if fmt == "csv":
        cols = ["object", "frame"] + [f"{r}{c}" for r in "XYZT" for c in "xyz"]
        buf.write(",".join(cols) + "\n")
        for name, m in ev.objects.items():
            mats = m.matrices.reshape(len(m.frames), 12)
            q = '"' + name.replace('"', '""') + '"'
            for f, row in zip(m.frames, mats):
                buf.write(",".join([q, repr(_num(f))] + [repr(float(v)) for v in row]) + "\n")
        return buf.getvalue()
    for name, m in ev.objects.items():
        buf.write(f"{name}\n")
        buf.write(f"{'frame':>10} {'x':>12} {'y':>12} {'z':>12}   {'qx':>9} {'qy':>9} {'qz':>9} {'qw':>9}\n")
        q = rows_to_quaternions(m.rotations)
        for f, p, qq in zip(m.frames, m.positions, q):
            buf.write(f"{_num(f)!s:>10} {p[0]:12.4f} {p[1]:12.4f} {p[2]:12.4f}   "
                      + " ".join(f"{v:9.6f}" for v in qq) + "\n")
    return buf.getvalue()


__all__ = ["format_evaluation", "np"]

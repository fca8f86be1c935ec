"""Scenes for the benchmarks, built in code so their sizes are easy to change."""
from __future__ import annotations

import math


def closed_spline(n_knots=8, radius=100.0, wobble=15.0, z=0.0):
    """A closed, wobbly 8-knot loop with smooth handles."""
    knots = []
    for i in range(n_knots):
        t = 2 * math.pi * i / n_knots
        r = radius + (wobble if i % 2 else -wobble)
        p = [r * math.cos(t), r * math.sin(t), z + 10 * math.sin(3 * t)]
        d = [-math.sin(t), math.cos(t), 0.0]
        h = r * 4 / 3 * math.tan(math.pi / (2 * n_knots))
        knots.append({"point": p, "in": [p[k] - h * d[k] for k in range(3)],
                      "out": [p[k] + h * d[k] for k in range(3)]})
    return {"closed": True, "knots": knots}


def scene(kind: str, frames: int, objects: int = 1):
    shapes = [{"name": "Loop", "splines": [closed_spline()]}]
    pc = {"paths": [{"shape": "Loop"}]}
    if kind == "default":
        pass
    elif kind == "follow_bank":
        pc.update(follow=True, bank=True)
    elif kind == "three_paths":
        shapes += [{"name": "Loop2", "splines": [closed_spline(6, 80, 5, 20)],
                    "transform": [[0, 1, 0], [-1, 0, 0], [0, 0, 1], [10, 0, 0]]},
                   {"name": "Loop3", "splines": [closed_spline(10, 120, 25, -10)]}]
        pc = {"paths": [{"shape": "Loop", "weight": 50},
                        {"shape": "Loop2", "weight": {"type": "linear", "keys": [
                            {"time": 0, "value": 0}, {"time": frames, "value": 100}]}},
                        {"shape": "Loop3", "weight": 25}],
              "follow": True, "bank": True, "allow_upside_down": True}
    else:
        raise ValueError(kind)
    return {"maxpath": 1, "time": {"fps": 30, "start": 0, "end": frames - 1}, "shapes": shapes,
            "objects": [{"name": f"Object{i:03d}", "path_constraint": dict(pc, percent={
                "type": "linear", "keys": [{"time": 0, "value": i}, {"time": frames - 1, "value": 100 + i}]})}
                for i in range(objects)]}

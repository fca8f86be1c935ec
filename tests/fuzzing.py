"""Mutations of valid scenes for fuzzing the loader (tests/test_fuzz.py, tools/fuzz.py)."""
from __future__ import annotations

import copy
import glob
import json
import os
from pathlib import Path

from hypothesis import strategies as st

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEEDS = [json.loads(Path(p).read_text()) for p in sorted(glob.glob(os.path.join(ROOT, "samples", "*.json")))
         if os.path.getsize(p) < 200_000]

ODD_VALUES = [None, True, False, 0, -1, 1e308, -1e308, 1e-320, 2 ** 63, "", "x", "nan", [], {},
              [0], [0, 0], [0, 0, 0, 0], [[0, 0, 0]] * 4, {"type": "linear"},
              {"type": "sampled", "start": 0, "step": 0, "values": []}, 1.5, -0.0, 100, 1e6]


def _paths(node, prefix=()):
    """Every (container path) in a JSON tree."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node[:6]):
            yield from _paths(v, prefix + (i,))


def _get(node, path):
    for p in path:
        node = node[p]
    return node


@st.composite
def mutated_trees(draw):
    tree = copy.deepcopy(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 4))):
        paths = list(_paths(tree))
        path = draw(st.sampled_from(paths))
        if not path:
            continue
        parent, key = _get(tree, path[:-1]), path[-1]
        op = draw(st.sampled_from(["delete", "retype", "perturb", "duplicate", "unknown", "empty"]))
        if op == "delete":
            del parent[key]
        elif op == "retype":
            parent[key] = copy.deepcopy(draw(st.sampled_from(ODD_VALUES)))
        elif op == "perturb":
            v = parent[key]
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                parent[key] = draw(st.one_of(st.floats(allow_nan=False, allow_infinity=False),
                                             st.sampled_from([0, -v, v * 1e9, v + 1e-9, v * -1])))
            elif isinstance(v, str):
                parent[key] = draw(st.sampled_from([v + "x", v.upper(), "", v * 2]))
        elif op == "duplicate":
            v = parent[key]
            if isinstance(v, list) and v:
                v.append(copy.deepcopy(v[draw(st.integers(0, len(v) - 1))]))
        elif op == "unknown" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["extra", "Follow", "keys2", "_x"]))] = 1
        elif op == "empty":
            v = parent[key]
            if isinstance(v, (list, dict)):
                parent[key] = type(v)()
    return tree


@st.composite
def corrupted_bytes(draw):
    data = bytearray(json.dumps(draw(st.sampled_from(SEEDS))).encode())
    op = draw(st.sampled_from(["truncate", "flip", "insert", "xml"]))
    if op == "truncate":
        return bytes(data[:draw(st.integers(0, len(data)))])
    if op == "flip":
        for _ in range(draw(st.integers(1, 8))):
            i = draw(st.integers(0, len(data) - 1))
            data[i] = draw(st.integers(0, 255))
        return bytes(data)
    if op == "insert":
        i = draw(st.integers(0, len(data)))
        return bytes(data[:i]) + draw(st.binary(min_size=1, max_size=16)) + bytes(data[i:])
    from xml_render import render
    text = render(draw(st.sampled_from(SEEDS))).encode()
    i = draw(st.integers(0, len(text)))
    return text[:i] if draw(st.booleans()) else text[:i] + draw(st.binary(max_size=8)) + text[i:]

"""Regenerate the scenes in samples/ (run from the repository root: python tools/make_samples.py).

The scenes are written the way the 3ds Max exporter writes them: absolute knot positions and
handles in object space, every Bezier key with its tangents, and booleans spelled out. The
`reference` block of exporter_output.json is maxpath's own evaluation rounded to float32, to show
the block's shape; it is not a 3ds Max measurement.
"""
from __future__ import annotations

import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "tests"))

K = 4.0 / 3.0 * (math.sqrt(2) - 1)


def smooth_loop(points, closed=True):
    """Knots through points with Catmull-Rom-like handles (a third of the neighbour chord)."""
    n = len(points)
    knots = []
    for i, p in enumerate(points):
        prev = points[(i - 1) % n] if closed or i > 0 else p
        nxt = points[(i + 1) % n] if closed or i < n - 1 else p
        d = [(nxt[k] - prev[k]) / 6.0 for k in range(3)]
        knots.append({"point": list(p), "in": [round(p[k] - d[k], 4) for k in range(3)],
                      "out": [round(p[k] + d[k], 4) for k in range(3)], "segment": "curve",
                      "type": "smooth"})
    return {"closed": closed, "knots": knots}


def bezier_key(t, v, slope_in, slope_out, kind="smooth"):
    return {"time": t, "value": v, "in_tangent": -slope_in, "out_tangent": slope_out,
            "in_tangent_type": kind, "out_tangent_type": kind,
            "in_tangent_length": 1 / 3, "out_tangent_length": 1 / 3}


def header(name, end, fps=30, exporter="1.0"):
    return {"maxpath": 1,
            "source": {"application": "3ds Max 2025", "file": f"{name}.max",
                       "exported": "2026-12-01T10:00:00Z", "exporter": f"maxpath_export.ms {exporter}"},
            "units": {"meters_per_unit": 0.0254}, "time": {"fps": fps, "start": 0, "end": end}}


def aircraft():
    pts = []
    for i in range(8):
        t = 2 * math.pi * i / 8
        rx, ry = 2400, 1300
        pts.append((round(rx * math.cos(t), 2), round(ry * math.sin(t), 2),
                    round(600 + 120 * math.sin(2 * t), 2)))
    s = header("aircraft_circuit", 480)
    s["shapes"] = [{"name": "Circuit", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]],
                    "splines": [smooth_loop(pts)]}]
    s["objects"] = [{"name": "Cessna_172", "path_constraint": {
        "paths": [{"shape": "Circuit", "weight": 50}],
        "percent": {"type": "linear", "keys": [{"time": 0, "value": 0}, {"time": 480, "value": 100}],
                    "ort_after": "cycle"},
        "follow": True, "bank": True, "bank_amount": 0.8, "smoothness": 0.6,
        "constant_velocity": True, "loop": True, "axis": "y", "flip": False}}]
    return s


def coaster():
    r = 800.0
    h = r * K
    # run-in along +X, a vertical loop in the XZ plane, run-out
    knots = [
        {"point": [-3000, 0, 0], "in": [-3400, 0, 0], "out": [-2000, 0, 0], "segment": "line"},
        {"point": [0, 0, 0], "in": [-h, 0, 0], "out": [h, 0, 0]},
        {"point": [r, 0, r], "in": [r, 0, r - h], "out": [r, 0, r + h]},
        {"point": [0, 0, 2 * r], "in": [h, 0, 2 * r], "out": [-h, 0, 2 * r]},
        {"point": [-r, 0, r], "in": [-r, 0, r + h], "out": [-r, 0, r - h]},
        {"point": [0, 60, 0], "in": [-h, 60, 0], "out": [h, 60, 0], "segment": "line"},
        {"point": [3000, 60, 0], "in": [2000, 60, 0], "out": [3400, 60, 0]},
    ]
    s = header("roller_coaster_loop", 300)
    s["shapes"] = [{"name": "Track", "splines": [{"closed": False, "knots": knots}]}]
    s["objects"] = [{"name": "Car01", "local_scale": [1, 1, 1], "path_constraint": {
        "paths": [{"shape": "Track"}],
        "percent": {"type": "bezier", "keys": [bezier_key(0, 0, 0.2, 0.2), bezier_key(300, 100, 0.45, 0.45)]},
        "follow": True, "allow_upside_down": True, "constant_velocity": True, "loop": False}}]
    return s


def dolly():
    pts = [(-600, -900, 160), (-200, -700, 165), (250, -720, 170), (600, -400, 175)]
    s = header("camera_dolly", 200, fps=24)
    s["shapes"] = [{"name": "DollyTrack", "splines": [smooth_loop(pts, closed=False)]}]
    s["objects"] = [{"name": "Camera001", "path_constraint": {
        "paths": [{"shape": "DollyTrack", "weight": 100}],
        "percent": {"type": "tcb", "keys": [
            {"time": 0, "value": 0, "tension": 25, "continuity": 25, "bias": 25,
             "ease_to": 0, "ease_from": 50},
            {"time": 120, "value": 70, "tension": 30, "continuity": 25, "bias": 25,
             "ease_to": 10, "ease_from": 10},
            {"time": 200, "value": 100, "tension": 25, "continuity": 25, "bias": 25,
             "ease_to": 50, "ease_from": 0}]},
        "follow": True, "axis": "z", "flip": True, "constant_velocity": True, "loop": False},
        "local_rotation": [0.0, 0.0, 0.0, 1.0]}]
    return s


def blend():
    a = smooth_loop([(0, 0, 0), (500, 300, 0), (1000, 0, 50), (1500, 300, 100)], closed=False)
    b = smooth_loop([(0, 800, 200), (500, 600, 250), (1000, 900, 250), (1500, 700, 200)], closed=False)
    s = header("blend_two_paths", 150)
    s["shapes"] = [{"name": "Road", "splines": [a]},
                   {"name": "Bridge", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 40]],
                    "splines": [b]}]
    s["objects"] = [{"name": "Drone", "path_constraint": {
        "paths": [
            {"shape": "Road", "weight": {"type": "bezier", "keys": [
                bezier_key(0, 100, 0, 0, "flat"), bezier_key(60, 100, 0, 0, "flat"),
                bezier_key(110, 0, 0, 0, "flat")]}},
            {"shape": "Bridge", "weight": {"type": "bezier", "keys": [
                bezier_key(0, 0, 0, 0, "flat"), bezier_key(60, 0, 0, 0, "flat"),
                bezier_key(110, 100, 0, 0, "flat")]}}],
        "follow": True, "bank": True, "bank_amount": 0.3, "smoothness": 1.0}}]
    return s


def relative():
    s = header("relative_offset", 120)
    s["shapes"] = [{"name": "Rail", "splines": [smooth_loop(
        [(0, 0, 0), (400, 150, 0), (800, 0, 0), (1200, 150, 0)], closed=False)]}]
    s["objects"] = [{"name": "Wagon_Left", "path_constraint": {
        "paths": [{"shape": "Rail"}], "follow": True, "relative": True,
        "relative_offset": [0, 60, 25]}},
        {"name": "Wagon_Right", "path_constraint": {
            "paths": [{"shape": "Rail"}], "follow": True, "relative": True,
            "relative_offset": [0, -60, 25]}}]
    return s


def patrol():
    pts = [(0, 0, 0), (1200, 0, 0), (1200, 800, 0), (300, 800, 0), (300, 400, 0)]
    knots = [{"point": list(p), "in": list(p), "out": list(p), "segment": "line", "type": "corner"}
             for p in pts]
    s = header("patrol_line_segments", 400)
    s["shapes"] = [{"name": "PatrolRoute", "splines": [{"closed": False, "knots": knots}]}]
    s["objects"] = [{"name": "Guard", "path_constraint": {
        "paths": [{"shape": "PatrolRoute", "weight": 50}],
        "percent": {"type": "linear", "keys": [{"time": 0, "value": 0}, {"time": 100, "value": 100}],
                    "ort_before": "constant", "ort_after": "ping_pong"},
        "follow": True, "constant_velocity": True, "loop": False, "axis": "x"}}]
    return s


def _float32_reference(scene_tree, names):
    """maxpath's own evaluation rounded to float32, as 3ds Max stores transforms: the shape of a
    reference block (not a 3ds Max measurement)."""
    import maxpath
    import numpy as np
    from maxpath.readers import loads_scene
    ev = maxpath.evaluate(loads_scene(json.dumps(scene_tree).encode()))
    out = {}
    for name in names:
        m = ev.motion(name)
        mats = np.asarray(m.matrices, dtype=np.float32).astype(float)
        out[name] = {"times": [int(f) for f in m.frames],
                     "transforms": [[[float(f"{v:.7g}") for v in row] for row in mat] for mat in mats]}
    return out


def exporter_output():
    """A scene shaped exactly as maxpath_export.ms 3.0 writes a version 1 scene, field for field:
    every key with the tangents 3ds Max computed (per frame), lengths only on custom tangents
    with a neighbouring key, free handle / constant velocity / out-of-range types / ranges only
    where they are not the default, the export summary in "source", and a reference block."""
    s = header("exporter_output", 60)
    s["source"] = {"application": "3ds Max 2025 (release 27000)",
                   "file": "C:\\projects\\shot010\\layout_v003.max",
                   "exported": "2026-12-01T10:00:00Z", "exporter": "maxpath_export.ms 3.0",
                   "warnings": ["Box001: path 2 has been deleted: left out"]}
    s["shapes"] = [{"name": "Line001", "transform": {"type": "sampled", "start": 0, "step": 1, "matrices": [
        [[1, 0, 0], [0, 1, 0], [0, 0, 1], [round(2 * f, 4), 0, 0]] for f in range(61)]},
        "splines": [smooth_loop([(0, 0, 0), (300, 200, 0), (600, 0, 80)], closed=False)]}]

    def key(t, v, slope_in, slope_out, kind="smooth", lengths=None):
        k = {"time": t, "value": v, "in_tangent": slope_in, "out_tangent": slope_out,
             "in_tangent_type": kind, "out_tangent_type": kind}
        if lengths:
            k.update(lengths)
        return k
    s["objects"] = [{"name": "Box001", "local_rotation": [0, 0, 0, 1], "local_scale": [1, 1, 1],
                     "path_constraint": {
        "paths": [{"shape": "Line001", "weight": 50}],
        "percent": {"type": "bezier", "keys": [
            key(0, 0, 0, 1.25), key(30, 45, -1.8, 1.8, "custom",
                                    {"in_tangent_length": 0.4, "out_tangent_length": 0.25}),
            key(60, 100, -1.5, 0)]},
        "follow": True, "bank": False, "bank_amount": 0.5, "smoothness": 0.5,
        "allow_upside_down": False, "constant_velocity": True, "loop": True, "relative": False,
        "axis": "x", "flip": False}}]
    s["objects"][0]["reference"] = _float32_reference(s, ["Box001"])["Box001"]
    return s


def exporter_output_rig():
    """A version 3 scene shaped exactly as maxpath_export.ms 3.0 writes a rig: a car in a
    Position_List (its path, then a bounce offset at 60 %), a wheel under it (its local transform,
    sampled as it spins), the chase camera's aim under it with Rotate Z unchecked, and a Target
    camera chasing the car (the LookAt controller as data, its roll keyed); reference blocks for
    the object and every computed node."""
    s = header("exporter_output_rig", 60)
    s["maxpath"] = 3
    s["source"] = {"application": "3ds Max 2025 (release 27000)",
                   "file": "C:\\projects\\shot020\\chase_v002.max",
                   "exported": "2026-12-01T10:00:00Z", "exporter": "maxpath_export.ms 3.0",
                   "warnings": []}
    s["shapes"] = [{"name": "Road", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]],
                    "splines": [smooth_loop([(0, 0, 0), (400, 150, 0), (800, -50, 0), (1200, 100, 0)],
                                            closed=False)]}]
    bounce = [[0, 0, round(3 * math.sin(math.pi * f / 15.0), 6)] for f in range(61)]
    s["objects"] = [{"name": "Car", "local_rotation": [0, 0, 0, 1], "local_scale": [1, 1, 1],
                     "position_list": {"average": False, "layers": [
                         {"name": "Path Constraint", "weight": 100, "path_constraint": {
                             "paths": [{"shape": "Road", "weight": 50}],
                             "percent": {"type": "linear", "keys": [{"time": 0, "value": 0},
                                                                    {"time": 60, "value": 100}]},
                             "follow": True, "bank": False, "bank_amount": 0.5, "smoothness": 0.5,
                             "allow_upside_down": False, "constant_velocity": True, "loop": False,
                             "relative": False, "axis": "x", "flip": False}},
                         {"name": "Bounce", "weight": 60,
                          "position": {"type": "sampled", "start": 0, "step": 1, "vectors": bounce}}]}}]

    def spin(f):
        a = math.radians(12.0 * f)
        return [[1, 0, 0], [0, round(math.cos(a), 9), round(math.sin(a), 9)],
                [0, round(-math.sin(a), 9), round(math.cos(a), 9)], [60, 35, -10]]
    s["nodes"] = [
        {"name": "Car wheel", "parent": "Car",
         "local_transform": {"type": "sampled", "start": 0, "step": 1,
                             "matrices": [spin(f) for f in range(61)]}},
        {"name": "Chase aim", "parent": "Car",
         "local_transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 20]],
         "inherit": {"move": [True, True, True], "rotate": [True, True, False], "scale": [True, True, True]}},
        {"name": "Chase camera", "look_at_controller": {
            "target": "Chase aim", "axis": "z", "flip": False, "use_target_as_up": False,
            "roll": {"type": "linear", "keys": [{"time": 0, "value": 0}, {"time": 60, "value": 25}]},
            "position": [-120, -160, 90], "scale": [1, 1, 1]},
         "camera": {"fov": 40, "fov_type": "horizontal", "aspect": 1.77777778, "film_width_mm": 36}}]
    refs = _float32_reference(s, ["Car", "Car wheel", "Chase aim", "Chase camera"])
    s["objects"][0]["reference"] = refs["Car"]
    for n in s["nodes"]:
        n["reference"] = refs[n["name"]]
    return s


def exporter_output_v4():
    """A version 4 scene shaped exactly as maxpath_export.ms 4.0 writes one: the constants 3ds Max
    hides written as "anchor" -- a car's Relative offset, a crate's base position (its weight
    keyed to 0 from frame 20 to 30), a drone's Keep Initial Offset -- with the objects' own world
    transforms at the anchor times (the start frame; the crate's first frame with every weight
    0), and a camera whose reference block carries the field of view, aspect and clipping
    3ds Max reports. Made without 3ds Max: the constants are chosen, the anchors and references
    are maxpath's own evaluation of the scene with those constants, in float32 and printed with
    9 significant digits as the exporter prints."""
    import copy

    import maxpath
    import numpy as np
    from maxpath.readers import loads_scene

    def f32(v):
        return float(f"{float(np.float32(v)):.9g}")

    def linear(a, b):
        return {"type": "linear", "keys": [{"time": 0, "value": a}, {"time": 60, "value": b}]}

    def pc(shape, weight=50, **kw):
        d = {"paths": [{"shape": shape, "weight": weight}], "percent": linear(0, 100),
             "follow": True, "bank": False, "bank_amount": 0.5, "smoothness": 0.5,
             "allow_upside_down": False, "constant_velocity": True, "loop": True, "relative": False}
        d.update(kw)
        d.setdefault("axis", "x")
        d.setdefault("flip", False)
        return d
    identity = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]]
    road = smooth_loop([(0, 0, 0), (300, 120, 0), (600, -40, 10), (900, 60, 0)], closed=False)
    rail = smooth_loop([(-100, -300, 80), (300, -250, 120), (700, -320, 90)], closed=False)
    crate_weight = {"type": "linear", "keys": [{"time": 0, "value": 50}, {"time": 20, "value": 0},
                                                {"time": 30, "value": 0}, {"time": 40, "value": 50}]}
    offset_q = [0.0, 0.0, round(math.sin(math.radians(10)), 9), round(math.cos(math.radians(10)), 9)]
    constants = {"car_offset": [0, 40, 5], "crate_base": [150, -60, 0], "drone_offset": offset_q}
    v3 = {"maxpath": 3, "units": {"meters_per_unit": 0.0254}, "time": {"fps": 30, "start": 0, "end": 60},
          "shapes": [{"name": "Road", "transform": identity, "splines": [road]},
                     {"name": "Rail", "transform": identity, "splines": [rail]}],
          "objects": [
              {"name": "Car", "local_rotation": [0, 0, 0, 1], "local_scale": [1, 1, 1],
               "path_constraint": pc("Road", relative=True, relative_offset=constants["car_offset"])},
              {"name": "Crate", "local_rotation": [0, 0, 0, 1], "local_scale": [1, 1, 1],
               "path_constraint": pc("Road", weight=crate_weight, percent=linear(10, 90), follow=False),
               "base_position": constants["crate_base"]},
              {"name": "Drone", "look_at": {
                  "targets": [{"node": "Car", "weight": 50}], "target_axis": "x", "target_axis_flip": False,
                  "up_control": "axis_alignment", "upnode_axis": "z", "source_up_axis": "z",
                  "source_up_axis_flip": False, "relative": True,
                  "relative_offset": constants["drone_offset"]},
               "local_scale": [1, 1, 1], "path_constraint": pc("Rail", follow=False)},
              {"name": "Dolly camera", "camera": {"fov": linear(50, 35), "fov_type": "horizontal",
                                                  "aspect": 1.77777778, "film_width_mm": 36, "near": 1,
                                                  "far": 20000},
               "local_rotation": [0, 0, 0, 1], "local_scale": [1, 1, 1],
               "path_constraint": pc("Rail", axis="z", flip=True)}]}
    ev = maxpath.evaluate(loads_scene(json.dumps(v3).encode()))

    def world(name, frame):
        m = ev.motion(name)
        i = list(m.frames).index(frame)
        return [[f32(v) for v in row] for row in np.asarray(m.matrices[i])]
    s = copy.deepcopy(v3)
    s.pop("maxpath")
    objs = {o["name"]: o for o in s["objects"]}
    objs["Car"]["path_constraint"]["relative_offset"] = "anchor"
    objs["Crate"]["base_position"] = "anchor"
    objs["Drone"]["look_at"]["relative_offset"] = "anchor"
    anchors = {"Car": [0], "Crate": [20], "Drone": [0]}
    refs = _float32_reference(v3, list(objs))
    for name, o in objs.items():
        if name in anchors:
            o["anchors"] = [{"time": t, "transform": world(name, t)} for t in anchors[name]]
        o["reference"] = refs[name]
    cam = objs["Dolly camera"]
    frames = cam["reference"]["times"]
    cam["reference"]["fov"] = [f32(50 + (35 - 50) * f / 60.0) for f in frames]
    cam["reference"]["aspect"] = [f32(1.77777778)] * len(frames)
    cam["reference"]["near"] = [1.0] * len(frames)
    cam["reference"]["far"] = [20000.0] * len(frames)
    s["source"] = {"application": "3ds Max 2025 (release 27000)",
                   "file": "C:\\projects\\shot030\\convoy_v001.max",
                   "exported": "2026-12-01T10:00:00Z", "exporter": "maxpath_export.ms 4.0", "warnings": []}
    s["maxpath"] = 4
    return s


def _quat_rows(rows):
    from maxpath.rotations import rows_to_quaternions
    import numpy as np
    return [round(float(v), 9) for v in rows_to_quaternions(np.array(rows))]


def walkthrough():
    """Version 2: a free camera walking a closed path through a floor plan at eye height, with
    constant velocity, a head turn (sampled local rotation) and a zoom (animated fov)."""
    s = header("walkthrough_camera", 300)
    s["maxpath"] = 2
    eye = 66.0  # inches: 1.68 m
    plan = [(0, 0), (500, 0), (900, 120), (1100, 500), (900, 800), (450, 700), (200, 900),
            (-150, 650), (-200, 250)]
    s["shapes"] = [{"name": "WalkPath", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]],
                    "splines": [smooth_loop([(x, y, eye) for x, y in plan])]}]
    # Axis Z flipped makes the camera look along the path (it looks down its -Z); a quarter turn
    # about its Z brings its +Y up. The head turn is a yaw about that up axis, sampled every
    # 2 frames as the exporter samples an animated rotation controller.
    quats = []
    for f in range(0, 301, 2):
        yaw = math.radians(35.0) * math.sin(2 * math.pi * f / 150.0)
        c, sn = math.cos(yaw), math.sin(yaw)
        ry = [[c, 0, -sn], [0, 1, 0], [sn, 0, c]]
        rz = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]
        rows = [[sum(ry[i][k] * rz[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        quats.append(_quat_rows(rows))
    s["objects"] = [{
        "name": "WalkCam", "base_position": [0, 0, eye],
        "camera": {"fov": {"type": "linear", "keys": [{"time": 0, "value": 65}, {"time": 150, "value": 45},
                                                      {"time": 300, "value": 65}]},
                   "fov_type": "horizontal", "aspect": 1.7777778, "film_width_mm": 36,
                   "near": 4, "far": 40000},
        "local_rotation": {"type": "sampled", "start": 0, "step": 2, "quaternions": quats},
        "path_constraint": {
            "paths": [{"shape": "WalkPath", "weight": 50}],
            "follow": True, "bank": False, "constant_velocity": True, "loop": True,
            "axis": "z", "flip": True}}]
    return s


def vehicle_on_rig():
    """Version 2: a vehicle following a road while the rig it hangs from moves and turns (a
    sampled parent under a static offset node), and a crate that keeps the rig's rotation
    (Follow off)."""
    s = header("vehicle_on_rig", 120)
    s["maxpath"] = 2
    s["shapes"] = [{"name": "Road", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]],
                    "splines": [smooth_loop([(0, 0, 0), (800, 100, 0), (1400, 600, 40),
                                             (2000, 650, 40)], closed=False)]}]
    mats = []
    for f in range(121):
        a = math.radians(20.0) * f / 120.0
        c, sn = math.cos(a), math.sin(a)
        mats.append([[round(c, 9), round(sn, 9), 0], [round(-sn, 9), round(c, 9), 0], [0, 0, 1],
                     [round(500 + 3.0 * f, 6), round(-200 + 1.0 * f, 6), 10.0]])
    s["nodes"] = [
        {"name": "SetOffset", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [500, -200, 10]]},
        {"name": "Rig", "parent": "SetOffset",
         "transform": {"type": "sampled", "start": 0, "step": 1, "matrices": mats}}]
    s["objects"] = [
        {"name": "Truck", "parent": "Rig", "path_constraint": {
            "paths": [{"shape": "Road", "weight": 50}], "follow": True, "bank": True,
            "bank_amount": 0.3, "smoothness": 0.5, "constant_velocity": True, "loop": False,
            "axis": "x"}},
        {"name": "Crate", "parent": "Rig", "local_scale": [1.5, 1.5, 1.5], "path_constraint": {
            "paths": [{"shape": "Road", "weight": 50}],
            "percent": {"type": "linear", "keys": [{"time": 0, "value": 10}, {"time": 120, "value": 60}]},
            "follow": False, "constant_velocity": True, "loop": False}}]
    return s


def _identity(t):
    return [[1, 0, 0], [0, 1, 0], [0, 0, 1], list(t)]


def _zrot(deg, t=(0, 0, 0)):
    a = math.radians(deg)
    c, sn = round(math.cos(a), 9), round(math.sin(a), 9)
    return [[c, sn, 0], [-sn, c, 0], [0, 0, 1], list(t)]


def car_with_wheels():
    """Version 3: a car on a closed road with four wheels (children with sampled local
    transforms: they spin) and a cockpit camera (a child of the car, looking along it)."""
    s = header("car_with_wheels", 240, exporter="3.0")
    s["maxpath"] = 3
    road = [(0, 0, 0), (1800, -200, 0), (2600, 700, 0), (1800, 1700, 30), (200, 1500, 30), (-600, 700, 10)]
    s["shapes"] = [{"name": "Road", "transform": _identity((0, 0, 0)), "splines": [smooth_loop(road)]}]
    s["objects"] = [{"name": "Car", "path_constraint": {
        "paths": [{"shape": "Road", "weight": 50}], "follow": True, "bank": False,
        "constant_velocity": True, "loop": True, "axis": "x"}}]
    nodes = []
    radius = 14.0
    speed = 1.0  # the road is about 8,000 inches long: about 33 per frame
    for name, (x, y) in {"Wheel_FL": (55, 32), "Wheel_FR": (55, -32), "Wheel_RL": (-50, 32),
                         "Wheel_RR": (-50, -32)}.items():
        mats = []
        for f in range(0, 241, 2):
            a = (33.0 * f / radius) * speed  # rolling: distance / radius radians about local Y
            c, sn = math.cos(a), math.sin(a)
            mats.append([[round(c, 9), 0, round(-sn, 9)], [0, 1, 0], [round(sn, 9), 0, round(c, 9)],
                         [x, y, radius - 16]])
        nodes.append({"name": f"Car.{name}", "parent": "Car",
                      "local_transform": {"type": "sampled", "start": 0, "step": 2, "matrices": mats}})
    # the cockpit camera: -Z along the car's +X, +Y up: rows X = -car Y, Y = car Z, Z = -car X
    nodes.append({"name": "Car.CockpitCam", "parent": "Car",
                  "local_transform": [[0, -1, 0], [0, 0, 1], [-1, 0, 0], [10, 14, 30]],
                  "camera": {"fov": 60, "fov_type": "horizontal", "aspect": 1.7777778,
                             "film_width_mm": 36, "near": 1, "far": 100000}})
    s["nodes"] = nodes
    return s


def coaster_target_camera():
    """Version 3: a Target camera (the legacy LookAt controller) whose target is a child of a
    cart riding the roller coaster's loop: the camera stays on the ground and follows the cart."""
    s = coaster()
    s["maxpath"] = 3
    s["source"]["file"] = "coaster_target_camera.max"
    s["source"]["exporter"] = "maxpath_export.ms 3.0"
    s["objects"][0]["name"] = "Cart"
    s["nodes"] = [
        {"name": "Cart.Target", "parent": "Cart", "local_transform": _identity((0, 0, 40))},
        {"name": "GroundCam", "look_at_controller": {
            "target": "Cart.Target", "axis": "z", "flip": False, "use_target_as_up": False,
            "position": [-1500, -2600, 120],
            "roll": {"type": "linear", "keys": [{"time": 0, "value": 0}, {"time": 300, "value": 8}]}},
         "camera": {"fov": 40, "fov_type": "horizontal", "aspect": 1.7777778, "film_width_mm": 36}}]
    return s


def bobbing_boat():
    """Version 3: a boat on a river path whose Position List adds an animated offset layer (it
    bobs and drifts), and a Rotation List rocking it on top of the path's frame."""
    s = header("bobbing_boat", 300, exporter="3.0")
    s["maxpath"] = 3
    river = [(0, 0, 0), (900, 250, 0), (1800, -100, 0), (2700, 300, 0), (3600, 0, 0)]
    s["shapes"] = [{"name": "River", "transform": _identity((0, 0, 0)),
                    "splines": [smooth_loop(river, closed=False)]}]
    bob = {"type": "xyz",
           "y": {"type": "bezier", "ort_after": "cycle", "keys": [
               bezier_key(0, 0, 0.4, 0.4), bezier_key(60, 12, 0, 0), bezier_key(120, 0, -0.4, -0.4)]},
           "z": {"type": "bezier", "ort_after": "cycle", "keys": [
               bezier_key(0, 0, 0.25, 0.25), bezier_key(20, 3, 0, 0), bezier_key(40, 0, -0.25, -0.25)]}}
    rock = []
    for f in range(0, 301, 3):
        a = math.radians(4.0) * math.sin(2 * math.pi * f / 45.0) / 2
        rock.append([round(math.sin(a), 9), 0.0, 0.0, round(math.cos(a), 9)])  # about the boat's X
    s["objects"] = [{"name": "Boat",
                     "position_list": {"average": False, "layers": [
                         {"name": "Path Constraint", "weight": 100, "path_constraint": {
                             "paths": [{"shape": "River", "weight": 50}], "follow": True,
                             "constant_velocity": True, "loop": False, "axis": "x"}},
                         {"name": "Bob", "weight": {"type": "linear", "keys": [
                             {"time": 0, "value": 0}, {"time": 60, "value": 100}]}, "position": bob}]},
                     "rotation_list": {"average": False, "layers": [
                         {"name": "Rock", "weight": 100,
                          "rotation": {"type": "sampled", "start": 0, "step": 3, "quaternions": rock}}]}}]
    return s


SAMPLES = {"aircraft_circuit": aircraft, "roller_coaster_loop": coaster, "camera_dolly": dolly,
           "blend_two_paths": blend, "relative_offset": relative, "patrol_line_segments": patrol,
           "exporter_output": exporter_output, "exporter_output_rig": exporter_output_rig,
           "exporter_output_v4": exporter_output_v4,
           "walkthrough_camera": walkthrough,
           "vehicle_on_rig": vehicle_on_rig, "car_with_wheels": car_with_wheels,
           "coaster_target_camera": coaster_target_camera, "bobbing_boat": bobbing_boat}


def main():
    from xml_render import render
    out = os.path.join(ROOT, "samples")
    for name, fn in SAMPLES.items():
        scene = fn()
        with open(os.path.join(out, f"{name}.json"), "w") as fh:
            json.dump(scene, fh, indent=1)
            fh.write("\n")
        if name in ("patrol_line_segments", "aircraft_circuit", "vehicle_on_rig", "car_with_wheels"):
            with open(os.path.join(out, f"{name}.xml"), "w") as fh:
                fh.write(render(scene))
    import selftest_folder
    folder = os.path.join(out, "selftest")
    for old in os.listdir(folder) if os.path.isdir(folder) else []:
        os.remove(os.path.join(folder, old))
    selftest_folder.build(folder, indent=1, application=SELFTEST_APPLICATION, measured=())
    print("wrote", ", ".join(SAMPLES), "and selftest/")


# The sample self-test folder is made here, not in 3ds Max: its reference blocks are maxpath's
# own evaluation in float32, its manifest says so where verify prints the application, and it
# claims no measurement made in 3ds Max.
SELFTEST_APPLICATION = "a maxpath sample made without 3ds Max (references: maxpath's evaluation in float32)"


if __name__ == "__main__":
    main()

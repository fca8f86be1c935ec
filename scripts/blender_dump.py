"""Run by Blender's Python (bpy): import a baked USD or glTF file as a user would (the default
import options) and print, as JSON, what Blender shows: each object's world matrix at the given
frames, which action plays on it, and each camera's lens.

    python scripts/blender_dump.py FILE FRAMES_JSON OUT_JSON   (bpy: pip install bpy==5.0.1)

scripts/blender_check.py runs it and compares the result with maxpath's own evaluation.
"""
import json
import os
import sys
from pathlib import Path

import bpy


def main():
    path, frames_json, out_json = sys.argv[1], sys.argv[2], sys.argv[3]
    frames = json.loads(Path(frames_json).read_text())
    bpy.ops.wm.read_factory_settings(use_empty=True)
    ext = os.path.splitext(path)[1].lower()
    if ext in (".usd", ".usda", ".usdc", ".usdz"):
        bpy.ops.wm.usd_import(filepath=path)
    else:
        bpy.ops.import_scene.gltf(filepath=path)
    scene = bpy.context.scene
    out = {"fps": scene.render.fps / scene.render.fps_base, "frame_start": scene.frame_start,
           "frame_end": scene.frame_end, "objects": {}, "cameras": {},
           "actions": [a.name for a in bpy.data.actions]}
    objects = [o for o in scene.objects]
    for o in objects:
        ad = o.animation_data
        out["objects"][o.name] = {"type": o.type, "matrices": [],
                                  "action": ad.action.name if ad and ad.action else None,
                                  "nla_tracks": [[t.name, t.mute] for t in ad.nla_tracks] if ad else []}
    for f in frames:
        whole = int(f // 1)
        scene.frame_set(whole, subframe=float(f - whole))
        for o in objects:
            m = o.matrix_world
            out["objects"][o.name]["matrices"].append([[m[r][c] for c in range(4)] for r in range(4)])
            if o.type == "CAMERA":
                cam = o.data
                out["cameras"].setdefault(o.name, []).append(
                    {"lens": cam.lens, "sensor_width": cam.sensor_width, "sensor_height": cam.sensor_height,
                     "sensor_fit": cam.sensor_fit, "angle_x": cam.angle_x, "angle_y": cam.angle_y,
                     "clip_start": cam.clip_start, "clip_end": cam.clip_end})
    with open(out_json, "w") as fh:
        json.dump(out, fh)


main()

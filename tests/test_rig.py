"""Scene format version 3, the rig around the constraint (semantics 12-15): hand-worked cases
per subsection, and property tests against the plain scalar implementation (scalar_rig.py)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, note, settings

import maxpath
import scalar_rig
from helpers import assert_rotations_close, scene_from_tree
from maxpath.errors import MaxpathError, SceneError
from maxpath.readers import loads_scene
from maxpath.timeline import scene_frames
from strategies import scenes_v3
from xml_render import render


def line(name, a, b):
    return {"name": name, "splines": [{"closed": False, "knots": [
        {"point": list(a), "in": list(a), "out": list(a), "segment": "line"},
        {"point": list(b), "in": list(b), "out": list(b)}]}]}


def tree(objects, nodes=(), shapes=None, end=10):
    return {"maxpath": 3, "time": {"fps": 30, "start": 0, "end": end},
            "shapes": shapes or [line("Road", (0, 0, 0), (100, 0, 0))],
            "objects": list(objects), "nodes": list(nodes)}


def world(t, name, frame):
    ev = maxpath.evaluate(scene_from_tree(t), frames=[frame])
    return ev.motion(name).matrices[0]


PATH = {"paths": [{"shape": "Road"}], "follow": True}


# --- 12: children ------------------------------------------------------------------------------

def test_a_wheel_under_a_car_on_a_straight_path():
    """12.2: W = L * W_car; the car at 50 % of a 100-unit road along X, follow on."""
    wheel = {"name": "Wheel", "parent": "Car",
             "local_transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [30, 15, -5]]}
    t = tree([{"name": "Car", "path_constraint": PATH}], [wheel])
    np.testing.assert_allclose(world(t, "Wheel", 5), [[1, 0, 0], [0, 1, 0], [0, 0, 1], [80, 15, -5]],
                               atol=1e-9)
    # the road along +Y: the car's X axis turns to +Y, the wheel's offset turns with it
    t["shapes"] = [line("Road", (0, 0, 0), (0, 100, 0))]
    m = world(t, "Wheel", 5)
    np.testing.assert_allclose(m[3], [-15, 80, -5], atol=1e-9)
    np.testing.assert_allclose(m[:3], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-9)


def test_a_child_inherits_its_parents_node_tm_with_its_own_scale_and_rotation():
    """12.1: the parent's node TM S_local R_local M', not [R | pos]."""
    car = {"name": "Car", "path_constraint": PATH, "local_scale": [2, 2, 2],
           "local_rotation": [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)]}  # 90 deg about Z
    wheel = {"name": "Wheel", "parent": "Car",
             "local_transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0]]}
    m = world(tree([car], [wheel]), "Wheel", 5)
    np.testing.assert_allclose(m[3], [50, 2, 0], atol=1e-9)  # local X of the car is world +Y, scaled 2
    np.testing.assert_allclose(np.linalg.norm(m[:3], axis=1), [2, 2, 2], atol=1e-9)


def test_inheritance_flags_drop_the_parents_rotation_and_translation_axes():
    """12.3: Rotate Z off keeps the child's offset where full inheritance puts it but its axes
    unrotated; Move X off zeroes the parent's X."""
    turned = {"name": "Car", "path_constraint": {"paths": [{"shape": "Road"}], "follow": True}}
    t = tree([turned], [{"name": "Kid", "parent": "Car",
                         "local_transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [10, 0, 0]],
                         "inherit": {"rotate": [True, True, False]}}],
             shapes=[line("Road", (0, 0, 0), (0, 100, 0))])
    m = world(t, "Kid", 5)
    np.testing.assert_allclose(m[3], [0, 60, 0], atol=1e-9)  # the offset still turns with the car
    np.testing.assert_allclose(m[:3], np.eye(3), atol=1e-9)  # the axes do not
    t["nodes"][0]["inherit"] = {"move": [False, True, True]}
    t["shapes"] = [line("Road", (0, 0, 0), (100, 0, 0))]
    m = world(t, "Kid", 5)
    np.testing.assert_allclose(m[3], [10, 0, 0], atol=1e-9)  # the car's X (50) is not inherited


def test_a_sheared_parent_with_a_rotate_flag_off_is_refused_naming_the_node_and_frame():
    t = tree([{"name": "Car", "path_constraint": PATH}],
             [{"name": "Shear", "transform": [[1, 0, 0], [0.5, 1, 0], [0, 0, 1], [0, 0, 0]]},
              {"name": "Kid", "parent": "Shear",
               "local_transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]],
               "inherit": {"rotate": [False, True, True]}}])
    with pytest.raises(MaxpathError, match=r"Kid: .*sheared or mirrored.*\(frame 0\)"):
        maxpath.evaluate(scene_from_tree(t))


# --- 13: dependency order --------------------------------------------------------------------------

def test_a_path_constrained_object_under_a_path_constrained_parent():
    """Section 9 with M = the parent object's node TM: follow off keeps the parent's 3x3."""
    cart = {"name": "Cart", "path_constraint": PATH, "local_scale": [1, 1, 2]}
    cam = {"name": "Cam", "parent": "Cart", "path_constraint": {"paths": [{"shape": "Up"}]}}
    t = tree([cam, cart], shapes=[line("Road", (0, 0, 0), (0, 100, 0)), line("Up", (0, 0, 0), (0, 0, 10))])
    m = world(t, "Cam", 5)
    np.testing.assert_allclose(m[3], [0, 0, 5], atol=1e-9)  # the parent's translation never moves it
    np.testing.assert_allclose(m[:3], [[0, 1, 0], [-1, 0, 0], [0, 0, 2]], atol=1e-9)


def test_cycles_through_targets_are_refused_when_read():
    t = tree([{"name": "A", "path_constraint": PATH, "look_at": {"targets": [{"node": "B"}]}},
              {"name": "B", "path_constraint": PATH, "parent": "A"}])
    with pytest.raises(SceneError, match="form a cycle: A -> B -> A|form a cycle: B -> A -> B"):
        scene_from_tree(t)
    t = tree([{"name": "A", "path_constraint": PATH, "look_at": {"targets": [{"node": "A"}]}}])
    with pytest.raises(SceneError, match="looks at itself"):
        scene_from_tree(t)


# --- 14.1: position lists ------------------------------------------------------------------------------

def offset(v, weight=None):
    layer = {"position": list(v)}
    if weight is not None:
        layer["weight"] = weight
    return layer


def path_layer(weight=None, **pc):
    layer = {"path_constraint": {"paths": [{"shape": "Road"}], **pc}}
    if weight is not None:
        layer["weight"] = weight
    return layer


def test_an_offset_before_a_full_path_layer_is_wiped_and_one_after_moves_in_its_frame():
    road_y = [line("Road", (0, 0, 0), (0, 100, 0))]
    before = tree([{"name": "B", "position_list": {"layers": [offset((10, 0, 0)), path_layer(follow=True)]}}],
                  shapes=road_y)
    np.testing.assert_allclose(world(before, "B", 5)[3], [0, 50, 0], atol=1e-9)
    after = tree([{"name": "B", "position_list": {"layers": [path_layer(follow=True), offset((10, 0, 0))]}}],
                 shapes=road_y)
    np.testing.assert_allclose(world(after, "B", 5)[3], [0, 60, 0], atol=1e-9)  # local X is +Y


def test_a_half_weight_path_layer_moves_halfway_and_turns_fully():
    t = tree([{"name": "B", "position_list": {"layers": [offset((0, 0, 40)), path_layer(50, follow=True)]}}],
             shapes=[line("Road", (0, 0, 0), (0, 100, 0))])
    m = world(t, "B", 5)
    np.testing.assert_allclose(m[3], [0, 25, 20], atol=1e-9)  # halfway from (0, 0, 40) to (0, 50, 0)
    np.testing.assert_allclose(m[:3], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-9)


def test_average_divides_by_the_weights_at_tick_zero():
    """3ds Max's quirk: the total is taken at tick 0, not at the frame."""
    w = {"type": "linear", "keys": [{"time": 0, "value": 50}, {"time": 10, "value": 100}]}
    t = tree([{"name": "B", "position_list": {"average": True,
                                              "layers": [offset((10, 0, 0), w), offset((0, 10, 0), 50)]}}])
    # at frame 10 the weights are 1.0 and 0.5, the total at tick 0 is 0.5 + 0.5 = 1
    np.testing.assert_allclose(world(t, "B", 10)[3], [10, 5, 0], atol=1e-9)
    t["objects"][0]["position_list"]["layers"] = [offset((10, 0, 0), 0), path_layer(50, follow=True)]
    t["objects"][0]["position_list"]["layers"][0]["weight"] = {"type": "linear", "keys": [
        {"time": 0, "value": -50}, {"time": 10, "value": 0}]}
    # W0 = -0.5 + 0.5 = 0: the path layer turns the object and moves nothing
    m = world(t, "B", 10)
    np.testing.assert_allclose(m[3], [0, 0, 0], atol=1e-9)


# --- 14.2: rotation lists -----------------------------------------------------------------------------

def quat_z(deg):
    a = math.radians(deg) / 2
    return [0, 0, math.sin(a), math.cos(a)]


def test_an_additive_rotation_list_pre_rotates_on_top_of_the_path_frame():
    obj = {"name": "B", "path_constraint": {"paths": [{"shape": "Road"}], "follow": True},
           "rotation_list": {"layers": [{"rotation": quat_z(90), "weight": 50}, {"rotation": quat_z(30)}]}}
    m = world(tree([obj]), "B", 5)
    want = np.array([[math.cos(math.radians(75)), math.sin(math.radians(75)), 0],
                     [-math.sin(math.radians(75)), math.cos(math.radians(75)), 0], [0, 0, 1]])
    assert_rotations_close(m[:3], want, atol=1e-12)


def test_pose_to_pose_blends_from_the_entering_frame():
    obj = {"name": "B", "path_constraint": {"paths": [{"shape": "Road"}], "follow": True},
           "rotation_list": {"average": True,
                             "layers": [{"rotation": quat_z(90)}, {"rotation": quat_z(30), "weight": 50}]}}
    m = world(tree([obj]), "B", 5)
    # last = slerp(90 deg, 30 deg, 0.5) = 60 deg, applied to the entering R (identity here)
    c, s = math.cos(math.radians(60)), math.sin(math.radians(60))
    assert_rotations_close(m[:3], [[c, s, 0], [-s, c, 0], [0, 0, 1]], atol=1e-12)


# --- 15: look-at ----------------------------------------------------------------------------------------

def test_a_look_at_with_a_world_up():
    """15.2-15.3: X at the target, Z kept up along the world's Z."""
    target = {"name": "T", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 10, 0]]}
    obj = {"name": "B", "position": [0, 0, 0], "look_at": {"targets": [{"node": "T"}]}}
    m = world(tree([obj], [target]), "B", 5)
    np.testing.assert_allclose(m[:3], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-12)
    # on a path with follow, the look-at wins: the object looks at its target wherever it is
    obj = {"name": "B", "path_constraint": PATH, "look_at": {"targets": [{"node": "T"}]}}
    m = world(tree([obj], [target]), "B", 10)  # at (100, 0, 0), looking at (0, 10, 0)
    want = np.array([-100.0, 10.0, 0.0]) / math.hypot(100, 10)
    np.testing.assert_allclose(m[0], want, atol=1e-12)
    np.testing.assert_allclose(m[3], [100, 0, 0], atol=1e-9)


def test_a_look_at_keeps_the_entering_stretch():
    """15.4: LA(T) = [f S Rot | T.t] under a scaled parent."""
    parent = {"name": "P", "transform": [[2, 0, 0], [0, 2, 0], [0, 0, 2], [0, 0, 0]]}
    target = {"name": "T", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 20, 0]]}
    obj = {"name": "B", "parent": "P", "position": [0, 0, 0], "look_at": {"targets": [{"node": "T"}]}}
    m = world(tree([obj], [parent, target]), "B", 0)
    np.testing.assert_allclose(m[:3], 2 * np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]]), atol=1e-9)


def test_a_look_at_with_no_weight_is_the_identity_with_a_warning():
    target = {"name": "T", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 10, 0]]}
    obj = {"name": "B", "position": [0, 0, 0], "look_at": {"targets": [{"node": "T", "weight": 0}]}}
    ev = maxpath.evaluate(scene_from_tree(tree([obj], [target])))
    np.testing.assert_allclose(ev.objects["B"].matrices[0, :3], np.eye(3), atol=0)
    assert [w.code for w in ev.warnings] == ["look-at-zero-weights"]


# --- 15.7: the legacy LookAt controller ---------------------------------------------------------------

def test_a_target_camera_with_roll():
    target = {"name": "Cam.Target", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]]}
    cam = {"name": "Cam", "look_at_controller": {"target": "Cam.Target", "position": [0, -100, 0]}}
    t = tree([{"name": "Car", "path_constraint": PATH}], [target, cam])
    m = world(t, "Cam", 0)
    np.testing.assert_allclose(m, [[1, 0, 0], [0, 0, 1], [0, -1, 0], [0, -100, 0]], atol=1e-12)
    cam["look_at_controller"]["roll"] = 90
    m = world(t, "Cam", 0)
    np.testing.assert_allclose(m[:3], [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-12)


def test_a_target_camera_following_a_car():
    cam = {"name": "Cam", "look_at_controller": {"target": "Car", "position": [50, -100, 0]}}
    t = tree([{"name": "Car", "path_constraint": PATH}], [cam])
    for f in (0, 5, 10):
        m = world(t, "Cam", f)
        car = np.array([10.0 * f, 0, 0])
        view = -m[2] / np.linalg.norm(m[2])
        np.testing.assert_allclose(view, (car - m[3]) / np.linalg.norm(car - m[3]), atol=1e-12)


# --- versions 1 and 2 are unchanged; JSON and XML agree -----------------------------------------

V3 = settings(max_examples=max(settings.default.max_examples // 3, 12))


def _frames(scene):
    f = scene_frames(scene)
    return np.concatenate([f[:: max(1, len(f) // 8)], [f[0] + 0.25, f[-1] + 1.5]])


@V3
@given(scenes_v3())
def test_version_3_vectorized_matches_scalar(t):
    scene = loads_scene(json.dumps(t).encode(), "json")
    frames = _frames(scene)
    names = [o.name for o in scene.objects] + [n.name for n in scene.nodes if n.computed]
    want, skip, refused = {}, set(), None
    for i, f in enumerate(frames):
        info = {}
        rig = scalar_rig.Rig(scene, info)
        try:
            for n in names:
                want[n, i] = np.array(rig.world(n, scalar_rig.tick(scene, float(f))))
        except scalar_rig.Refused as e:
            refused = e
            break
        if info.get("ill_conditioned") or info.get("fold_boundary"):
            skip.add(i)
    # maxpath refuses a world transform whose factors leave 1e30 or go non-finite (scheduler
    # MAX_RESULT: what can be written): the scalar rig computes on, so an overflow refusal must
    # come with enormous values (or non-finite ones) in the scalar rig's worlds.
    huge = any(not np.isfinite(w).all() or np.abs(w).max() > 1e20 for w in want.values())
    try:
        ev = maxpath.evaluate(scene, frames=frames, chunk=5)
    except MaxpathError as e:
        if "overflows" in str(e):
            assert huge or refused is not None, \
                f"maxpath refused an overflow the scalar rig does not see: {e}"
            return
        assert refused is not None, f"only maxpath refused: {e}"
        return
    assert refused is None, f"only the scalar rig refused: {refused}"
    for n in names:
        mats = ev.motion(n).matrices
        assert np.isfinite(mats).all()
        for i, f in enumerate(frames):
            if i in skip:
                continue
            note(f"{n} at frame {f}")
            w = want[n, i]
            scale = 1.0 + np.abs(w[3]).max()
            np.testing.assert_allclose(mats[i, 3], w[3], rtol=0, atol=1e-7 * scale)
            np.testing.assert_allclose(mats[i, :3], w[:3], rtol=0, atol=1e-8 * max(1.0, np.abs(w[:3]).max()))


@V3
@given(scenes_v3())
def test_version_3_json_and_xml_give_identical_results(t):
    a = loads_scene(json.dumps(t).encode(), "json")
    b = loads_scene(render(t).encode(), "xml")
    assert a.objects == b.objects and a.nodes == b.nodes

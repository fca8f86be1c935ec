"""Objects (scene-format.md "Objects"): a name, one position and one rotation controller, and what the
object carries besides."""
from __future__ import annotations

from typing import Callable, Dict

from ...errors import SceneError
from ...model import INHERIT_ALL, PathConstraint, PositionList, RotationValue, SceneObject
from .fields import Fields, gltf_node, needs_v2, needs_v3, needs_v4, string
from .values import anchors, camera, camera_reference, inherit_flags, local_scale, prim_path, reference
from .controllers import POSITION_CONTROLLERS, ROTATION_CONTROLLERS, with_base


V2_OBJECT_FIELDS = ("parent", "camera", "prim_path", "gltf_node")


V3_OBJECT_FIELDS = ("position_list", "position", "rotation_list", "look_at", "inherit")


V4_OBJECT_FIELDS = ("anchors",)


OBJECT_FIELDS = ("name", "path_constraint", "local_rotation", "local_scale", "base_position",
                 "reference") + V2_OBJECT_FIELDS + V3_OBJECT_FIELDS + V4_OBJECT_FIELDS


def _controller(f: "Fields", table: Dict[str, Callable], required: bool, default, *args):
    """The one controller field of ``table`` the object has, built by its kind's builder."""
    given = [k for k in table if k in f.d]
    if len(given) > 1:
        raise SceneError(f"{' and '.join(f.ctx.name(k) for k in given)} exclude each other (an object "
                         "has one controller of each kind)", f.at(given[1]))
    if not given:
        if required:
            if f.ctx.version < 3:
                raise SceneError(f"missing required field {f.ctx.name(next(iter(table)))}", f.ptr)
            raise SceneError("missing the position controller (one of "
                             f"{', '.join(f.ctx.name(k) for k in table)})", f.ptr)
        return default
    key = given[0]
    return f.req(key, table[key], *args) if required else f.opt(key, default, table[key], *args)


def build_object(v, ptr, ctx, tb, shapes, time):
    f = Fields(v, ptr, ctx, OBJECT_FIELDS, "an object")
    needs_v2(f, ctx, V2_OBJECT_FIELDS)
    needs_v3(f, ctx, V3_OBJECT_FIELDS)
    needs_v4(f, ctx, V4_OBJECT_FIELDS)
    name = f.req("name", string)
    position = _controller(f, POSITION_CONTROLLERS, True, None, ctx, tb, shapes, time)
    rotation = _controller(f, ROTATION_CONTROLLERS, False, RotationValue(), ctx, tb, shapes, time)
    if "base_position" in f.d:
        if not isinstance(position, PathConstraint):
            raise SceneError("base_position belongs to the object's own path_constraint (a list's "
                             "path layers have their own)", f.at("base_position"))
        position = with_base(position, f)  # the path constraint's own (section 5)
    inherit = f.opt("inherit", INHERIT_ALL, inherit_flags, ctx)
    if isinstance(position, PositionList) and not inherit.everything:
        raise SceneError("an object whose position controller is a Position List must inherit every "
                         "axis (semantics 12.4: maxpath does not filter its parent)", f.at("inherit"))
    out = SceneObject(
        name, position, rotation,
        local_scale=f.opt("local_scale", (1.0, 1.0, 1.0), local_scale, ctx),
        reference=f.opt("reference", None, reference, ctx),
        parent=f.opt("parent", None, string, "a node's name"),
        camera=f.opt("camera", None, camera, ctx, tb),
        prim_path=f.opt("prim_path", None, prim_path),
        gltf_node=f.opt("gltf_node", None, gltf_node),
        inherit=inherit, anchors=f.opt("anchors", (), anchors, ctx))
    if ctx.version >= 4:
        camera_reference(out, ptr)
    return out

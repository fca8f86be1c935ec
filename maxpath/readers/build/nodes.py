"""Nodes (scene-format.md "Nodes"): a world transform given, or (version 3) computed from a local
transform or a legacy LookAt controller."""
from __future__ import annotations


from ...errors import SceneError
from ...model import IDENTITY_MATRIX3, ConstantCurve, INHERIT_ALL, LookAtController, Node
from .fields import Fields, axis, boolean, gltf_node, needs_v3, string
from .curves import curve
from .shapes import transform_value
from .values import camera, camera_reference, inherit_flags, local_scale, prim_path, reference, vector_source


V3_NODE_FIELDS = ("local_transform", "look_at_controller", "inherit", "reference")


NODE_FIELDS = ("name", "parent", "transform", "camera", "prim_path", "gltf_node") + V3_NODE_FIELDS


LOOK_AT_CONTROLLER_FIELDS = ("target", "axis", "flip", "use_target_as_up", "roll", "position", "scale")


def look_at_controller(v, ptr, ctx, tb):
    f = Fields(v, ptr, ctx, LOOK_AT_CONTROLLER_FIELDS, "a look_at_controller object")
    return LookAtController(f.req("target", string, "a node's or object's name"),
                            f.opt("axis", 2, axis), f.opt("flip", False, boolean),
                            f.opt("use_target_as_up", False, boolean),
                            f.opt("roll", ConstantCurve(0.0), curve, ctx, tb),
                            f.opt("position", (0.0, 0.0, 0.0), vector_source, ctx, tb),
                            f.opt("scale", (1.0, 1.0, 1.0), local_scale, ctx))


def build_node(v, ptr, ctx, tb):
    f = Fields(v, ptr, ctx, NODE_FIELDS, "a node object")
    needs_v3(f, ctx, V3_NODE_FIELDS)
    given = [k for k in ("transform", "local_transform", "look_at_controller") if k in f.d]
    if len(given) > 1:
        raise SceneError(f"{' and '.join(repr(k) for k in given)} exclude each other (a node's world "
                         "is given, or computed from a local transform or a LookAt controller)",
                         f.at(given[1]))
    if "inherit" in f.d and "local_transform" not in f.d:
        raise SceneError("inherit goes with a local_transform (a look_at_controller node inherits "
                         "everything: semantics 12.4)", f.at("inherit"))
    out = Node(f.req("name", string), f.opt("parent", None, string, "a node's name"),
               f.opt("transform", IDENTITY_MATRIX3, transform_value, ctx),
               f.opt("camera", None, camera, ctx, tb), f.opt("prim_path", None, prim_path),
               f.opt("gltf_node", None, gltf_node),
               local_transform=f.opt("local_transform", None, transform_value, ctx),
               look_at_controller=f.opt("look_at_controller", None, look_at_controller, ctx, tb),
               inherit=f.opt("inherit", INHERIT_ALL, inherit_flags, ctx),
               reference=f.opt("reference", None, reference, ctx))
    if ctx.version >= 4:
        camera_reference(out, ptr)
    return out

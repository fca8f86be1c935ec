"""Objects (scene-format.md "Objects"): a name, one position and one rotation controller, and what the
object carries besides."""
from __future__ import annotations

from typing import Any, List, Tuple

from ...errors import SceneError
from ...model import INHERIT_ALL, PathConstraint, PositionList, RotationValue, SceneObject
from ...controllers import POSITION, ROTATION, AnyKind, kinds
from .fields import Fields, Surroundings, gltf_node, needs_v2, needs_v3, needs_v4, string
from .values import anchors, camera, camera_reference, inherit_flags, local_scale, prim_path, reference
from .controllers import with_base


V2_OBJECT_FIELDS = ("parent", "camera", "prim_path", "gltf_node")


_fields_of: List[Any] = [None, None, None]  # (positions, rotations, their object_fields): one slot


V4_OBJECT_FIELDS = ("anchors",)


def object_fields(positions: Tuple[AnyKind, ...], rotations: Tuple[AnyKind, ...]
                  ) -> Tuple[Tuple[str, ...], Tuple[str, ...]]:
    """(every field of an object, its version 3 fields), the controllers' from their kinds:
    a version 1 kind's field beside the name, later kinds' after the version 2 fields. Kept
    while the registry's tables are the same objects (one per registration)."""
    if _fields_of[0] is positions and _fields_of[1] is rotations:
        found: Tuple[Tuple[str, ...], Tuple[str, ...]] = _fields_of[2]
        return found
    early = [k.field for k in positions + rotations if k.version < 3]
    late = tuple(k.field for k in positions + rotations if k.version >= 3) + ("inherit",)
    found = (("name", *early, "local_scale", "base_position", "reference") + V2_OBJECT_FIELDS + late
             + V4_OBJECT_FIELDS, late)
    _fields_of[:] = [positions, rotations, found]
    return found


def _controller(f: Fields, table: Tuple[AnyKind, ...], required: bool, default: Any,
                around: Surroundings) -> Any:
    """The one controller of ``table``'s kinds the object has, built by its kind."""
    given = [k for k in table if k.field in f.d]
    if len(given) > 1:
        raise SceneError(f"{' and '.join(f.ctx.name(k.field) for k in given)} exclude each other (an "
                         "object has one controller of each kind)", f.at(given[1].field))
    if not given:
        if required:
            if f.ctx.version < 3:
                raise SceneError(f"missing required field {f.ctx.name(table[0].field)}", f.ptr)
            raise SceneError("missing the position controller (one of "
                             f"{', '.join(f.ctx.name(k.field) for k in table)})", f.ptr)
        return default
    kind = given[0]
    if kind.version == 2:
        needs_v2(f, f.ctx, (kind.field,))
    return f.req(kind.field, kind.build, around) if required else f.opt(kind.field, default, kind.build,
                                                                         around)


def build_object(v: Any, ptr: str, around: Surroundings) -> SceneObject:
    ctx = around.ctx
    positions, rotations = kinds(POSITION), kinds(ROTATION)
    allowed, v3 = object_fields(positions, rotations)
    f = Fields(v, ptr, ctx, allowed, "an object")
    needs_v2(f, ctx, V2_OBJECT_FIELDS)
    needs_v3(f, ctx, v3)
    needs_v4(f, ctx, V4_OBJECT_FIELDS)
    name = f.req("name", string)
    position = _controller(f, positions, True, None, around)
    rotation = _controller(f, rotations, False, RotationValue(), around)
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
        camera=f.opt("camera", None, camera, ctx, around.timebase),
        prim_path=f.opt("prim_path", None, prim_path),
        gltf_node=f.opt("gltf_node", None, gltf_node),
        inherit=inherit, anchors=f.opt("anchors", (), anchors, ctx))
    if ctx.version >= 4:
        camera_reference(out, ptr)
    return out

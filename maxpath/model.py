"""The typed scene model: frozen dataclasses mirroring ``scene-format.md``.

Readers (JSON, XML) produce exactly this model with every default applied; the evaluator reads
nothing else. Values keep the file's units (times in ``time.unit``, tangents per frame, percent
in percent); conversion to ticks happens in :mod:`maxpath.timebase`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Dict, Iterable, List, Mapping, Optional, Tuple, Union

from .errors import UsageError
from .text import listing, quote

Vec3 = Tuple[float, float, float]
Quat = Tuple[float, float, float, float]
Matrix3 = Tuple[Vec3, Vec3, Vec3, Vec3]

IDENTITY_MATRIX3: Matrix3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, 0.0))

ORT_TYPES = ("constant", "cycle", "loop", "ping_pong", "linear", "relative_repeat")
TANGENT_TYPES = ("smooth", "linear", "step", "fast", "slow", "custom", "flat", "auto")
AXES = ("x", "y", "z")


# --- float curves (3ds Max float controllers) ---------------------------------------------------

@dataclass(frozen=True)
class ConstantCurve:
    value: float


@dataclass(frozen=True)
class LinearKey:
    time: float
    value: float


@dataclass(frozen=True)
class BezierKey:
    time: float
    value: float
    in_tangent: Optional[float] = None   # per frame; None: the exporter did not give it
    out_tangent: Optional[float] = None
    in_tangent_type: str = "auto"
    out_tangent_type: str = "auto"
    in_tangent_length: Optional[float] = None  # None: 1/3
    out_tangent_length: Optional[float] = None
    free_handle: bool = False
    constant_velocity: bool = False


@dataclass(frozen=True)
class TCBKey:
    time: float
    value: float
    tension: float = 25.0
    continuity: float = 25.0
    bias: float = 25.0
    ease_to: float = 0.0
    ease_from: float = 0.0


@dataclass(frozen=True)
class KeyedCurve:
    """A linear, bezier or TCB float controller with its out-of-range types."""
    type: str  # "linear" | "bezier" | "tcb"
    keys: Tuple[Union[LinearKey, BezierKey, TCBKey], ...]
    ort_before: str = "constant"
    ort_after: str = "constant"
    range: Optional[Tuple[float, float]] = None  # None: first to last key


@dataclass(frozen=True)
class SampledCurve:
    start: float
    step: float
    values: Tuple[float, ...]


Curve = Union[ConstantCurve, KeyedCurve, SampledCurve]


# --- shapes ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Knot:
    point: Vec3
    in_: Vec3
    out: Vec3
    segment: str = "curve"  # type of the segment that starts at this knot: "curve" | "line"
    type: Optional[str] = None  # informational only


@dataclass(frozen=True)
class Spline:
    knots: Tuple[Knot, ...]
    closed: bool = False


@dataclass(frozen=True)
class SampledMatrices:
    start: float
    step: float
    matrices: Tuple[Matrix3, ...]


@dataclass(frozen=True)
class Shape:
    name: str
    splines: Tuple[Spline, ...]
    transform: Union[Matrix3, SampledMatrices] = IDENTITY_MATRIX3


# --- objects --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PathTarget:
    shape: str
    weight: Curve = ConstantCurve(50.0)


@dataclass(frozen=True)
class PathConstraint:
    paths: Tuple[PathTarget, ...]
    percent: Curve
    follow: bool = False
    bank: bool = False
    bank_amount: Curve = ConstantCurve(0.5)
    smoothness: Curve = ConstantCurve(0.5)
    allow_upside_down: bool = False
    constant_velocity: bool = True
    loop: bool = True
    relative: bool = False
    relative_offset: Vec3 = (0.0, 0.0, 0.0)
    axis: int = 0  # 0 = x, 1 = y, 2 = z
    flip: bool = False
    base_position: Vec3 = (0.0, 0.0, 0.0)  # where the node is when every weight is 0 (section 5)
    # version 4: the fields the file gave as "anchor" ("relative_offset", "base_position"), still
    # to be solved (semantics 16; their values meanwhile are 0, the solve's "X = 0"). Empty once
    # the reader has solved them: the evaluator never sees an anchored field.
    anchored: Tuple[str, ...] = ()


@dataclass(frozen=True)
class Reference:
    times: Tuple[float, ...]
    transforms: Tuple[Matrix3, ...]
    # version 4, cameras: what 3ds Max itself reported at each time (horizontal fov in degrees,
    # render aspect, manual clipping planes), for ``maxpath verify``; None: not recorded
    fov: Optional[Tuple[float, ...]] = None
    aspect: Optional[Tuple[float, ...]] = None
    near: Optional[Tuple[float, ...]] = None
    far: Optional[Tuple[float, ...]] = None


@dataclass(frozen=True)
class Anchor:
    """An object's world transform as 3ds Max evaluated it (``at time t $obj.transform``), from
    which the reader solves the constants the file gave as "anchor" (version 4, semantics 16).
    ``time`` is in the scene's time unit, like a reference's times."""
    time: float
    transform: Matrix3


@dataclass(frozen=True)
class Solved:
    """A constant solved from an anchor (semantics 16), for ``maxpath info``: the field (a path
    from the object, as in the file), its value and the anchor time it was read off."""
    field: str
    value: Tuple[float, ...]
    anchor_time: float


@dataclass(frozen=True)
class SampledQuaternions:
    """A sampled rotation controller (version 2): sample i at ``start + i * step``."""
    start: float
    step: float
    quaternions: Tuple[Quat, ...]


@dataclass(frozen=True)
class SampledVectors:
    """A sampled scale controller (version 2)."""
    start: float
    step: float
    vectors: Tuple[Vec3, ...]


FOV_TYPES = ("horizontal", "vertical", "diagonal")


@dataclass(frozen=True)
class Camera:
    """A 3ds Max camera's lens (version 2; semantics.md section 11)."""
    fov: "Curve" = ConstantCurve(45.0)   # degrees, animatable
    fov_type: str = "horizontal"
    aspect: float = 1.3333333
    film_width_mm: float = 36.0
    near: Optional[float] = None         # system units, when 3ds Max clips manually
    far: Optional[float] = None
    target_distance: Optional[float] = None


IDENTITY_QUAT: Quat = (0.0, 0.0, 0.0, 1.0)
ALL_INHERITED = (True, True, True)


@dataclass(frozen=True)
class Inherit:
    """Link inheritance (Hierarchy > Link Info > Inherit, semantics 12.3): per world axis, True
    = inherited (checked)."""
    move: Tuple[bool, bool, bool] = ALL_INHERITED
    rotate: Tuple[bool, bool, bool] = ALL_INHERITED
    scale: Tuple[bool, bool, bool] = ALL_INHERITED

    @property
    def everything(self) -> bool:
        return all(self.move) and all(self.rotate) and all(self.scale)


INHERIT_ALL = Inherit()  # the default: every axis inherited


@dataclass(frozen=True)
class VectorCurves:
    """Three float curves (Position XYZ's tracks, version 3): a missing axis is 0."""
    x: Curve = ConstantCurve(0.0)
    y: Curve = ConstantCurve(0.0)
    z: Curve = ConstantCurve(0.0)


# A Point3 value that may be animated (version 3): constant, sampled, or three curves.
VectorSource = Union[Vec3, SampledVectors, VectorCurves]


@dataclass(frozen=True)
class RotationValue:
    """An ordinary rotation controller, by its value (``local_rotation``): a static quaternion
    or sampled quaternions, pre-rotating the matrix the position controller made (section 7)."""
    value: Union[Quat, SampledQuaternions] = IDENTITY_QUAT


@dataclass(frozen=True)
class PositionValue:
    """An ordinary position controller (Position XYZ, Bezier Position...) by its value, relative
    to the parent: it pre-translates the running matrix (semantics 12.1, 14.1)."""
    value: VectorSource = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PositionLayer:
    """One entry of a Position List: a path constraint or a position value, with its weight in
    percent as 3ds Max shows it (semantics 14)."""
    controller: Union[PathConstraint, PositionValue]
    weight: Curve = ConstantCurve(100.0)
    name: Optional[str] = None


@dataclass(frozen=True)
class PositionList:
    """A Position List controller (semantics 14.1): layers evaluated top to bottom."""
    layers: Tuple[PositionLayer, ...]
    average: bool = False


@dataclass(frozen=True)
class LookAtTarget:
    node: str                            # a node's or object's name
    weight: Curve = ConstantCurve(50.0)  # negative reads as 0


@dataclass(frozen=True)
class LookAt:
    """The Look-At constraint (semantics 15.1-15.6), a rotation controller."""
    targets: Tuple[LookAtTarget, ...]
    target_axis: int = 0
    target_axis_flip: bool = False
    upnode: Optional[str] = None         # None: the world
    up_control: str = "axis_alignment"   # or "look_at"
    upnode_axis: int = 2
    source_up_axis: int = 2
    source_up_axis_flip: bool = False
    relative: bool = False               # Keep Initial Offset
    relative_offset: Quat = IDENTITY_QUAT     # O (relative): Rot = O * R_la
    orientation_offset: Quat = IDENTITY_QUAT  # U (not relative): Rot = R_la * U
    # version 4: the offset field given as "anchor", still to be solved (semantics 16.3; its
    # value meanwhile is the identity). Empty once the reader has solved it.
    anchored: Tuple[str, ...] = ()


@dataclass(frozen=True)
class RotationLayer:
    """One entry of a Rotation List: a rotation value or a look-at, with its weight in percent."""
    controller: Union[RotationValue, LookAt]
    weight: Curve = ConstantCurve(100.0)
    name: Optional[str] = None


@dataclass(frozen=True)
class RotationList:
    """A Rotation List controller (semantics 14.2): additive, or pose to pose with Average."""
    layers: Tuple[RotationLayer, ...]
    average: bool = False


# The controllers a constrained object's transform (PRS) can have. Each kind is one module of
# maxpath.controllers, found by the model type (maxpath.controllers.position_kind / rotation_kind).
PositionController = Union[PathConstraint, PositionList, PositionValue]
RotationController = Union[RotationValue, RotationList, LookAt]


@dataclass(frozen=True)
class SceneObject:
    """A constrained node: its transform controller's position and rotation controllers and its
    scale (sections 7 and 9). Versions 1 and 2 objects are a path constraint and a rotation
    value; version 3 adds lists, plain positions and look-ats (sections 12-15)."""
    name: str
    position: PositionController
    rotation: RotationController = RotationValue()
    local_scale: Union[Vec3, SampledVectors] = (1.0, 1.0, 1.0)
    reference: Optional[Reference] = None
    parent: Optional[str] = None         # a node's (or, version 3, an object's) name
    camera: Optional[Camera] = None
    prim_path: Optional[str] = None
    gltf_node: Optional[Union[str, int]] = None  # a node's name, or its index
    inherit: Inherit = INHERIT_ALL
    # version 4: 3ds Max's own world transforms of the object (semantics 16), and the constants
    # solved from them; neither takes part in evaluation (nor in comparing two objects: a solved
    # object equals the one whose file gave the constants)
    anchors: Tuple[Anchor, ...] = field(default=(), compare=False)
    solved: Tuple[Solved, ...] = field(default=(), compare=False)

    @property
    def path_constraint(self) -> Optional[PathConstraint]:
        """The position controller when it is a path constraint (every version 1 and 2 object)."""
        return self.position if isinstance(self.position, PathConstraint) else None

    @property
    def local_rotation(self) -> Union[Quat, SampledQuaternions]:
        """The rotation value (identity when the rotation controller is not a value)."""
        return self.rotation.value if isinstance(self.rotation, RotationValue) else IDENTITY_QUAT

    @property
    def base_position(self) -> Vec3:
        pc = self.path_constraint
        return pc.base_position if pc is not None else (0.0, 0.0, 0.0)

    def path_constraints(self) -> Tuple[PathConstraint, ...]:
        """Every path constraint of the position controller (its own, or a list's layers)."""
        if isinstance(self.position, PathConstraint):
            return (self.position,)
        if isinstance(self.position, PositionList):
            return tuple(layer.controller for layer in self.position.layers
                         if isinstance(layer.controller, PathConstraint))
        return ()

    def shapes(self) -> Tuple[str, ...]:
        """The shapes this object's controllers follow."""
        return tuple(dict.fromkeys(p.shape for pc in self.path_constraints() for p in pc.paths))


@dataclass(frozen=True)
class LookAtController:
    """The legacy LookAt transform controller of Target cameras and lights (semantics 15.7)."""
    target: str
    axis: int = 2
    flip: bool = False
    use_target_as_up: bool = False
    roll: Curve = ConstantCurve(0.0)     # degrees
    position: VectorSource = (0.0, 0.0, 0.0)
    scale: Union[Vec3, SampledVectors] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class Node:
    """A scene node that is not constrained: a parent, an ancestor, a camera, a child.

    Version 2: ``transform`` is its **world** transform, static or sampled (semantics 9), and
    its parent is informational. Version 3 adds **computed** nodes, whose world maxpath
    evaluates: a ``local_transform`` relative to the parent (semantics 12), or the legacy
    ``look_at_controller`` (15.7)."""
    name: str
    parent: Optional[str] = None
    transform: Union[Matrix3, SampledMatrices] = IDENTITY_MATRIX3
    camera: Optional[Camera] = None
    prim_path: Optional[str] = None
    gltf_node: Optional[Union[str, int]] = None  # a node's name, or its index
    local_transform: Optional[Union[Matrix3, SampledMatrices]] = None
    look_at_controller: Optional[LookAtController] = None
    inherit: Inherit = INHERIT_ALL
    reference: Optional[Reference] = None

    @property
    def computed(self) -> bool:
        """maxpath evaluates its world (version 3), rather than reading it from the file."""
        return self.local_transform is not None or self.look_at_controller is not None


@dataclass(frozen=True)
class Units:
    meters_per_unit: float = 0.0254


@dataclass(frozen=True)
class Time:
    fps: float = 30.0
    start: float = 0.0
    end: float = 100.0
    unit: str = "frame"  # "frame" | "tick"


@dataclass(frozen=True)
class Scene:
    shapes: Tuple[Shape, ...]
    objects: Tuple[SceneObject, ...]
    units: Units = Units()
    time: Time = Time()
    source: Mapping[str, object] = field(default_factory=dict)
    version: int = 1
    file: Optional[str] = None  # where it was read from, for messages
    nodes: Tuple[Node, ...] = ()  # version 2: parents, ancestors and cameras

    @cached_property
    def _index(self) -> Tuple[Dict[str, Node], Dict[str, Shape], Dict[str, SceneObject]]:
        """Names to items, built once (a crowd's lookups must not be a linear search each);
        the first of equal names wins, as a search would find it."""
        nodes: Dict[str, Node] = {}
        shapes: Dict[str, Shape] = {}
        objects: Dict[str, SceneObject] = {}
        for n in self.nodes:
            nodes.setdefault(n.name, n)
        for s in self.shapes:
            shapes.setdefault(s.name, s)
        for o in self.objects:
            objects.setdefault(o.name, o)
        return nodes, shapes, objects

    def has_node(self, name: str) -> bool:
        return name in self._index[0]

    def has_object(self, name: str) -> bool:
        return name in self._index[2]

    def node(self, name: str) -> Node:
        return self._index[0][name]

    def shape(self, name: str) -> Shape:
        return self._index[1][name]

    def object(self, name: str) -> SceneObject:
        return self._index[2][name]

    def entity(self, name: str) -> Union[SceneObject, Node]:
        """The object called ``name``, else the node (objects and nodes share one namespace);
        a :class:`~maxpath.errors.UsageError` naming it when the scene has neither."""
        nodes, _, objects = self._index
        found = objects.get(name) or nodes.get(name)
        if found is None:
            known = [o.name for o in self.objects] + [n.name for n in self.nodes]
            raise UsageError(f"{self.file or 'the scene'}: no object or node named {quote(name)} "
                             f"(objects and nodes: {listing(known)})")
        return found

    def computed_names(self) -> List[str]:
        """Every computed entity, in file order: the objects, then the computed nodes."""
        return [o.name for o in self.objects] + [n.name for n in self.nodes if n.computed]

    def select(self, names: Optional[Iterable[str]] = None, option: str = "") -> List[str]:
        """The one validation of the entity names a caller asks for (evaluate's ``objects``, a
        bake's ``BakeOptions.objects``, the command line's ``--object``): the computed entities
        named, each once in the order given, or every one (None). An unknown name is a
        :class:`~maxpath.errors.UsageError` naming it (``option``, e.g. "--object", says which
        option gave it), before any work."""
        if names is None:
            return self.computed_names()
        wanted = list(dict.fromkeys(names))
        known = self.computed_names()
        have = set(known)
        for n in wanted:
            if n not in have:
                what = "object or computed node" if self.version >= 3 else "object"
                where = f"{option}: " if option else ""
                raise UsageError(f"{self.file or 'the scene'}: {where}no {what} named {quote(n)} "
                                 f"(objects: {listing(known)})")
        return wanted

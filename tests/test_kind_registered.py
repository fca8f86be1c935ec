"""A controller kind added from outside the package, exactly as docs/architecture.md ("Where a new
position or rotation controller goes") says: a model dataclass, a kind object and one registration
call, no file of maxpath edited. The kind reads another entity (it follows a node's position), so
the reader checks its target, the scheduler evaluates the target first, ``info`` describes it,
and a cycle through it is refused at load (and, for a scene built in code, by the scheduler)."""
from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

import numpy as np
import pytest

import maxpath
from maxpath.controllers import (ControllerKind, PerMember, Rows, Running, Target, Worlds,
                                 register_position_kind, unregister_kind)
from maxpath.errors import MaxpathError, SceneError
from maxpath.readers import loads_scene
from maxpath.readers.build.fields import Fields, Surroundings, string, vector


@dataclass(frozen=True)
class FollowNode:
    """The model: a position controller that puts the object at another entity's world position
    plus a constant offset (scene units), ``T.t = W_node.t + offset``; the 3x3 is left as it is."""
    node: str
    offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)


class FollowGroup:
    """Compiled: members that follow one node (the group key), each with its own offset."""
    keeps_matrix = False  # the entering matrix is replaced, not read: no parent is looked up
    has_warnings = False

    def __init__(self, specs: Sequence[FollowNode]):
        self.node = specs[0].node
        self.offset = PerMember([s.offset for s in specs])

    def warnings(self, member: int) -> list:
        return []

    def apply(self, rows: Rows, running: Running, worlds: Worlds) -> None:
        running.t = worlds.at(self.node, rows)[:, 3] + self.offset.rows(rows.member)


class FollowNodeKind(ControllerKind[FollowNode]):
    model = FollowNode
    field = "follow_node"
    xml_attributes = {"offset": "vector"}
    reads_entities = True

    def build(self, value: Any, ptr: str, around: Surroundings) -> FollowNode:
        f = Fields(value, ptr, around.ctx, ("node", "offset"), "a follow_node object")
        return FollowNode(f.req("node", string, "a node's or object's name"),
                          f.opt("offset", (0.0, 0.0, 0.0), vector, 3))

    def targets(self, spec: FollowNode) -> Tuple[Target, ...]:
        return (Target("node", spec.node),)

    def group_key(self, spec: FollowNode) -> Optional[Tuple[str, str]]:
        return ("follow", spec.node)

    def compile(self, specs: Sequence[FollowNode], tables: Any) -> FollowGroup:
        return FollowGroup(specs)

    def describe(self, spec: FollowNode) -> str:
        return f"follows {spec.node}"


@pytest.fixture
def follow():
    kind = register_position_kind(FollowNodeKind())
    yield kind
    unregister_kind(kind)


ROAD = {"name": "Road", "splines": [{"knots": [{"point": [0, 0, 0]}, {"point": [100, 0, 0]}]}]}


def scene(objects, nodes=()):
    tree = {"maxpath": 3, "time": {"fps": 30, "start": 0, "end": 10}, "shapes": [ROAD],
            "objects": list(objects), "nodes": list(nodes)}
    return loads_scene(json.dumps(tree).encode(), file="rig.json")


def test_it_evaluates_after_its_target_wherever_the_file_puts_it(follow):
    # the follower comes first in the file: the scheduler still evaluates the car first
    s = scene([{"name": "Dog", "follow_node": {"node": "Car", "offset": [0, 5, 1]}},
               {"name": "Car", "path_constraint": {"paths": [{"shape": "Road"}]}}])
    ev = maxpath.evaluate(s)
    car, dog = ev.motion("Car").positions, ev.motion("Dog").positions
    np.testing.assert_array_equal(car[:, 0], np.linspace(0, 100, 11))  # 0 % to 100 % over frames 0-10
    np.testing.assert_array_equal(dog, car + [0, 5, 1])
    from maxpath.scheduler import Dependencies
    assert Dependencies(s).levels(["Dog", "Car"]) == [["Car"], ["Dog"]]


def test_a_crowd_of_followers_is_one_batch_with_per_member_offsets(follow):
    dogs = [{"name": f"Dog{i}", "follow_node": {"node": "Car", "offset": [i, 0, 0]}} for i in range(3)]
    s = scene(dogs + [{"name": "Car", "path_constraint": {"paths": [{"shape": "Road"}]}}])
    ev = maxpath.evaluate(s, frames=[5])
    assert [ev.motion(f"Dog{i}").positions[0, 0] for i in range(3)] == [50.0, 51.0, 52.0]


def test_its_target_may_be_a_node_given_by_the_file(follow):
    post = {"name": "Post", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [7, 8, 9]]}
    ev = maxpath.evaluate(scene([{"name": "Dog", "follow_node": {"node": "Post"}}], [post]), frames=[0])
    np.testing.assert_array_equal(ev.motion("Dog").positions, [[7, 8, 9]])


def test_the_reader_checks_its_target_and_its_fields(follow):
    with pytest.raises(SceneError, match="no node or object named 'Cat'") as e:
        scene([{"name": "Dog", "follow_node": {"node": "Cat"}}])
    assert e.value.location == "/objects/0/follow_node/node"
    with pytest.raises(SceneError, match="'Dog' reads itself"):
        scene([{"name": "Dog", "follow_node": {"node": "Dog"}}])
    with pytest.raises(SceneError, match="unknown field 'ofset'"):
        scene([{"name": "Dog", "follow_node": {"node": "Dog", "ofset": [0, 0, 0]}}])
    with pytest.raises(SceneError, match="'path_constraint' and 'follow_node' exclude each other"):
        scene([{"name": "Dog", "follow_node": {"node": "Car"},
                "path_constraint": {"paths": [{"shape": "Road"}]}}])


def test_a_cycle_of_two_is_refused_at_load_naming_both(follow):
    with pytest.raises(SceneError, match="form a cycle: (A -> B -> A|B -> A -> B)") as e:
        scene([{"name": "A", "follow_node": {"node": "B"}}, {"name": "B", "follow_node": {"node": "A"}}])
    assert e.value.location.endswith("/follow_node/node")


def test_a_cycle_in_a_scene_built_in_code_is_refused_not_evaluated_forever(follow):
    from dataclasses import replace
    s = scene([{"name": "A", "follow_node": {"node": "B"}}, {"name": "B", "follow_node": {"node": "Car"}},
               {"name": "Car", "path_constraint": {"paths": [{"shape": "Road"}]}}])
    a, b, car = s.objects
    looped = replace(s, objects=(a, replace(b, position=FollowNode("A")), car))
    with pytest.raises(MaxpathError, match="form a cycle: (A -> B -> A|B -> A -> B)"):
        maxpath.evaluate(looped)


def test_xml_types_its_attributes_and_info_describes_it(follow):
    xml = (b'<maxpath version="3"><time fps="30" start="0" end="2"/>'
           b'<shape name="Road"><spline><knot point="0 0 0"/><knot point="100 0 0"/></spline></shape>'
           b'<object name="Car"><path_constraint><path shape="Road"/></path_constraint></object>'
           b'<object name="Dog"><follow_node node="Car" offset="1 2 3"/></object></maxpath>')
    s = loads_scene(xml, file="rig.xml")
    assert s.object("Dog").position == FollowNode("Car", (1.0, 2.0, 3.0))
    from maxpath.info import describe
    dog = next(o for o in describe(s)["objects"] if o["name"] == "Dog")
    assert dog["position"] == "follows Car"


def test_unregistered_the_field_is_unknown_again():
    with pytest.raises(SceneError, match="unknown field 'follow_node'"):
        scene([{"name": "Dog", "follow_node": {"node": "Car"}}])

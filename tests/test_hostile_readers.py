"""Hostile scene text (issue 35, classes 7 and 9): a NaN or Infinity literal is refused at its
line and column; a lone surrogate escape (half a UTF-16 pair: not a character) is refused at its
JSON pointer, whatever string holds it, before any output or message could fail on it."""
from __future__ import annotations

import pytest

from maxpath.errors import SceneError
from maxpath.readers import loads_scene, validate_file

SCENE = ('{"maxpath": 1, "time": {"fps": 30, "start": 0, "end": 10},\n'
         ' "shapes": [{"name": "S", "transform": [[1,0,0],[0,1,0],[0,0,1],[0,0,0]],\n'
         '   "splines": [{"closed": false, "knots": [{"point": [0,0,0]}, {"point": [VALUE,0,0]}]}]}],\n'
         ' "objects": [{"name": NAME, "path_constraint": {"paths": [{"shape": "S"}]}}]}\n')


def text(value="100", name='"Box"'):
    return SCENE.replace("VALUE", value).replace("NAME", name).encode()


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_a_constant_literal_is_refused_at_its_line_and_column(literal):
    with pytest.raises(SceneError) as e:
        loads_scene(text(literal, name='"NaN Infinity"'), file="s.json")  # a string is not a literal
    column = SCENE.splitlines()[2].index("VALUE") + 1
    assert str(e.value) == (f"s.json: line 3, column {column}: {literal} is not a number "
                            "JSON allows (expected a finite number)")


@pytest.mark.parametrize("name, pointer", [('"\\ud800"', "/objects/0/name"),
                                           ('"Box\\udfff001"', "/objects/0/name"),
                                           ('"Box", "\\udbff": 1', "/objects/0/\udbff")])
def test_a_lone_surrogate_is_refused_at_its_pointer(tmp_path, name, pointer):
    with pytest.raises(SceneError) as e:
        loads_scene(text(name=name), file="s.json")
    assert e.value.location == pointer and "lone surrogate" in e.value.message
    path = tmp_path / "s.json"
    path.write_bytes(text(name=name))
    (problem,) = validate_file(str(path))
    assert "lone surrogate" in str(problem)


def test_a_surrogate_pair_is_one_character_and_reads():
    scene = loads_scene(text(name='"Box\\ud83d\\ude00"'), file="s.json")
    assert scene.objects[0].name == "Box\U0001f600"

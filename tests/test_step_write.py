"""The write step (maxpath.pipeline.write): the family's writer, atomically, a failure one line,
a streamed bake read to its end."""
from __future__ import annotations

import numpy as np
import pytest

from maxpath.bakedata import BakeData, BakedNode
from maxpath.errors import OutputError
from maxpath.formats import FORMATS
from maxpath.options import BakeOptions
from maxpath.pipeline import write


def data(stream=False):
    n = BakedNode("O", "object", None, np.zeros((2, 3)), np.tile([0.0, 0, 0, 1], (2, 1)), constant=True)
    d = BakeData(np.array([0.0, 1.0]), 30.0, 1.0, "Y", [] if stream else [n], [])
    if stream:
        d.stream = iter([n])
    return d


def test_the_family_writer_writes_the_nodes(tmp_path):
    out = str(tmp_path / "x.glb")
    write(data(), out, FORMATS["glb"], BakeOptions())
    with open(out, "rb") as f:
        assert f.read(4) == b"glTF"


def test_a_stream_is_read_to_its_end(tmp_path):
    d = data(stream=True)
    write(d, str(tmp_path / "x.usda"), FORMATS["usda"], BakeOptions())
    assert d.stream is None and [n.name for n in d.nodes] == ["O"]


def test_an_os_error_is_one_line_naming_the_output(tmp_path):
    out = str(tmp_path / "missing" / "x.glb")
    with pytest.raises(OutputError, match=r"x\.glb: cannot write"):
        write(data(), out, FORMATS["glb"], BakeOptions())

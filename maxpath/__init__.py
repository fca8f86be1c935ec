"""maxpath: evaluate 3ds Max Path Constraints outside 3ds Max and bake them to USD and glTF.

    >>> from maxpath import load_scene, evaluate
    >>> ev = evaluate(load_scene("samples/aircraft_circuit.json"))
    >>> ev.objects["Plane"].positions.shape
"""
from __future__ import annotations

__version__ = "0.1.0"

from .errors import MaxpathError, SceneError  # noqa: E402
from .evaluate import Evaluation, ObjectMotion, evaluate  # noqa: E402
from .readers import Limits, load_scene, loads_scene  # noqa: E402

__all__ = ["load_scene", "loads_scene", "evaluate", "Evaluation", "ObjectMotion", "Limits",
           "MaxpathError", "SceneError", "__version__"]

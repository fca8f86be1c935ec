"""Build the typed model from a parsed tree (dicts, lists, numbers, strings), validating it.

Both readers produce the same tree shape (the JSON one of ``scene-format.md``), so every rule
and default lives here once, in a module per thing built: :mod:`.fields` (the shared checks),
:mod:`.curves`, :mod:`.shapes`, :mod:`.values` (what objects and nodes share),
:mod:`.controllers`, :mod:`.objects`, :mod:`.nodes`, :mod:`.hierarchy` (the checks across items)
and :mod:`.scene` (the root). Errors carry a JSON pointer; the XML reader maps it to an element
path.
"""
from __future__ import annotations

from .fields import BuildContext, Consequence, join
from .scene import build_scene

__all__ = ["BuildContext", "Consequence", "build_scene", "join"]

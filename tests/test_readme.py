"""The README's CLI reference is the commands' own --help (python tools/update_readme.py)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = os.path.dirname(os.path.dirname(__file__))
sys.path.insert(0, os.path.join(ROOT, "tools"))

import update_readme  # noqa: E402


def test_cli_reference_is_in_step_with_help():
    text = Path(os.path.join(ROOT, "README.md")).read_text(encoding="utf-8")
    assert update_readme.render(text) == text, "run: python tools/update_readme.py"


def test_readme_names_the_two_commands():
    text = Path(os.path.join(ROOT, "README.md")).read_text(encoding="utf-8")
    assert "maxpath bake samples/aircraft_circuit.json -o aircraft_circuit.usda" in text
    assert "bash scripts/test.sh" in text
    ci = Path(os.path.join(ROOT, ".ci", "run")).read_text(encoding="utf-8")
    assert "bash scripts/test.sh" in ci

"""Rewrite the CLI reference in README.md from the commands' --help (tests/test_readme.py
checks that it is in step): python tools/update_readme.py"""
from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

START, END = "<!-- cli-reference:start -->", "<!-- cli-reference:end -->"


def cli_reference() -> str:
    from click.testing import CliRunner

    from maxpath.cli import main
    runner = CliRunner()
    parts = []
    for args in [[]] + [[name] for name in main.commands]:
        out = runner.invoke(main, args + ["--help"], prog_name="maxpath").output
        title = "maxpath" if not args else f"maxpath {args[0]}"
        parts.append(f"### `{title}`\n\n```text\n{out.rstrip()}\n```\n")
    return "\n".join(parts)


def render(readme: str) -> str:
    head, rest = readme.split(START, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{START}\n\n{cli_reference()}\n{END}{tail}"


def main():
    path = os.path.join(ROOT, "README.md")
    text = Path(path).read_text(encoding="utf-8")
    new = render(text)
    if new != text:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(new)
        print("README.md updated")


if __name__ == "__main__":
    main()

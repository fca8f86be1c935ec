"""The page's script as the build made it: where it is, and the digest of the sources it was made
from. No imports beyond the standard library: ``setup.py`` loads this file on its own."""
from __future__ import annotations

import hashlib
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ASSETS = os.path.join(HERE, "assets")
SCRIPT = "viewer.js"
LICENSES = "LICENSES.txt"


def inputs_digest(viewer_dir: str) -> str:
    """SHA-256 over the files the bundle is built from (the lockfile, the build script, the
    page's sources): written in the bundle's first line by the build."""
    h = hashlib.sha256()
    src = os.path.join(viewer_dir, "src")
    names = ["package-lock.json", "build.mjs"] + [f"src/{f}" for f in sorted(os.listdir(src))]
    for name in names:
        h.update(name.encode() + b"\0")
        with open(os.path.join(viewer_dir, name), "rb") as fh:
            h.update(fh.read())
        h.update(b"\0")
    return h.hexdigest()


def built_digest(assets: str = ASSETS) -> str:
    """The digest in the first line of the built bundle ('' when there is none)."""
    try:
        with open(os.path.join(assets, SCRIPT), encoding="utf-8") as fh:
            first = fh.readline()
    except OSError:
        return ""
    parts = first.split()
    return parts[3] if len(parts) > 3 and first.startswith("/* maxpath view ") else ""

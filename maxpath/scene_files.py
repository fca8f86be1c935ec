"""Which files are scenes: the files given, and the scenes under the folders given (``batch``,
``validate`` and ``verify`` take folders)."""
from __future__ import annotations

import fnmatch
import os
from typing import List, Sequence

DEFAULT_GLOBS = ("*.json", "*.xml")
SELFTEST_MANIFEST = "selftest.json"  # written by exporters/3dsmax/tests/maxpath_selftest.ms


def is_selftest_manifest(path: str) -> bool:
    """A self-test folder's manifest (what each case probes) is read by verify, never as a
    scene: batch and validate pass over it."""
    if os.path.basename(path) != SELFTEST_MANIFEST:
        return False
    from .errors import MaxpathError
    from .jsonfiles import read_json_file
    try:
        doc = read_json_file(path, "self-test manifest", limit=16 << 20)
    except MaxpathError:
        return False
    return isinstance(doc, dict) and "maxpath_selftest" in doc and "maxpath" not in doc


def scene_files(sources: Sequence[str], globs: Sequence[str] = DEFAULT_GLOBS) -> List[str]:
    """The files given, and the scenes under the folders given (recursively, sorted)."""
    out = []
    for src in sources:
        if not os.path.isdir(src):
            out.append(src)  # a file (or a missing path: the reader says so)
            continue
        for root, dirs, names in os.walk(src):
            dirs[:] = sorted(d for d in dirs if not d.startswith("."))
            out += [p for p in (os.path.join(root, n) for n in sorted(names)
                                if any(fnmatch.fnmatch(n, g) for g in globs))
                    if not is_selftest_manifest(p)]
    return out

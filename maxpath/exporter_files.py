"""The 3ds Max side shipped with maxpath: where its MAXScript files are, and putting them where
3ds Max finds them (``maxpath exporter path`` and ``maxpath exporter install``).

The files come with the package (the wheel installs them under ``<prefix>/share/maxpath/3dsmax``;
a checkout has them in ``exporters/3dsmax``). 3ds Max reads a user's scripts from its user
directory, on Windows ``%LOCALAPPDATA%\\Autodesk\\3dsMax\\<year> - 64bit\\<language>``: startup
scripts from ``scripts\\startup``, macroScripts from ``usermacros``."""
from __future__ import annotations

import filecmp
import glob
import os
import shutil
import sys
import sysconfig
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional

EXPORTER = "maxpath_export.ms"

# (the file in the exporter folder, where it goes in a 3ds Max user directory)
INSTALLED = (
    (EXPORTER, os.path.join("scripts", "maxpath", EXPORTER)),
    (os.path.join("tests", "maxpath_selftest.ms"),
     os.path.join("scripts", "maxpath", "tests", "maxpath_selftest.ms")),
    ("maxpath_startup.ms", os.path.join("scripts", "startup", "maxpath_startup.ms")),
    ("maxpath_macro.mcr", os.path.join("usermacros", "maxpath-Export.mcr")),
)


def _candidates() -> List[str]:
    here = os.path.dirname(os.path.abspath(__file__))
    found = []
    # the environment's own data folder, then a `pip install --user` one
    for scheme in (sysconfig.get_default_scheme(), sysconfig.get_preferred_scheme("user")):
        found.append(os.path.join(sysconfig.get_path("data", scheme), "share", "maxpath", "3dsmax"))
    found.append(os.path.join(sys.prefix, "share", "maxpath", "3dsmax"))
    found.append(os.path.join(os.path.dirname(here), "exporters", "3dsmax"))  # a checkout
    return found


def exporter_dir() -> Optional[str]:
    """The folder holding maxpath_export.ms (and tests/, the macroScript, the startup script)."""
    for d in _candidates():
        if os.path.isfile(os.path.join(d, EXPORTER)):
            return d
    return None


def max_user_dirs(env: Mapping[str, str] = os.environ) -> List[str]:
    """The 3ds Max user directories of the installed versions, newest first:
    ``%LOCALAPPDATA%\\Autodesk\\3dsMax\\<year> - 64bit\\<language>`` holding ``scripts`` or
    ``usermacros``."""
    local = env.get("LOCALAPPDATA")
    if not local:
        return []
    found = []
    for d in glob.glob(os.path.join(local, "Autodesk", "3dsMax", "* - 64bit", "*")):
        if os.path.isdir(os.path.join(d, "scripts")) or os.path.isdir(os.path.join(d, "usermacros")):
            found.append(d)
    return sorted(found, reverse=True)


@dataclass
class Step:
    source: str
    target: str
    action: str  # "new", "replace", "same", "keep-newer"

    def line(self, dry_run: bool) -> str:
        verb = {"new": ("would write", "wrote"), "replace": ("would replace", "replaced"),
                "same": ("up to date", "up to date"),
                "keep-newer": ("would keep", "kept")}[self.action]
        text = f"{verb[0] if dry_run else verb[1]}: {self.target}"
        if self.action == "keep-newer":
            text += " (it is newer than this maxpath's copy and differs: --force replaces it)"
        return text


def plan(max_dir: str, source_dir: str, force: bool = False) -> List[Step]:
    """What installing into one 3ds Max user directory does, file by file: never replacing a
    file that is newer than maxpath's own and differs from it unless forced."""
    steps = []
    for src_rel, dst_rel in INSTALLED:
        src = os.path.join(source_dir, src_rel)
        dst = os.path.join(max_dir, dst_rel)
        if not os.path.exists(dst):
            action = "new"
        elif filecmp.cmp(src, dst, shallow=False):
            action = "same"
        elif os.path.getmtime(dst) > os.path.getmtime(src) and not force:
            action = "keep-newer"
        else:
            action = "replace"
        steps.append(Step(src, dst, action))
    return steps


def install(steps: List[Step]) -> None:
    for s in steps:
        if s.action in ("new", "replace"):
            os.makedirs(os.path.dirname(s.target), exist_ok=True)
            shutil.copy2(s.source, s.target)


def listing(source_dir: str) -> Dict[str, str]:
    """Each shipped file and its full path."""
    return {src_rel: os.path.join(source_dir, src_rel) for src_rel, _ in INSTALLED}

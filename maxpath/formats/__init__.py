"""Baked-file formats, one package each, registered here by extension.

Each family (``usd``, ``gltf``) is a package whose ``__init__`` declares a
:class:`~maxpath.formats.base.Family` (light: no numpy, no pxr) and whose modules write
(``write``), read back (``read``) and put the motion onto the user's own asset (``over``,
``onto``). ``bake``, ``batch``, ``diff``, ``verify`` and the command line's ``--format`` choices
all read this one table. A new format is a new package and one line in ``FAMILIES``.
"""
from __future__ import annotations

import os
from dataclasses import fields
from typing import Dict, Iterable, Optional, Set

from ..errors import UsageError
from . import gltf, usd
from .base import AssetMode, Family

FAMILIES: Dict[str, Family] = {f.name: f for f in (usd.FAMILY, gltf.FAMILY)}


class Format:
    """One output extension and its family (a plain class: see formats.base)."""
    __slots__ = ("name", "family", "description")

    def __init__(self, name: str, family: Family, description: str):
        self.name = name              # the extension without its dot
        self.family = family
        self.description = description

    def writer(self):
        return self.family.writer()


FORMATS: Dict[str, Format] = {ext: Format(ext, fam, desc) for fam in FAMILIES.values()
                              for ext, desc in fam.formats}

# read-only extensions (files other tools wrote) and the family that reads them
READ_ONLY = {"usd": usd.FAMILY}


def format_for(path: str, override: Optional[str] = None) -> Format:
    """The format of an output path; an explicit ``override`` must agree with the extension."""
    ext = os.path.splitext(path)[1].lstrip(".").lower()
    if override is not None:
        override = override.lower()
        if override not in FORMATS:
            raise UsageError(f"--format: unknown format {override!r} (expected one of: "
                             f"{', '.join(FORMATS)})")
        if ext and ext in FORMATS and FORMATS[ext].name != override:
            raise UsageError(f"{path}: --format {override} contradicts the extension .{ext}")
        return FORMATS[override]
    if ext not in FORMATS:
        raise UsageError(f"{path}: cannot tell the output format from the extension "
                         f"(expected one of: {', '.join('.' + f for f in FORMATS)}; or use --format)")
    return FORMATS[ext]


def reader_for(path: str):
    """The module that reads a baked file back (``read_tracks``), or None for a scene file."""
    ext = os.path.splitext(path)[1].lstrip(".").lower()
    if ext in FORMATS:
        return FORMATS[ext].family.reader()
    if ext in READ_ONLY:
        return READ_ONLY[ext].reader()
    return None


def asset_mode(name: str) -> AssetMode:
    """The family and asset mode called ``name`` ("over", "onto")."""
    for fam in FAMILIES.values():
        if fam.asset_mode is not None and fam.asset_mode.name == name:
            return fam.asset_mode
    raise KeyError(name)


def family_of_mode(mode: AssetMode) -> Family:
    return next(f for f in FAMILIES.values() if f.asset_mode is mode)


# --- the options contract: every option applies to the output and mode, or is refused ---------

def _flag(instance, name: str) -> str:
    """The flag as the user wrote it: ``--no-embed`` for embed=False."""
    for f in fields(instance):
        if f.name == name:
            flags = f.metadata.get("cli", f"--{name.replace('_', '-')}").split("/")
            value = getattr(instance, name)
            return flags[1] if len(flags) == 2 and value is False else flags[0]
    return f"--{name.replace('_', '-')}"


def _changed(instance) -> Set[str]:
    return {f.name for f in fields(instance) if getattr(instance, f.name) != f.default}


def check_options(fmt: Format, options, mode: Optional[AssetMode] = None,
                  given: Optional[Iterable[str]] = None) -> None:
    """Refuse (one line, :class:`UsageError`) any option that does not apply to this output and
    mode. ``given``: the option fields the user named (the command line knows); without it, the
    fields that differ from their defaults."""
    given_set = None if given is None else set(given)
    target = f"{mode.name} mode (--{mode.name})" if mode else f".{fmt.name} outputs"
    for fam in FAMILIES.values():
        opts = options.for_format(fam.options)
        named = _changed(opts) if given_set is None else {f.name for f in fields(opts)} & given_set
        if fam is fmt.family:
            accepted = set(mode.accepts) if mode else {f.name for f in fields(opts)}
            accepted -= {k for k, exts in fam.only_for if fmt.name not in exts}
        else:
            accepted = set()
        for name in sorted(named - accepted):
            exts = dict(fam.only_for).get(name)
            if fam is not fmt.family or (not mode and not exts):
                where = fam.title
            elif exts and fmt.name not in exts:
                where = ", ".join(f".{e}" for e in exts) + " outputs"
            else:
                where = f"{fam.title} without --{mode.name}" if mode else fam.title
            raise UsageError(f"{_flag(opts, name)} applies to {where}, not to {target}")
    for fam in FAMILIES.values():  # the other families' asset modes
        m = fam.asset_mode
        if m is None or m is mode:
            continue
        opts = options.for_format(m.options)
        named = _changed(opts) if given_set is None else {f.name for f in fields(opts)} & given_set
        for name in sorted(named):
            raise UsageError(f"{_flag(opts, name)} applies to --{m.name}, not to {target}")
    if mode is not None and not options.paths:
        raise UsageError(f"--no-paths: {target} writes no path shapes (only the motion)")
    if mode is not None and mode.contradictions is not None:
        problem = mode.contradictions(fmt.name, options.for_format(mode.options))
        if problem:
            raise UsageError(problem)


__all__ = ["AssetMode", "Family", "FAMILIES", "Format", "FORMATS", "READ_ONLY", "format_for",
           "reader_for", "asset_mode", "family_of_mode", "check_options"]

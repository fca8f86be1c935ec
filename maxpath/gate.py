"""``-W`` / ``--fail-on``: which warnings fail a scene, decided here for every command (bake,
batch and any other that takes the flags), the scene's load warnings included."""
from __future__ import annotations

from typing import Callable, Optional, Sequence, Tuple

from .diagnostics import Diagnostic, in_file, selected
from .errors import MaxpathError

# A bake's check before it writes (``pipeline.bake``'s ``check``): raises to write nothing.
WarningCheck = Callable[[Sequence[Diagnostic]], None]


def failing_codes(warnings_as_errors: bool, fail_on: Sequence[str] = ()) -> Tuple[str, ...]:
    """``-W`` and ``--fail-on`` as the code patterns that fail a scene (none: warnings never do)."""
    return ("*",) if warnings_as_errors else tuple(fail_on)


def refuse_warnings(diagnostics: Sequence[Diagnostic], codes: Sequence[str], source: Optional[str]) -> None:
    """The one rule of ``-W`` / ``--fail-on``, for every command: when any of ``diagnostics``
    (the scene's load warnings included) matches ``codes``, the scene ``source`` fails with a
    MaxpathError naming the count and the first, and nothing is written."""
    if not codes:
        return
    bad = selected(in_file(diagnostics, source), codes)
    if bad:
        first = bad[0].text(with_file=bad[0].file != source)
        raise MaxpathError(f"{source}: {len(bad)} warning(s) with --warnings-as-errors; the first: {first}")


def warning_check(codes: Sequence[str], source: Optional[str],
                  loaded: Sequence[Diagnostic] = ()) -> Optional[WarningCheck]:
    """The check a bake of ``source`` runs before writing: :func:`refuse_warnings` on the
    scene's load warnings (``loaded``) and the bake's own. None when no code fails a scene."""
    if not codes:
        return None

    def check(found: Sequence[Diagnostic]) -> None:
        refuse_warnings(list(loaded) + list(found), codes, source)
    return check

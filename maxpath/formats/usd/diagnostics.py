"""USD's own diagnostics (a missing sublayer or reference, an unknown file format) as maxpath's
one-line warnings, instead of pxr's multi-line C++ reports on stderr."""
from __future__ import annotations

import contextlib
import os
from typing import Iterator, List

from pxr import UsdUtils

from ...diagnostics import Diagnostic

LONGEST = 300  # characters of one warning: USD's paths can make a report of kilobytes


@contextlib.contextmanager
def captured(into: List[Diagnostic], file: str) -> Iterator[None]:
    """While active, USD's warnings and status messages are collected into ``into`` (one line
    each, the same text once) rather than printed; pxr prints nothing while a delegate is set."""
    delegate = UsdUtils.CoalescingDiagnosticDelegate()
    try:
        yield
    finally:
        seen = {d.message for d in into}
        for d in delegate.TakeUncoalescedDiagnostics():
            text = " ".join(str(d.commentary).split())
            if len(text) > LONGEST:
                text = text[:LONGEST - 3] + "..."
            message = f"USD: {text}"
            if message not in seen:
                seen.add(message)
                into.append(Diagnostic("usd-warning", message, file=file))
        del delegate


def tf_detail(error: BaseException, tmp: str, target: str) -> str:
    """The first message of a Tf error, without its C++ location, naming the target."""
    first = str(error).strip().splitlines()[0].split(" : ", 1)[-1].strip().strip("'")
    return first.replace(tmp, os.path.basename(target))

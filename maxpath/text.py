"""Wording shared by the messages: counts with the right plural ("1 object", "2 objects")."""
from __future__ import annotations

from typing import Optional


def plural(n: int, word: str, many: Optional[str] = None) -> str:
    """``plural(1, "warning")`` -> "1 warning"; ``plural(3, "warning")`` -> "3 warnings"."""
    return f"{n} {word if n == 1 else (many or word + 's')}"

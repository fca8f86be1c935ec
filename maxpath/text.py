"""Wording shared by the messages: counts with the right plural ("1 object", "2 objects"), names
quoted with escapes and a length cap, lists of bounded length ("a, b, c and 99,997 more").

Every message that quotes a user's name (an object, a node, a shape, a file's member) or lists
members goes through :func:`quote`, :func:`shown` or :func:`listing`, so that every message is
one line of bounded length whatever the names hold (newlines, lone surrogates, a million
characters).
"""
from __future__ import annotations

import itertools
from typing import Any, Callable, Iterable, Optional

MAX_NAME = 80    # characters of a name a message quotes (the rest is counted, not shown)
MAX_LISTED = 12  # members a message lists (the rest is counted)


def plural(n: int, word: str, many: Optional[str] = None) -> str:
    """``plural(1, "warning")`` -> "1 warning"; ``plural(3, "warning")`` -> "3 warnings"."""
    return f"{n} {word if n == 1 else (many or word + 's')}"


def _plain(name: str) -> bool:
    return 0 < len(name) <= MAX_NAME and name.isprintable() and name.strip() == name


def quote(name: object) -> str:
    """A name in quotes, as ``repr`` writes it (``'Box001'``): every control character, line
    break and lone surrogate escaped, and at most ``MAX_NAME`` characters of it, the rest
    counted (``'xxxx…' (1,000,000 characters)``). Not a string: its repr, capped the same."""
    if not isinstance(name, str):
        name = repr(name)
        return name if len(name) <= MAX_NAME else name[:MAX_NAME] + f"... ({len(name):,} characters)"
    if len(name) <= MAX_NAME:
        return repr(name)
    return repr(name[:MAX_NAME]) + f"... ({len(name):,} characters)"


def shown(name: str) -> str:
    """A name where messages show it bare (an entity before a colon, a table's cell): itself
    when it is printable, short and neither empty nor padded with spaces, else quoted
    (:func:`quote`)."""
    return name if isinstance(name, str) and _plain(name) else quote(name)


def listing(items: Iterable, count: Optional[int] = None, limit: int = MAX_LISTED,
            show: Callable[[Any], str] = shown, sep: str = ", ") -> str:
    """At most ``limit`` items, each through ``show``, then how many more: "a, b, c and 99,997
    more" ("none" when there are none). ``count``: how many there are, when ``items`` yields
    only some of them (never materialise what can be counted); the items are read no further
    than ``limit`` then, and counted (not kept) otherwise."""
    it = iter(items)
    first = [show(x) for x in itertools.islice(it, limit)]
    if count is None:
        count = len(first) + sum(1 for _ in it)
    if not first:
        return "none"
    if count <= len(first):
        return sep.join(first)
    return sep.join(first) + f" and {count - len(first):,} more"


MAX_LINE = 2000  # characters of a message line (the longest a message can be, names capped)


def one_line(message: str, limit: int = MAX_LINE) -> str:
    """A message as one printable line of at most ``limit`` characters: line breaks and other
    control characters escaped (a message built from a name the quoting missed), and the
    middle of an overlong line elided. The last rule before a message reaches the user."""
    if not message.isprintable():
        message = "".join(c if c.isprintable() else (repr(c)[1:-1] if c != "\t" else " ") for c in message)
    if len(message) > limit:
        keep = (limit - 40) // 2
        message = f"{message[:keep]} ... ({len(message) - 2 * keep:,} characters) ... {message[-keep:]}"
    return message


def json_type(v: Any) -> str:
    """What a parsed JSON (or XML tree) value is, in a message's words: "null", "a boolean",
    "a number", "a string", "an array", "an object" (else the Python type's name)."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, list):
        return "an array"
    if isinstance(v, dict):
        return "an object"
    return type(v).__name__

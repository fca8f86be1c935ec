"""The checks across items (semantics 13): names, parents and the other dependencies resolve, no
cycle, no chain deeper than the limit. What an item reads besides its parent is what its
controllers' kinds say (:func:`maxpath.entity_groups.reads`), so that a kind added from outside is
checked as maxpath's own are."""
from __future__ import annotations

from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from ...entity_groups import reads, reads_others
from ...errors import SceneError
from ...text import listing, quote, shown
from .fields import Consequence, join, unique

Item = Any  # a SceneObject or a Node, built (None where it failed to build: validate mode)


def dependencies(item: Item) -> List[Tuple[str, str]]:
    """(field, name) of every entity an item's evaluation reads besides its parent (section 13),
    the field a JSON pointer below the item."""
    if not reads_others(item):
        return []
    return [(t.field, t.name) for t in reads(item)]


CYCLE_SHOWN = 12  # members of a cycle named in its error (a 100,000-node cycle is not one line of 1 MB)


def _cycle_text(cycle: List[str]) -> str:
    """The members of a cycle, each as messages show names (text.shown), at most CYCLE_SHOWN."""
    if len(cycle) <= CYCLE_SHOWN + 1:
        return " -> ".join(map(shown, cycle))
    head, tail = cycle[:CYCLE_SHOWN // 2], cycle[-CYCLE_SHOWN // 2:]
    return (" -> ".join(map(shown, head)) + f" -> ... ({len(cycle) - CYCLE_SHOWN:,} more) -> "
            + " -> ".join(map(shown, tail)))


class _Names:
    """The names items may refer to: nodes and (version 3) objects, which share one namespace."""

    def __init__(self, nodes: Sequence[Item], objects: Sequence[Item], ptr_objects: str, version: int,
                 failed: Optional[set] = None):
        self.failed = failed or set()  # items that did not build (validate mode): their problems said
        self.nodes = {n.name: i for i, n in enumerate(nodes) if n is not None}
        self.objects: Dict[str, int] = {}
        for i, o in enumerate(objects):
            if o is not None and o.name in self.nodes:
                raise SceneError(f"{quote(o.name)} names both a node and an object (they share one "
                                 "namespace)", join(join(ptr_objects, i), "name"))
            if o is not None:
                self.objects[o.name] = i
        self.version = version

    def check(self, name: str, at: str, what: str) -> None:
        if name in self.objects:
            if self.version < 3:
                raise SceneError(f"{what} {quote(name)} is a constrained object: that needs format "
                                 "version 3 (declare \"maxpath\": 3)", at)
        elif name in self.failed and name not in self.nodes:
            raise Consequence(f"{quote(name)} has problems", at)
        elif name not in self.nodes:
            what = "node or object" if self.version >= 3 else "node"
            known = listing(sorted(self.nodes), limit=CYCLE_SHOWN)
            raise SceneError(f"no {what} named {quote(name)} (nodes: {known})", at)


def _check_references(items: Sequence[Tuple[Item, str]], names: _Names) -> None:
    """Every parent and every entity a controller reads exists, and is not the item itself."""
    for item, ptr in items:
        if item.parent is not None:
            at = join(ptr, "parent")
            names.check(item.parent, at, "parent")
            if item.parent == item.name:
                raise SceneError(f"{quote(item.name)} is its own parent (a cycle)", at)
        if not reads_others(item):
            continue
        for target in reads(item):
            at = ptr + "/" + target.field
            names.check(target.name, at, "target")
            if target.name == item.name:
                raise SceneError(f"{quote(item.name)} {target.itself}", at)


def _parents(item: Item) -> List[str]:
    return [item.parent] if item.parent else []


def _everything(item: Item) -> List[str]:
    return _parents(item) + [n for _, n in dependencies(item)]


def _refuse_cycles(items: Sequence[Tuple[Item, str]], deps_of: Callable[[Item], Iterable[str]],
                   what: str) -> None:
    """A cycle along ``deps_of`` is refused, naming its members, at the first member's field that
    names the second. Depth first, each item once."""
    item_of = {item.name: item for item, _ in items}
    ptr_of = {item.name: ptr for item, ptr in items}
    state: Dict[str, int] = {}
    for start, _ in items:
        if start.name in state:
            continue
        stack = [(start.name, iter(deps_of(start)))]
        path = [start.name]
        state[start.name] = 1
        while stack:
            name, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[name] = 2
                stack.pop()
                path.pop()
                continue
            if nxt not in item_of:
                continue
            if state.get(nxt) == 1:
                cycle = path[path.index(nxt):] + [nxt]
                first = item_of[cycle[0]]
                field = "parent" if first.parent == cycle[1] else next(
                    fp for fp, n in dependencies(first) if n == cycle[1])
                raise SceneError(f"{what}: {_cycle_text(cycle)}", ptr_of[cycle[0]] + "/" + field)
            if nxt not in state:
                state[nxt] = 1
                path.append(nxt)
                stack.append((nxt, iter(deps_of(item_of[nxt]))))


def _check_depth(items: Sequence[Tuple[Item, str]], max_depth: int) -> None:
    """Levels of parents, memoized along each chain (no cycle is left)."""
    depth: Dict[str, int] = {}
    parent_of = {item.name: item.parent for item, _ in items}
    for item, ptr in items:
        chain = []
        up: Optional[str] = item.name
        while up is not None and up not in depth and up in parent_of:
            chain.append(up)
            up = parent_of[up]
        base = depth.get(up, -1) if up is not None else -1
        for k, member in enumerate(reversed(chain)):
            depth[member] = base + 1 + k
        if depth[item.name] > max_depth:
            raise SceneError(f"{quote(item.name)} is {depth[item.name]:,} levels of parents deep, over the "
                             f"limit of {max_depth:,} (raise it with --max-depth: USD and glTF tools "
                             "slow down sharply on deeper chains)", ptr + "/parent")


def check_hierarchy(nodes: Sequence[Item], objects: Sequence[Item], ptr_nodes: str, ptr_objects: str,
                    version: int = 2, max_depth: int = 1000, failed: Iterable[str] = ()) -> bool:
    """Parents and the other dependencies name nodes or (version 3) objects, names are shared by
    nodes and objects, the parent links form a forest no deeper than ``max_depth`` levels and the
    dependencies have no cycle (semantics 13). Linear in the number of items, however they are
    ordered in the file."""
    unique(nodes, ptr_nodes, "node")
    names = _Names(nodes, objects, ptr_objects, version, set(failed))
    items = [(n, join(ptr_nodes, i)) for i, n in enumerate(nodes) if n is not None] \
        + [(o, join(ptr_objects, i)) for i, o in enumerate(objects) if o is not None]
    _check_references(items, names)
    # cycles: along parents only (a forest), then along every dependency (section 13)
    _refuse_cycles(items, _parents, "the parent links form a cycle")
    _refuse_cycles(items, _everything, "the dependencies (parents, look-at targets, upnodes and "
                   "whatever else a controller reads) form a cycle")
    _check_depth(items, max_depth)
    return True

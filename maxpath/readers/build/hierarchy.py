"""The checks across items (semantics 13): names, parents and the other dependencies resolve, no cycle,
no chain deeper than the limit."""
from __future__ import annotations

from typing import Dict, List, Optional, Tuple

from ...errors import SceneError
from ...text import listing, quote, shown
from ...model import LookAt, RotationList, SceneObject
from .fields import join, unique


def dependencies(item) -> List[Tuple[str, str]]:
    """(field, name) of every entity an item's evaluation reads besides its parent (section 13):
    look-at targets and upnodes, a legacy look-at's target."""
    out: List[Tuple[str, str]] = []
    looks = []
    if isinstance(item, SceneObject):
        if isinstance(item.rotation, LookAt):
            looks.append(("look_at", item.rotation))
        elif isinstance(item.rotation, RotationList):
            looks += [(f"rotation_list/layers/{i}/look_at", layer.controller)
                      for i, layer in enumerate(item.rotation.layers) if isinstance(layer.controller, LookAt)]
    elif item.look_at_controller is not None:
        out.append(("look_at_controller/target", item.look_at_controller.target))
    for where, la in looks:
        out += [(f"{where}/targets/{i}/node", t.node) for i, t in enumerate(la.targets)]
        if la.upnode is not None:
            out.append((f"{where}/upnode", la.upnode))
    return out


CYCLE_SHOWN = 12  # members of a cycle named in its error (a 100,000-node cycle is not one line of 1 MB)


def _cycle_text(cycle: List[str]) -> str:
    """The members of a cycle, each as messages show names (text.shown), at most CYCLE_SHOWN."""
    if len(cycle) <= CYCLE_SHOWN + 1:
        return " -> ".join(map(shown, cycle))
    head, tail = cycle[:CYCLE_SHOWN // 2], cycle[-CYCLE_SHOWN // 2:]
    return (" -> ".join(map(shown, head)) + f" -> ... ({len(cycle) - CYCLE_SHOWN:,} more) -> "
            + " -> ".join(map(shown, tail)))


def check_hierarchy(nodes, objects, ptr_nodes: str, ptr_objects: str, version: int = 2,
               max_depth: int = 1000):
    """Parents and the other dependencies name nodes or (version 3) objects, names are shared by
    nodes and objects, the parent links form a forest no deeper than ``max_depth`` levels and the
    dependencies have no cycle (semantics 13). Linear in the number of items, however they are
    ordered in the file."""
    unique(nodes, ptr_nodes, "node")
    by_name = {n.name: i for i, n in enumerate(nodes) if n is not None}
    object_names = {}
    for i, o in enumerate(objects):
        if o is not None and o.name in by_name:
            raise SceneError(f"{quote(o.name)} names both a node and an object (they share one namespace)",
                             join(join(ptr_objects, i), "name"))
        if o is not None:
            object_names[o.name] = i
    items = [(n, join(ptr_nodes, i)) for i, n in enumerate(nodes) if n is not None] \
        + [(o, join(ptr_objects, i)) for i, o in enumerate(objects) if o is not None]
    ptr_of = {item.name: ptr for item, ptr in items}

    def check_name(owner, name, at, what):
        if name in object_names:
            if version < 3:
                raise SceneError(f"{what} {quote(name)} is a constrained object: that needs format "
                                 "version 3 (declare \"maxpath\": 3)", at)
        elif name not in by_name:
            known = listing(sorted(by_name), limit=CYCLE_SHOWN)
            raise SceneError(f"no node or object named {quote(name)} (nodes: {known})"
                             if version >= 3 else f"no node named {quote(name)} (nodes: {known})", at)

    for item, ptr in items:
        if item.parent is not None:
            at = join(ptr, "parent")
            check_name(item.name, item.parent, at, "parent")
            if item.parent == item.name:
                raise SceneError(f"{quote(item.name)} is its own parent (a cycle)", at)
        for field_path, name in dependencies(item):
            at = ptr + "/" + field_path
            check_name(item.name, name, at, "target")
            if name == item.name:
                raise SceneError(f"{quote(item.name)} looks at itself (3ds Max refuses that)", at)
    # cycles: along parents only (a forest), then along every dependency (section 13)
    for deps_of, what in ((lambda it: [it.parent] if it.parent else [], "the parent links form a cycle"),
                          (lambda it: ([it.parent] if it.parent else []) + [n for _, n in dependencies(it)],
                           "the dependencies (parents, look-at targets, upnodes) form a cycle")):
        item_of = {item.name: item for item, _ in items}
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
    # depth: levels of parents, memoized along each chain (no cycle is left)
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

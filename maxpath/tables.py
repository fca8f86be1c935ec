"""What the entities of a scene share, prepared once per scene and timebase.

A shape's path curve (section 4's segment controls, polylines and arc lengths) is the same for
every object that follows it, and a version 2 node's world transform (section 9's samples) is the
same for every child, every chunk of frames and the writer that bakes the node: each is built on
first use and kept. Numpy only.
"""
from __future__ import annotations

import threading
from typing import Dict, Tuple

from .sampled_tracks import NodeTransform
from .model import Scene
from .spline import PathCurve
from .timebase import Timebase


class SceneTables:
    """Path curves per (shape, constant velocity) and version 2 nodes' world transforms."""

    def __init__(self, scene: Scene, timebase: Timebase):
        self.scene, self.timebase = scene, timebase
        self._paths: Dict[Tuple[str, bool], PathCurve] = {}
        self._nodes: Dict[str, NodeTransform] = {}
        self._lock = threading.Lock()  # batches are evaluated on threads

    def path(self, shape: str, constant_velocity: bool) -> PathCurve:
        key = (shape, constant_velocity)
        with self._lock:
            curve = self._paths.get(key)
            if curve is None:
                curve = self._paths[key] = PathCurve(self.scene.shape(shape), constant_velocity,
                                                     self.timebase)
            return curve

    def node_world(self, name: str) -> NodeTransform:
        """W_n(t) of a node whose world transform the file gives (version 2, section 9)."""
        with self._lock:
            transform = self._nodes.get(name)
            if transform is None:
                transform = self._nodes[name] = NodeTransform(self.scene.node(name).transform,
                                                              self.timebase, name)
            return transform

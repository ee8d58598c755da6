"""Probabilistic roadmap (paper 5.4.2, 6.2): the free space of a city map as a graph, queried by Dijkstra.

Nodes are drawn uniformly in the map bounds and kept where they are at least ``clearance`` from every
building; each is joined to its ``k`` nearest neighbours when the straight edge keeps that clearance too
(checked every ``check_step`` metres along it, a spacing well below the clearance). The roadmap depends
on the map and these settings only, so it is built once and cached on disk under a hash of them. A query
joins the start and the goal to their nearest visible nodes and runs networkx's Dijkstra on edge length.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import networkx as nx
import numpy as np
from scipy.spatial import cKDTree

from uav_sim_node.city import City

DEFAULT_CACHE = Path.home() / ".cache" / "uav_risk" / "prm"


@dataclass(frozen=True)
class RoadmapConfig:
    nodes: int = 1000
    neighbours: int = 10          # k
    clearance: float = 2.0        # [m] from any building, nodes and edges
    check_step: float = 0.25      # [m]
    seed: int = 0


def segment_clear(city: City, a: np.ndarray, b: np.ndarray, clearance: float, step: float) -> bool:
    """Whether every point of the segment a-b (x-y) keeps ``clearance`` from every building."""
    n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
    points = a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None]
    return bool(len(city.rectangles) == 0 or city.distance(points).min() >= clearance)


class Roadmap:
    def __init__(self, city: City, config: RoadmapConfig, nodes: np.ndarray, edges: np.ndarray):
        self.city, self.config = city, config
        self.nodes = nodes  # (N, 2)
        self.graph = nx.Graph()
        self.graph.add_nodes_from(range(len(nodes)))
        for i, j in edges:
            self.graph.add_edge(int(i), int(j), weight=float(np.linalg.norm(nodes[i] - nodes[j])))
        self.tree = cKDTree(nodes)

    # -- construction -------------------------------------------------------------------------------------
    @classmethod
    def build(cls, city: City, config: RoadmapConfig = RoadmapConfig()) -> "Roadmap":
        rng = np.random.default_rng(config.seed)
        b = city.bounds
        found: list[np.ndarray] = []
        while sum(len(f) for f in found) < config.nodes:
            xy = np.column_stack([rng.uniform(b[0], b[1], config.nodes), rng.uniform(b[2], b[3], config.nodes)])
            if len(city.rectangles):
                xy = xy[city.distance(xy).min(axis=1) >= config.clearance]
            found.append(xy)
        nodes = np.concatenate(found)[:config.nodes]
        tree = cKDTree(nodes)
        _, near = tree.query(nodes, k=min(config.neighbours + 1, len(nodes)))
        edges = {(min(i, j), max(i, j)) for i, row in enumerate(near) for j in row[1:]}
        edges = np.array(sorted(e for e in edges if segment_clear(city, nodes[e[0]], nodes[e[1]], config.clearance,
                                                                  config.check_step)), dtype=int).reshape(-1, 2)
        return cls(city, config, nodes, edges)

    @classmethod
    def cached(cls, city: City, config: RoadmapConfig = RoadmapConfig(), cache: Path = DEFAULT_CACHE) -> "Roadmap":
        """The roadmap of ``city``, from ``cache`` if it was built before, else built and stored there."""
        key = hashlib.sha256(json.dumps({"rect": city.rectangles.round(6).tolist(), "bounds": city.bounds.tolist(),
                                         "config": asdict(config)}, sort_keys=True).encode()).hexdigest()[:16]
        path = Path(cache) / f"{key}.npz"
        if path.exists():
            data = np.load(path)
            return cls(city, config, data["nodes"], data["edges"])
        roadmap = cls.build(city, config)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        edges = np.array(list(roadmap.graph.edges), dtype=int).reshape(-1, 2)
        np.savez(tmp, nodes=roadmap.nodes, edges=edges)
        tmp.replace(path)
        return roadmap

    # -- queries ------------------------------------------------------------------------------------------
    def _attach(self, graph: nx.Graph, name: str, xy: np.ndarray) -> None:
        _, near = self.tree.query(xy, k=min(self.config.neighbours, len(self.nodes)))
        for j in np.atleast_1d(near):
            if segment_clear(self.city, xy, self.nodes[j], self.config.clearance, self.config.check_step):
                graph.add_edge(name, int(j), weight=float(np.linalg.norm(xy - self.nodes[j])))

    def shortest_path(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        """The shortest roadmap path from ``start`` to ``goal`` (x-y), as points (P, 2), or None."""
        start, goal = np.asarray(start, float)[:2], np.asarray(goal, float)[:2]
        graph = self.graph.copy()
        graph.add_node("start")
        graph.add_node("goal")
        if segment_clear(self.city, start, goal, self.config.clearance, self.config.check_step):
            graph.add_edge("start", "goal", weight=float(np.linalg.norm(goal - start)))
        self._attach(graph, "start", start)
        self._attach(graph, "goal", goal)
        try:
            route = nx.dijkstra_path(graph, "start", "goal")
        except nx.NetworkXNoPath:
            return None
        return np.array([start if r == "start" else goal if r == "goal" else self.nodes[r] for r in route])


def shortcut(city: City, path: np.ndarray, clearance: float, step: float = 0.25) -> np.ndarray:
    """Drop every roadmap node the path can skip in a straight line that keeps ``clearance`` (greedy)."""
    kept, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not segment_clear(city, path[i], path[j], clearance, step):
            j -= 1
        kept.append(path[j])
        i = j
    return np.array(kept)

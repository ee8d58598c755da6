"""Probabilistic roadmap (paper 5.4.2, 6.2): the free space of a city map as a graph, queried by Dijkstra.

Nodes are drawn uniformly in the map bounds and kept where they are at least ``clearance`` from every
building; each is joined to its ``k`` nearest neighbours when the straight edge keeps that clearance too
(checked every ``check_step`` metres along it, a spacing well below the clearance). The roadmap depends
on the map and these settings only, so it is built once and cached on disk under a hash of them. A query
joins the start and the goal to their nearest visible nodes and runs Dijkstra (scipy's, on the roadmap's
sparse adjacency with the start appended as one more row) on edge length, stretched where the edge comes
closer than ``preferred_clearance`` to a building: by the factor
1 + ``clearance_weight`` (c_pref - c) / c_pref for an edge of clearance c. The shortest path may still
run ``clearance`` from a wall where nothing wider exists, but a street's centre is worth a detour of up
to that factor (a vehicle drifting after a fault, on a 3 m GPS, needs the margin).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import networkx as nx
import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from uav_model.city import City
from uav_model.parameters import parameter

DEFAULT_CACHE = Path.home() / ".cache" / "uav_risk" / "prm"


@dataclass(frozen=True)
class RoadmapConfig:
    nodes: int = parameter(1000, "roadmap nodes (paper 6.2)", low=10, high=100000)
    neighbours: int = parameter(10, "k of the k-nearest-neighbour roadmap", low=1, high=100)
    clearance: float = 2.0        # [m] from any building, nodes and edges: the mission's min_clearance
    preferred_clearance: float = parameter(5.0, "edges closer than this to a building cost more", "m", low=0.0,
                                           high=100.0)
    clearance_weight: float = parameter(1.0, "stretch of an edge at the minimum clearance, towards "
                                             "(c_pref - c) / c_pref", low=0.0, high=100.0)
    check_step: float = parameter(0.25, "sampling step of the edge clearance check", "m", low=0.01, high=10.0)
    seed: int = parameter(0, "seed of the roadmap's nodes", low=0, high=2**31 - 1)


def segment_clearance(city: City, a: np.ndarray, b: np.ndarray, step: float) -> float:
    """The smallest distance from the segment a-b (x-y), checked every ``step``, to any building [m]."""
    if len(city.rectangles) == 0:
        return np.inf
    n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
    points = a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None]
    return float(city.distance(points).min())


def segment_clear(city: City, a: np.ndarray, b: np.ndarray, clearance: float, step: float) -> bool:
    """Whether every point of the segment a-b (x-y) keeps ``clearance`` from every building."""
    return segment_clearance(city, a, b, step) >= clearance


class Roadmap:
    def __init__(self, city: City, config: RoadmapConfig, nodes: np.ndarray, edges: np.ndarray,
                 clearances: np.ndarray):
        self.city, self.config = city, config
        self.nodes = nodes  # (N, 2)
        i, j = np.asarray(edges, dtype=int).reshape(-1, 2).T
        w = np.array([self._weight(nodes[a], nodes[b], c) for a, b, c in zip(i, j, clearances)])
        self.graph = nx.Graph()
        self.graph.add_nodes_from(range(len(nodes)))
        self.graph.add_edges_from((int(a), int(b), {"weight": float(wab), "clearance": float(c)})
                                  for a, b, wab, c in zip(i, j, w, clearances))
        self._i, self._j, self._w = i, j, w
        self.adjacency = self._adjacency(np.ones(len(w)))
        self.tree = cKDTree(nodes)
        self._preferring: dict[RoadmapConfig, Roadmap] = {}

    def preferring(self, preferred_clearance: float, clearance_weight: float) -> "Roadmap":
        """This roadmap's nodes and edges, their weights stretched by another preference for clearance (one
        built per preference, and kept)."""
        config = dataclasses.replace(self.config, preferred_clearance=preferred_clearance,
                                     clearance_weight=clearance_weight)
        if config == self.config:
            return self
        if config not in self._preferring:
            self._preferring[config] = Roadmap(self.city, config, self.nodes, *self.edges())
        return self._preferring[config]

    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """The edges (E, 2), as node index pairs, and their clearances (E,) [m]."""
        edges = np.array(list(self.graph.edges), dtype=int).reshape(-1, 2)
        return edges, np.array([self.graph.edges[i, j]["clearance"] for i, j in edges])

    def _adjacency(self, stretch: np.ndarray) -> csr_matrix:
        """The sparse adjacency of the edges, each weight times ``stretch`` (E,)."""
        w, n = self._w * stretch, len(self.nodes)
        return csr_matrix((np.r_[w, w], (np.r_[self._i, self._j], np.r_[self._j, self._i])), shape=(n, n))

    def _weight(self, a: np.ndarray, b: np.ndarray, clearance: float) -> float:
        """Length of the edge a-b, stretched for the ``clearance`` it lacks (module docstring)."""
        c, pref = self.config.clearance_weight, self.config.preferred_clearance
        return float(np.linalg.norm(b - a)) * (1.0 + c * max(pref - clearance, 0.0) / pref)

    def _edge(self, a: np.ndarray, b: np.ndarray) -> float | None:
        """The weight of a straight edge a-b that keeps the roadmap's clearance, else None."""
        c = segment_clearance(self.city, a, b, self.config.check_step)
        return self._weight(a, b, c) if c >= self.config.clearance else None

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
        edges = np.array(sorted({(min(i, j), max(i, j)) for i, row in enumerate(near) for j in row[1:]}),
                         dtype=int).reshape(-1, 2)
        clearances = np.array([segment_clearance(city, nodes[i], nodes[j], config.check_step) for i, j in edges])
        keep = clearances >= config.clearance
        return cls(city, config, nodes, edges[keep], clearances[keep])

    @classmethod
    def cached(cls, city: City, config: RoadmapConfig = RoadmapConfig(), cache: Path = DEFAULT_CACHE) -> "Roadmap":
        """The roadmap of ``city``, from ``cache`` if it was built before, else built and stored there."""
        key = hashlib.sha256(json.dumps({"rect": city.rectangles.round(6).tolist(), "bounds": city.bounds.tolist(),
                                         "config": asdict(config)}, sort_keys=True).encode()).hexdigest()[:16]
        path = Path(cache) / f"{key}.npz"
        if path.exists():
            data = np.load(path)
            if "clearances" in data.files:  # else written before edges kept their clearance: built again
                return cls(city, config, data["nodes"], data["edges"], data["clearances"])
        roadmap = cls.build(city, config)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        edges, clearances = roadmap.edges()
        np.savez(tmp, nodes=roadmap.nodes, edges=edges, clearances=clearances)
        tmp.replace(path)
        return roadmap

    # -- queries ------------------------------------------------------------------------------------------
    def _visible(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The nearest nodes a straight edge from ``xy`` reaches with the clearance, and those edges' weights."""
        _, near = self.tree.query(xy, k=min(self.config.neighbours, len(self.nodes)))
        joined = [(int(j), w) for j in np.atleast_1d(near) if (w := self._edge(xy, self.nodes[j])) is not None]
        return np.array([j for j, _ in joined], dtype=int), np.array([w for _, w in joined])

    def _search(self, start: np.ndarray, goal: np.ndarray, adjacency: csr_matrix) -> tuple[float, list[int]]:
        """The least weight from ``start`` to ``goal`` over ``adjacency`` (the roadmap's, or a stretched copy
        of it) and the roadmap nodes of that way (none: straight), or (inf, []) when there is no way."""
        (from_start, w_start), (to_goal, w_goal) = self._visible(start), self._visible(goal)
        if not (len(from_start) and len(to_goal)):
            return np.inf, []
        a, n = adjacency, len(self.nodes)  # the start: row n, with an edge to each node it sees
        augmented = csr_matrix((np.r_[a.data, w_start], np.r_[a.indices, from_start],
                                np.r_[a.indptr, a.indptr[-1] + len(from_start)]), shape=(n + 1, n + 1))
        dist, before = dijkstra(augmented, indices=n, return_predecessors=True)
        total = dist[to_goal] + w_goal
        last = int(np.argmin(total))
        route, j = [], int(to_goal[last])
        while np.isfinite(total[last]) and j != n:
            route.append(j)
            j = int(before[j])
        return float(total[last]), route[::-1]

    def shortest_path(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        """The shortest roadmap path from ``start`` to ``goal`` (x-y), as points (P, 2), or None."""
        start, goal = np.asarray(start, float)[:2], np.asarray(goal, float)[:2]
        direct = self._edge(start, goal)
        best, route = self._search(start, goal, self.adjacency)
        if direct is not None and direct <= best:
            return np.array([start, goal])
        return None if not np.isfinite(best) else np.array([start, *self.nodes[route], goal])

    def alternative_paths(self, start: np.ndarray, goal: np.ndarray, k: int, penalty: float,
                          width: float) -> list[np.ndarray]:
        """Up to ``k`` distinct roadmap paths from ``start`` to ``goal`` (x-y), the shortest first, by the
        penalty method: after each path is found, every edge whose midpoint lies within ``width`` of it is
        stretched by ``penalty``, so that the next search prefers another street over the same one."""
        start, goal = np.asarray(start, float)[:2], np.asarray(goal, float)[:2]
        shortest = self.shortest_path(start, goal)
        if shortest is None:
            return []
        paths = [shortest]
        midpoints = 0.5 * (self.nodes[self._i] + self.nodes[self._j])
        stretch = np.ones(len(self._w))
        for _ in range(2 * k):  # a bounded number of tries: a stretched search may find a path again
            if len(paths) >= k:
                break
            path = paths[-1]
            spacing = max(int(np.ceil(np.linalg.norm(np.diff(path, axis=0), axis=1).sum() / width)), 1) * 4
            along = np.concatenate([a + (b - a) * np.linspace(0.0, 1.0, spacing)[:, None]
                                    for a, b in zip(path[:-1], path[1:])])
            near = cKDTree(along).query(midpoints, distance_upper_bound=width)[0] < width
            stretch[near] *= penalty
            weight, route = self._search(start, goal, self._adjacency(stretch))
            if not np.isfinite(weight):
                break
            found = np.array([start, *self.nodes[route], goal])
            if not any(len(p) == len(found) and np.allclose(p, found) for p in paths):
                paths.append(found)
        return paths

def shortcut(city: City, path: np.ndarray, clearance: float, step: float = 0.25) -> np.ndarray:
    """Drop every roadmap node the path can skip in a straight line (greedy) that keeps ``clearance``, or,
    where the path itself runs closer, the clearance of the legs it replaces."""
    kept, i = [path[0]], 0
    legs = [segment_clearance(city, a, b, step) for a, b in zip(path[:-1], path[1:])]
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not segment_clear(city, path[i], path[j], min(clearance, *legs[i:j]), step):
            j -= 1
        kept.append(path[j])
        i = j
    return np.array(kept)

"""The world of a fleet: every vehicle's :class:`~uav_sim_node.flight.Flight` in one city, and the rule
between them.

Each vehicle is a Flight of its own (its faults, sensors, navigation solution and plans), stepped in
turn at the same physics step; after each step the world applies the collision rule between vehicles
(uav_model.fleet.hull_separation: two hulls that touch end both flights, collided), which no single
Flight can see. A fleet of one is a single Flight: nothing is checked.
"""
from __future__ import annotations

import numpy as np

from uav_model.fleet import Fleet, hull_separation
from uav_model.airframe import VehicleParams

from .flight import Event, Flight


def fleet_seeds(fleet: Fleet, seed: int | None) -> tuple[int, ...]:
    """Each vehicle's noise seed: its scenario's own, or ``seed`` + its index when the run sets one."""
    return tuple(s.seed if seed is None else seed + i for i, s in enumerate(fleet.scenarios))


class World:
    def __init__(self, fleet: Fleet, params: VehicleParams, seeds: tuple[int, ...]):
        self.names, self.seeds = fleet.names, seeds
        self.flights = [Flight(s, params, seed) for s, seed in zip(fleet.scenarios, seeds)]
        self.radius = params.frame.radius
        n = len(self.flights)
        self.min_separation = np.full((n, n), np.inf)  # the closest two hulls came, [i, j] for i < j [m]
        self._pairs = np.triu_indices(n, 1)

    @property
    def done(self) -> bool:
        return all(f.done for f in self.flights)

    @property
    def time(self) -> float:
        """The world's sim time: that of the vehicles still flying (a flight that ended stops its clock) [s]."""
        return max(f.time for f in self.flights)

    def step(self) -> list[list[Event]]:
        """Step every vehicle still flying and apply the rule between them; each vehicle's events of the
        step (a collision between two of them among them)."""
        stepped = [not f.done for f in self.flights]
        for f, go in zip(self.flights, stepped):
            if go:
                f.step()
        self.separate()
        return [list(f.events) if go else [] for f, go in zip(self.flights, stepped)]

    def separations(self, i: int) -> np.ndarray:
        """The closest vehicle ``i``'s hull came to every other vehicle's, in the fleet's order [m]."""
        both = np.minimum(self.min_separation, self.min_separation.T)
        return np.delete(both[i], i)

    def separate(self) -> list[tuple[int, int]]:
        """Apply the collision rule between vehicles after a step; returns the pairs that touched."""
        if len(self.flights) < 2:
            return []
        i, j = self._pairs
        moving = ~np.array([f.done for f in self.flights])
        check = moving[i] | moving[j]  # two vehicles at rest cannot come closer
        i, j = i[check], j[check]
        position = np.array([f.state.position[0] for f in self.flights])
        gap = hull_separation(position[i], position[j], self.radius, self.radius)
        self.min_separation[i, j] = np.minimum(self.min_separation[i, j], gap)
        touched = []
        for a, b, g in zip(i, j, gap):
            if g < 0.0:
                self.flights[a].collide_with(self.names[b], float(g))
                self.flights[b].collide_with(self.names[a], float(g))
                touched.append((int(a), int(b)))
        return touched

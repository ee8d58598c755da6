"""Anytime Differential Evolution, DE/rand/1/bin (Storn & Price 1995), as paper 6.1 uses it.

The objective is evaluated for the whole population at once (one batched prediction of every candidate,
cloud_planner_node.collision_replan), so a generation costs one call. Anytime: the first generation is
timed and the number of generations sized to the time budget (or fixed, for reproducible runs); the search
stops as soon as the best value falls below ``target`` (tau_safe).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from uav_model.mission import THRESHOLD_DEFAULTS

Objective = Callable[[np.ndarray], np.ndarray]  # (P, D) -> (P,)


@dataclass(frozen=True)
class DEConfig:
    population: int = 20
    mutation: float = 0.6      # F
    crossover: float = 0.9     # CR
    target: float = THRESHOLD_DEFAULTS["tau_safe"]  # stop once the best value is below (the planner: the mission's)
    max_generations: int = 30


@dataclass
class DEResult:
    x: np.ndarray
    value: float
    generations: int
    evaluations: int
    seconds: float
    reached_target: bool
    history: list[float] = field(default_factory=list)  # best value after each generation


def differential_evolution(objective: Objective, bounds: np.ndarray, config: DEConfig, rng: np.random.Generator,
                           budget: float = np.inf, x0: np.ndarray | None = None) -> DEResult:
    """Minimise ``objective`` over the box ``bounds`` (D, 2) within ``budget`` seconds of wall time.

    ``budget`` infinite means ``config.max_generations`` generations (reproducible); ``x0``, if given, is
    one member of the first population (the current plan, so the result is never worse than keeping it).
    """
    t0 = time.perf_counter()
    lo, hi = bounds[:, 0], bounds[:, 1]
    p, d = config.population, len(bounds)
    pop = lo + rng.random((p, d)) * (hi - lo)
    if x0 is not None:
        pop[0] = np.clip(x0, lo, hi)
    values = np.asarray(objective(pop), dtype=float)
    first = time.perf_counter() - t0
    generations = config.max_generations
    if np.isfinite(budget):
        generations = int(min(generations, max((budget - first) // max(first, 1e-9), 0)))
    history = [float(values.min())]
    done = 0
    while done < generations and values.min() >= config.target:
        # mutant v = x_r1 + F (x_r2 - x_r3), r1, r2, r3 distinct and not i
        others = np.array([rng.choice(np.delete(np.arange(p), i), 3, replace=False) for i in range(p)])
        mutant = np.clip(pop[others[:, 0]] + config.mutation * (pop[others[:, 1]] - pop[others[:, 2]]), lo, hi)
        cross = rng.random((p, d)) < config.crossover
        cross[np.arange(p), rng.integers(0, d, p)] = True  # at least one gene from the mutant
        trial = np.where(cross, mutant, pop)
        trial_values = np.asarray(objective(trial), dtype=float)
        better = trial_values <= values
        pop[better], values[better] = trial[better], trial_values[better]
        history.append(float(values.min()))
        done += 1
    best = int(values.argmin())
    return DEResult(pop[best].copy(), float(values[best]), done, p * (done + 1), time.perf_counter() - t0,
                    bool(values[best] < config.target), history)

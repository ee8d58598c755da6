"""Anytime Differential Evolution, DE/rand/1/bin (Storn & Price 1995), as paper 6.1 uses it.

The objective is evaluated for the whole population at once (one batched prediction of every candidate,
cloud_planner_node.collision_replan), so a generation costs one call. The search stops as soon as the best
value falls below ``target`` (tau_safe), and after ``max_generations`` (for reproducible runs, with no time
budget). Anytime within a budget of wall time: before each generation the clock is read, and the search
goes on only while the slowest generation so far, and the ``reserve`` generations' time kept for what
follows the search, still fit in what is left. A machine that slows down halfway (the cloud's host under
load) shortens the search instead of running it past its budget; the best member so far is the answer.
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
                           budget: float = np.inf, x0: np.ndarray | None = None, reserve: int = 0,
                           clock: Callable[[], float] = time.perf_counter) -> DEResult:
    """Minimise ``objective`` over the box ``bounds`` (D, 2) within ``budget`` seconds of wall time on
    ``clock``, keeping ``reserve`` generations' time of it for what follows (module docstring).

    ``budget`` infinite means ``config.max_generations`` generations (reproducible); ``x0``, if given, is
    one member of the first population (the current plan, so the result is never worse than keeping it).
    """
    t0 = clock()
    lo, hi = bounds[:, 0], bounds[:, 1]
    p, d = config.population, len(bounds)
    pop = lo + rng.random((p, d)) * (hi - lo)
    if x0 is not None:
        pop[0] = np.clip(x0, lo, hi)
    values = np.asarray(objective(pop), dtype=float)
    slowest = last = clock() - t0
    history = [float(values.min())]
    done = 0
    while done < config.max_generations and values.min() >= config.target:
        elapsed = clock() - t0
        slowest = max(slowest, last)
        if elapsed + (1 + reserve) * slowest > budget:
            break
        # mutant v = x_r1 + F (x_r2 - x_r3), r1, r2, r3 distinct and not i
        others = np.array([rng.choice(np.delete(np.arange(p), i), 3, replace=False) for i in range(p)])
        mutant = np.clip(pop[others[:, 0]] + config.mutation * (pop[others[:, 1]] - pop[others[:, 2]]), lo, hi)
        cross = rng.random((p, d)) < config.crossover
        cross[np.arange(p), rng.integers(0, d, p)] = True  # at least one gene from the mutant
        trial = np.where(cross, mutant, pop)
        trial_values = np.asarray(objective(trial), dtype=float)
        last = clock() - t0 - elapsed
        better = trial_values <= values
        pop[better], values[better] = trial[better], trial_values[better]
        history.append(float(values.min()))
        done += 1
    best = int(values.argmin())
    return DEResult(pop[best].copy(), float(values[best]), done, p * (done + 1), clock() - t0,
                    bool(values[best] < config.target), history)

"""The campaign read as a detector: every mission flown with and without the framework, on the same seed.

The flight without the framework (off) is the ground truth of what the flight with it (on) would have
done: the two fly the same vehicle through the same noise until the first replan takes over, so the
on-flight's first assessment is a forecast of the off-flight. Per mission:

- **miss**: the off-flight is lost (a collision or a crash), and the on-flight is lost too, or never
  raised an alarm (no assessment above tau_fail);
- **save**: the off-flight is lost, the on-flight is not;
- **false alarm**: the on-flight diverted (flew a roadmap plan to a landing spot), and the off-flight
  completed its route without a collision and landed at or above the SoC floor;
- **needless loss**: the on-flight is lost, the off-flight is not.

Calibration: the first assessment's probabilities against the off-flight's outcome of the event each one
forecasts. F_c^max (eq 20) is p(D < dsafe) at its worst step, so its event is the off-flight coming
closer than dsafe to a building; F_rul^max (eq 24) is the probability of the end of life before the end
of the mission, so its event is the off-flight's charge falling below the floor (or its power cut, a crash
without a collision); f_mfail (eq 16) is their maximum, its event either one. Binned into a reliability
table with each bin's Wilson interval, and scored by Brier's mean squared error.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cloud_planner_node.assessor import AssessorConfig, thresholds_of
from cloud_planner_node.risk import Thresholds
from uav_model.mission import TAU_SAFE_RATIO, THRESHOLD_DEFAULTS
from uav_model.airframe import load_params

from uav_studies.statistics import wilson

BINS = (0.0, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0)  # of the forecast probability
TAUS = (0.1, 0.3, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99)  # thresholds of the first assessment's trade-off


def pairs(rows: list[dict]) -> list[tuple[dict, dict]]:
    """(on, off) rows of every mission flown both ways, by mission seed."""
    by = {(int(r["mission_seed"]), r["framework"]): r for r in rows}
    return [(by[s, "on"], by[s, "off"]) for s in sorted({s for s, _ in by}) if (s, "on") in by and (s, "off") in by]


def lost(r: dict) -> bool:
    return bool(int(r["crashed"]))  # a collision ends as a crash


CLOUD = thresholds_of(THRESHOLD_DEFAULTS, load_params(), AssessorConfig())  # the campaign's missions keep the defaults


def safely_completed(r: dict, thresholds: Thresholds = CLOUD) -> bool:
    return bool(int(r["completed"])) and not int(r["collided"]) and float(r["final_soc"]) >= thresholds.soc_floor


def came_close(r: dict, thresholds: Thresholds = CLOUD) -> bool:
    """The event F_c forecasts: D below dsafe (from the hull, as the cloud measures it) or a collision."""
    return float(r["min_clearance_m"]) < thresholds.radius + thresholds.dsafe or bool(int(r["collided"]))


def battery_failed(r: dict, thresholds: Thresholds = CLOUD) -> bool:
    """The event F_rul forecasts: the charge below the floor, or the power cut (a crash without a collision)."""
    return float(r["final_soc"]) < thresholds.soc_floor or (lost(r) and not int(r["collided"]))


OUTCOMES = {
    "misses": lambda on, off: lost(off) and (lost(on) or int(on["alarms"]) == 0),
    "saves": lambda on, off: lost(off) and not lost(on),
    # a diversion, or a hold on the pad (the check before take-off), of a flight that would have completed
    "false alarms": lambda on, off: (bool(int(on["diverted"])) or on.get("outcome") == "not_flown") and
                                     safely_completed(off),
    "needless losses": lambda on, off: lost(on) and not lost(off),
}
FORECASTS = {  # column of the first assessment, and the event of the off-flight it forecasts
    "F_c": ("first_fc", came_close),
    "F_rul": ("first_frul", battery_failed),
    "f_mfail": ("first_fmfail", lambda r: came_close(r) or battery_failed(r)),
}


def outcome_counts(rows: list[dict]) -> dict[str, tuple[int, int]]:
    """Per kind of detector outcome: (missions with it, missions flown both ways)."""
    both = pairs(rows)
    return {name: (sum(bool(rule(on, off)) for on, off in both), len(both)) for name, rule in OUTCOMES.items()}


@dataclass(frozen=True)
class Reliability:
    forecast: str
    edges: tuple[float, ...]
    count: np.ndarray      # (B,) missions per bin
    mean: np.ndarray       # (B,) mean forecast per bin
    hits: np.ndarray       # (B,) events per bin
    observed: np.ndarray   # (B,) share of the event per bin
    low: np.ndarray        # (B,) Wilson 95 % interval of that share
    high: np.ndarray
    brier: float
    base_rate: float       # the event's share over every mission: Brier of always forecasting it, base_rate (1 - base_rate)
    n: int
    expected: float        # the sum of the forecasts: the events a calibrated forecast expects

    @property
    def events(self) -> int:
        """The events that happened."""
        return int(self.hits.sum())


def reliability(rows: list[dict], forecast: str, edges: tuple[float, ...] = BINS) -> Reliability:
    """The reliability table and Brier score of one first-assessment forecast against the off-flights."""
    column, event = FORECASTS[forecast]
    both = [(on, off) for on, off in pairs(rows) if on.get(column) not in ("", None)]
    p = np.array([float(on[column]) for on, _ in both])
    y = np.array([bool(event(off)) for _, off in both])
    return _binned(forecast, p, y, edges)


def _binned(forecast: str, p: np.ndarray, y: np.ndarray, edges: tuple[float, ...]) -> Reliability:
    """Forecasts ``p`` of events ``y`` in bins of ``edges``: counts, means, shares with Wilson intervals, Brier."""
    index = np.clip(np.searchsorted(edges, p, side="right") - 1, 0, len(edges) - 2)
    count, hits, mean, observed, low, high = (np.zeros(len(edges) - 1) for _ in range(6))
    for b in range(len(edges) - 1):
        inside = index == b
        k, n = int(y[inside].sum()), int(inside.sum())
        count[b], hits[b], mean[b] = n, k, p[inside].mean() if n else np.nan
        observed[b] = k / n if n else np.nan
        low[b], high[b] = wilson(k, n)
    brier = float(np.mean((p - y) ** 2)) if len(p) else np.nan
    return Reliability(forecast, tuple(edges), count.astype(int), mean, hits.astype(int), observed, low, high, brier,
                       float(y.mean()) if len(y) else np.nan, len(p), float(p.sum()))


def quiet(rows: list[dict], edges: tuple[float, ...] = BINS) -> Reliability:
    """The on-flights that never raised an alarm, binned by the highest f_mfail any assessment gave them,
    against their own f_mfail event (coming within dsafe, or the battery failing). A calibrated risk that
    stays under tau_fail still loses such a flight with about that probability, so the sum of their risks
    is the number of losses the threshold accepts, and the observed count is what it cost."""
    _, event = FORECASTS["f_mfail"]
    on = [r for r in rows if r["framework"] == "on" and int(r["alarms"]) == 0 and r["max_risk"] not in ("", None)]
    p = np.array([float(r["max_risk"]) for r in on])
    y = np.array([bool(event(r)) for r in on])
    return _binned("highest f_mfail", p, y, edges)


def tradeoff(rows: list[dict], taus: tuple[float, ...] = TAUS) -> list[tuple[float, int, int, int, int]]:
    """The first assessment's f_mfail as a detector of the off-flight's failure (its f_mfail event), at each
    threshold tau: (tau, failures it misses, failures, alarms it raises on flights that did not fail, such
    flights). The closed loop acts on later assessments too, so this bounds what one threshold does to the
    first alarm, not the campaign's outcome at that threshold."""
    column, event = FORECASTS["f_mfail"]
    both = [(float(on[column]), bool(event(off))) for on, off in pairs(rows) if on.get(column) not in ("", None)]
    failed = sum(y for _, y in both)
    return [(tau, sum(y and p <= tau for p, y in both), failed, sum(not y and p > tau for p, y in both),
             len(both) - failed) for tau in taus]


def table(rows: list[dict]) -> str:
    """The detector's rows and the calibration of the first assessment, as markdown."""
    lines = ["| per mission (on against off, the same seed) | missions |", "|---|---|"]
    for name, (k, n) in outcome_counts(rows).items():
        lo, hi = wilson(k, n)
        lines.append(f"| {name} | {k}/{n} = {k / max(n, 1):.1%} [{lo:.1%}, {hi:.1%}] |")
    lines += ["", "Calibration of the first assessment against the flight without the framework (bins of the "
              "forecast; observed share of the event with its Wilson interval):", "",
              f"| forecast | {_bin_cells()} | Brier |",
              "|---|" + "---|" * (len(BINS) - 1) + "---|"]
    for forecast in FORECASTS:
        r = reliability(rows, forecast)
        cells = [f"{r.hits[b]}/{r.count[b]} [{r.low[b]:.2f}, {r.high[b]:.2f}]" if r.count[b]
                 else "-" for b in range(len(r.count))]
        lines.append(f"| {forecast} | " + " | ".join(cells) +
                     f" | {r.brier:.3f} (base rate {r.base_rate:.2f}: {r.base_rate * (1 - r.base_rate):.3f}) |")
    q = quiet(rows)
    lines += ["", f"The {q.n} on-flights that never raised an alarm, by the highest f_mfail of their assessments, "
              f"against their own f_mfail event: the sum of their risks, {q.expected:.1f}, is the losses a "
              f"calibrated risk under tau_fail accepts; {q.events} happened:", "",
              f"| highest f_mfail | {_bin_cells()} |",
              "|---|" + "---|" * (len(BINS) - 1),
              "| event / flights | " + " | ".join(f"{q.hits[b]}/{q.count[b]} "
                                               f"(mean {q.mean[b]:.2f})" if q.count[b] else "-"
                                               for b in range(len(q.count))) + " |"]
    lines += ["", "The first assessment's f_mfail against the off-flight's failure, as tau_fail moves (misses: "
              "failures at or under tau; false alarms: flights without one above it):", "",
              "| tau | " + " | ".join(f"{t:g}" for t in TAUS) + " |", "|---|" + "---|" * len(TAUS)]
    curve = tradeoff(rows)
    lines.append("| misses | " + " | ".join(f"{m}/{n}" for _, m, n, _, _ in curve) + " |")
    lines.append("| false alarms | " + " | ".join(f"{f}/{k}" for _, _, _, f, k in curve) + " |")
    return "\n".join(lines) + "\n"


def _bin_cells(edges: tuple[float, ...] = BINS) -> str:
    """The bins of ``edges`` as a markdown table's header cells: [a, b), the last one closed."""
    return " | ".join(f"[{a:g}, {b:g}{']' if b == edges[-1] else ')'}" for a, b in zip(edges[:-1], edges[1:]))


def tau_label(tau: float) -> str:
    """A campaign judged at ``tau`` as :func:`closed_loop` names it: tau_fail (tau_safe)."""
    return f"{tau:g} ({TAU_SAFE_RATIO * tau:.3g})"


def closed_loop(runs: dict[str, list[dict]], heading: str = "tau_fail (tau_safe)") -> str:
    """The closed loop's trade-off between campaigns of the same missions whose off-flights they share,
    flown at other thresholds or with other assessment parameters (``runs``: each one's rows under its
    label, in the table's order): the detector's outcomes and the on-flights' losses, completions and route
    progress, as markdown."""
    lines = [f"| {heading} | misses | saves | false alarms | needless losses | collision or crash (on) "
             "| completed (on) | emergency landed (on) | route progress (on) |", "|---|---|---|---|---|---|---|---|---|"]
    for label, rows in runs.items():
        counts = outcome_counts(rows)
        on = [on for on, _ in pairs(rows)]
        n = len(on)

        def share(key: str) -> str:
            k = sum(int(r[key]) for r in on)
            lo, hi = wilson(k, n)
            return f"{k / max(n, 1):.1%} [{lo:.1%}, {hi:.1%}]"

        cells = [f"{k}/{m}" for k, m in counts.values()]
        progress = np.mean([float(r["route_progress"]) for r in on]) if on else np.nan
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {share('crashed')} | "
                     f"{share('completed')} | {share('emergency_landed')} | {progress:.2f} |")
    return "\n".join(lines) + "\n"


def plot_reliability(rows: list[dict], ax) -> None:
    """The reliability diagram of the three forecasts on ``ax``: observed share against mean forecast."""
    ax.plot([0, 1], [0, 1], color="k", lw=0.8, ls="--")
    for forecast, colour in zip(FORECASTS, ("tab:orange", "tab:green", "tab:purple")):
        r = reliability(rows, forecast)
        keep = r.count > 0
        below, above = r.observed[keep] - r.low[keep], r.high[keep] - r.observed[keep]
        ax.errorbar(r.mean[keep], r.observed[keep], yerr=np.clip([below, above], 0.0, None),
                    fmt="o-", color=colour, ms=4, capsize=2, label=f"{forecast} (Brier {r.brier:.3f})")
    ax.set_xlabel("first assessment's forecast")
    ax.set_ylabel("share of off-flights with the event")
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=7)

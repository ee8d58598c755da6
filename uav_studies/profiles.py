"""The operator's choice: the same missions flown without the cloud, under the paper's profile and under risk
budgets, side by side.

Each profile's campaign (campaign.py) shares the off-flights; a profile's row holds its on-flights (the
off-flights' own row: ``off``). Rates carry their Wilson 95 % interval, means their t interval. Paired by
mission against the paper's profile, the missions lost under one of the two only, with McNemar's exact
test. And the whole loop read as a forecast: the risk the cloud accepted for each flight (``accepted_risk``:
the f_mfail it predicted for the plan the flight ended on, when it committed to it; the first assessment's
where it never replanned) summed over the flights is the number of losses it expected, beside the number it
got; the interval is the Poisson-binomial one of the expected count (sd = sqrt(sum p (1 - p))). A flight held
on the pad accepted no risk, and a completion counts only at the goal with the charge at or above the cloud's
floor (uav_studies.detector.safely_completed).
"""
from __future__ import annotations

import numpy as np
from scipy import stats

from uav_studies.detector import safely_completed
from uav_studies.statistics import mean_interval, wilson

OFF = "off"
FIELDS = ("profile", "flights", "lost", "completed above the floor", "not flown", "emergency landed", "route progress",
          "flight time [s]", "charge used", "lost here only / under the paper only (McNemar p)",
          "losses expected from the accepted risk", "losses")


def flights(rows: list[dict], label: str) -> list[dict]:
    """The flights of ``label``'s row: the off-flights for ``OFF``, else the on-flights."""
    return [r for r in rows if r["framework"] == (OFF if label == OFF else "on")]


def _rate(hits: list[int]) -> str:
    k, n = sum(hits), len(hits)
    lo, hi = wilson(k, n)
    return f"{k} = {k / max(n, 1):.1%} [{lo:.1%}, {hi:.1%}]"


def _mean(values: list[float], digits: int = 3) -> str:
    m, lo, hi = mean_interval(np.array(values, dtype=float))
    return f"{m:.{digits}g} [{lo:.{digits}g}, {hi:.{digits}g}]"


def mcnemar(these: list[dict], paper: list[dict]) -> tuple[int, int, float]:
    """Missions lost (crashed) in ``these`` only and in ``paper`` only, over the missions both flew, and
    McNemar's exact p-value."""
    a = {int(r["mission_seed"]): int(r["crashed"]) for r in these}
    b = {int(r["mission_seed"]): int(r["crashed"]) for r in paper}
    both = a.keys() & b.keys()
    only_a = sum(a[s] and not b[s] for s in both)
    only_b = sum(b[s] and not a[s] for s in both)
    p = stats.binomtest(only_a, only_a + only_b, 0.5).pvalue if only_a + only_b else 1.0
    return only_a, only_b, float(p)


def expected_losses(rows: list[dict]) -> tuple[float, float, float]:
    """The losses the accepted risks forecast (their sum) with its 95 % interval, over the flights that carry
    one; a flight held on the pad accepted none (its row's risk is the one it was held for)."""
    p = np.array([float(r["accepted_risk"]) for r in rows
                  if r.get("accepted_risk") not in ("", None) and r["outcome"] != "not_flown"])
    if not len(p):
        return np.nan, np.nan, np.nan
    total, sd = float(p.sum()), float(np.sqrt((p * (1 - p)).sum()))
    return total, max(total - 1.96 * sd, 0.0), total + 1.96 * sd


def outcomes(mine: list[dict]) -> dict[str, list[int]]:
    """Per flight of ``mine``: whether it was lost (crashed), completed above the floor, landed in an emergency."""
    return {"crashed": [int(r["crashed"]) for r in mine], "completed": [int(safely_completed(r)) for r in mine],
            "emergency_landed": [int(r["emergency_landed"]) for r in mine]}


def row(label: str, rows: list[dict], paper: list[dict] | None) -> dict:
    """``label``'s row of the table, paired against the paper profile's on-flights ``paper`` (None: not)."""
    mine = flights(rows, label)
    hit = outcomes(mine)
    not_flown = [int(r["outcome"] == "not_flown") for r in mine]
    used = [float(r["initial_soc"]) - float(r["final_soc"]) for r in mine]
    paired = "-"
    if paper is not None and label != "paper":
        only_here, only_paper, p = mcnemar(mine, paper)
        paired = f"{only_here} / {only_paper} (p = {p:.2g})"
    total, lo, hi = expected_losses(mine) if label != OFF else (np.nan,) * 3
    expected = "-" if np.isnan(total) else f"{total:.1f} [{lo:.1f}, {hi:.1f}]"
    return dict(zip(FIELDS, (label, len(mine), _rate(hit["crashed"]), _rate(hit["completed"]), _rate(not_flown),
                             _rate(hit["emergency_landed"]), _mean([float(r["route_progress"]) for r in mine], 2),
                             _mean([float(r["flight_time_s"]) for r in mine]), _mean(used, 2), paired, expected,
                             sum(hit["crashed"]))))


def common(runs: dict[str, list[dict]]) -> dict[str, list[dict]]:
    """``runs`` (label: its campaign's rows) restricted to the missions every campaign flew on."""
    missions = set.intersection(*({int(r["mission_seed"]) for r in flights(rows, "on")} for rows in runs.values()))
    return {k: [r for r in rows if int(r["mission_seed"]) in missions] for k, rows in runs.items()}


def table(runs: dict[str, list[dict]]) -> list[dict]:
    """One row per profile of ``runs`` (label: its campaign's rows; the off row from the first), over the
    missions every campaign flew on."""
    runs = common(runs)
    first = next(iter(runs.values()))
    paper = flights(runs["paper"], "paper") if "paper" in runs else None
    return [row(OFF, first, paper)] + [row(label, rows, paper) for label, rows in runs.items()]


def plot(runs: dict[str, list[dict]], path) -> None:
    """Losses against completions, one point per profile with its Wilson intervals, over the missions every
    campaign flew on: the operator's choice, in one picture, to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    runs = common(runs)
    first = next(iter(runs.values()))
    for label, rows in {OFF: first, **runs}.items():
        mine = flights(rows, label)
        n, hit = len(mine), outcomes(mine)
        lost, done = sum(hit["crashed"]), sum(hit["completed"])
        (l_lo, l_hi), (c_lo, c_hi) = wilson(lost, n), wilson(done, n)
        x, y = done / n, lost / n
        ax.errorbar(x, y, xerr=[[x - c_lo], [c_hi - x]], yerr=[[y - l_lo], [l_hi - y]], fmt="o", capsize=3,
                    label=label)
    ax.legend(fontsize=8)  # the budgets' points lie within each other's intervals: named apart
    ax.set_xlabel("completed above the floor (share of the missions)")
    ax.set_ylabel("lost: collision or crash (share)")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)

#!/usr/bin/env python3
"""Write the documentation's generated tables from their sources, or check that the committed ones are current.

    scripts/docs.py            # write them
    scripts/docs.py --check    # exit 1, naming each file, while one differs from what would be written

What it writes, each from the one place its content is defined:

- ``docs/generated/topics.md``: the topic contract (uav_interfaces.contract);
- ``docs/generated/parameters.md``: every node's parameters with their defaults, units, ranges and descriptions,
  from the config dataclasses the nodes declare (the same fields that write ``config/*.yaml``);
- ``docs/campaign*/table.md`` and ``docs/fleet*/table.md``: each campaign's table from its committed
  ``flights.csv``, for the missions its command (the table's first line) flew;
- ``docs/tau_sweep/table.md``: the closed loop at each threshold, from its campaigns' CSVs;
- ``docs/fault_study/*.md``: each fault study's coverage per case, pooled over its seeds, from its CSV;
- ``docs/generated/studies/*.md``: the other tables of the study pages, each from its CSV in
  ``docs/studies/tables/`` (the figures as the command its page names printed them; a column of numbers is
  right-aligned).

``scripts/docs.sh`` runs this, then builds (or serves) the site; the test command checks it and builds the
site strictly, so a stale table or a broken link fails it.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes in the project's environment)

import re
import sys
from pathlib import Path

from uav_setup.cli import OneLineParser

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def topics() -> str:
    from uav_interfaces.contract import CLOCK, NAMESPACE, QOS_KINDS, SYNC_ACK, SYNC_TICK, TOPICS

    lines = [f"| topic (relative: in the vehicle's namespace, `{NAMESPACE}` alone) | type | QoS (reliability, "
             "durability, depth) | recorded sensor stream |", "|---|---|---|---|"]
    for t in (CLOCK, SYNC_TICK, SYNC_ACK, *TOPICS.values()):
        reliability, durability, depth = QOS_KINDS[t.qos]
        lines.append(f"| `{t.name}` | `{t.type}` | {t.qos}: {reliability}, {durability}, {depth} | "
                     f"{'yes' if t.sensor else ''} |")
    return "\n".join(lines) + "\n"


def parameters() -> str:
    from uav_model.parameters import default_of, parameter_fields
    from uav_setup.node_config import node_groups

    out = []
    for node, groups in node_groups().items():
        out += [f"## {node}", "", f"`config/{node}.yaml`", "", "| parameter | default | unit | range | description |",
                "|---|---|---|---|---|"]
        for prefix, cls in groups:
            for f, spec in parameter_fields(cls):
                default = default_of(f)
                shown = "\"\"" if default == "" else str(default).lower() if isinstance(default, bool) else default
                low, high = getattr(spec, "low", None), getattr(spec, "high", None)
                span = "" if low is None and high is None else f"[{'' if low is None else low}, {'' if high is None else high}]"
                choices = getattr(spec, "choices", None)
                if choices:
                    span = ", ".join(f"`{c}`" for c in choices)
                text = spec.description.replace("|", "\\|")
                out.append(f"| `{prefix}{f.name}` | `{shown}` | {getattr(spec, 'unit', '') or ''} | {span} | {text} |")
        out.append("")
    return "\n".join(out)


def _flown(folder: Path) -> tuple[str, list[dict]]:
    """A campaign folder's command (its table's first line) and the rows of the missions that command flew."""
    from uav_studies.campaign import read_rows

    command = (folder / "table.md").read_text().splitlines()[0]
    missions, seed = (int(re.search(rf"--{k} (\d+)", command).group(1)) for k in ("missions", "seed"))
    rows = [r for r in read_rows(folder / "flights.csv") if seed <= int(r["mission_seed"]) < seed + missions]
    return command, rows


def campaign_table(folder: Path) -> str:
    from uav_studies import campaign

    command, rows = _flown(folder)
    return f"{command}\n\n{campaign.summarise(rows)}"


def fleet_table(folder: Path) -> str:
    from uav_studies import fleet_campaign

    command, rows = _flown(folder)
    return f"{command}\n\n{fleet_campaign.summarise(rows)}\n"


def tau_sweep_table(folder: Path) -> str:
    from uav_model.mission import THRESHOLD_DEFAULTS
    from uav_studies import detector
    from uav_studies.campaign import read_rows

    head = (folder / "table.md").read_text().split("\n\n")[0]
    base = ROOT / re.search(r"--base (\S+)", head).group(1)
    missions, seed = map(int, re.search(r"\((\d+) missions from seed (\d+)", head).groups())
    runs = {float(p.stem.removeprefix("flights_tau_")): read_rows(p) for p in folder.glob("flights_tau_*.csv")}
    base_rows = [r for r in read_rows(base / "flights.csv") if seed <= int(r["mission_seed"]) < seed + missions]
    base_tau = re.search(r"--tau-fail (\S+)", (base / "table.md").read_text().splitlines()[0])
    runs[float(base_tau.group(1)) if base_tau else THRESHOLD_DEFAULTS["tau_fail"]] = base_rows  # the missions' own
    return f"{head}\n\n" + detector.closed_loop({detector.tau_label(tau): runs[tau] for tau in sorted(runs)})


def fault_table(csv_path: Path) -> str:
    from uav_studies.campaign import read_rows
    from uav_studies.fault_study import coverage_table

    return coverage_table(read_rows(csv_path))


NUMBER = re.compile(r"\**[-+]?(\d[\d,]*\.?\d*|\.\d+)(e[-+]?\d+)?\s*(%|x)?\**")


def study_table(csv_path: Path) -> str:
    """The markdown table of a study's CSV: its first row the header."""
    import csv

    with csv_path.open(newline="") as f:
        header, *body = list(csv.reader(f))
    align = ["---:" if all(NUMBER.fullmatch(r[c]) for r in body if r[c]) and any(r[c] for r in body) else "---"
             for c in range(len(header))]
    return "\n".join(["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|",
                      *("| " + " | ".join(r) + " |" for r in body)]) + "\n"


def generated() -> dict[Path, str]:
    """Every generated file and the text it should hold."""
    files = {DOCS / "generated" / "topics.md": topics(), DOCS / "generated" / "parameters.md": parameters()}
    for folder in sorted(DOCS.glob("campaign*/")):
        files[folder / "table.md"] = campaign_table(folder)
    for folder in sorted(DOCS.glob("fleet_*/")):
        if (folder / "flights.csv").exists():
            files[folder / "table.md"] = fleet_table(folder)
    files[DOCS / "tau_sweep" / "table.md"] = tau_sweep_table(DOCS / "tau_sweep")
    for study in sorted((DOCS / "fault_study").glob("*.csv")):
        files[study.with_suffix(".md")] = fault_table(study)
    for table in sorted((DOCS / "studies" / "tables").glob("*.csv")):
        files[DOCS / "generated" / "studies" / f"{table.stem}.md"] = study_table(table)
    return files


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(description="Write the documentation's generated tables (--check: only compare).")
    parser.add_argument("--check", action="store_true", help="exit 1 if a committed table differs")
    args = parser.parse_args(argv)
    stale = []
    for path, text in generated().items():
        if path.exists() and path.read_text() == text:
            continue
        stale.append(path)
        if not args.check:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    for path in stale:
        print(f"{'differs' if args.check else 'wrote'}: {path.relative_to(ROOT)} (scripts/docs.py)")
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Draw the project's packages on their floors, with an arrow for every package that imports another.

    scripts/draw_layers.py                 # writes docs/design/layers.png and docs/design/layers.csv
    scripts/draw_layers.py --check         # exit 1 if the committed edge list is not the code's

The floors are the layer contract's (pyproject.toml, [tool.importlinter]), top to bottom; the arrows come from
the code, through grimp's import graph (what import-linter reads), so the picture cannot drift from the code
without ``--check`` (a fast test) saying so.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes in the project's environment)

import csv
import io
import sys
import tomllib
from pathlib import Path

from uav_setup.cli import OneLineParser

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "design"


def floors() -> list[list[str]]:
    """The layer contract's floors, top to bottom, each a list of packages."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    layers = next(c for c in config["contracts"] if c["type"] == "layers")["layers"]
    return [[p.strip() for p in layer.split("|")] for layer in layers]


def package_edges(packages: list[str]) -> list[tuple[str, str, int]]:
    """(importer, imported, modules of the importer that import it) for every pair of packages."""
    import grimp

    graph = grimp.build_graph(*packages, include_external_packages=False)
    counts: dict[tuple[str, str], set[str]] = {}
    for module in graph.modules:
        for imported in graph.find_modules_directly_imported_by(module):
            a, b = module.split(".")[0], imported.split(".")[0]
            if a != b:
                counts.setdefault((a, b), set()).add(module)
    return sorted((a, b, len(m)) for (a, b), m in counts.items())


def edges_csv(edges: list[tuple[str, str, int]]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["importer", "imported", "modules"])
    writer.writerows(edges)
    return out.getvalue()


def draw(levels: list[list[str]], edges: list[tuple[str, str, int]], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    where, lone = {}, 0
    for row, packages in enumerate(levels):
        y = 1.0 - (row + 0.5) / len(levels)
        if len(packages) == 1:  # a floor of one: off the middle by turns, so that long arrows do not overlap
            where[packages[0]] = (0.5 + 0.14 * ((-1) ** lone) * (lone % 3 > 0), y)
            lone += 1
            continue
        for k, package in enumerate(packages):
            where[package] = ((k + 1) / (len(packages) + 1), y)
    colours = {package: plt.get_cmap("tab10")(k % 10) for k, package in enumerate(where)}
    fig, ax = plt.subplots(figsize=(11, 1.15 * len(levels)))
    for a, b, n in edges:
        (xa, ya), (xb, yb) = where[a], where[b]
        ax.annotate("", xy=(xb, yb + 0.025), xytext=(xa, ya - 0.025),
                    arrowprops=dict(arrowstyle="->", color=colours[a], alpha=0.8, lw=0.6 + 0.25 * min(n, 8),
                                    connectionstyle="arc3,rad=0.12", shrinkA=6, shrinkB=6))
    for package, (x, y) in where.items():
        ax.text(x, y, package, ha="center", va="center", fontsize=10, family="monospace",
                bbox=dict(boxstyle="round,pad=0.4", fc="white", ec=colours[package], lw=1.5))
    ax.set_axis_off()
    ax.set_title("packages on their floors; every arrow points down, in its importer's colour, as wide as the "
                 "modules that import", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(description="Draw the packages on their floors, from the code's imports.")
    parser.add_argument("--check", action="store_true", help="only check docs/design/layers.csv against the code")
    args = parser.parse_args(argv)
    levels = floors()
    edges = package_edges([p for level in levels for p in level])
    text = edges_csv(edges)
    committed = OUT / "layers.csv"
    if args.check:
        if not committed.exists() or committed.read_text() != text:
            print(f"differs: {committed} (scripts/draw_layers.py)")
            return 1
        return 0
    OUT.mkdir(parents=True, exist_ok=True)
    committed.write_text(text)
    draw(levels, edges, OUT / "layers.png")
    print(f"wrote: {committed}, {OUT / 'layers.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

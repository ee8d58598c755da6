"""What a study's script leaves behind: its rows as CSV, its page's table as CSV, and the table printed."""
from __future__ import annotations

import csv
from pathlib import Path


def write_rows(path: Path, rows: list[dict]) -> None:
    """One CSV row per dict of ``rows``, the first one's keys as the header."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def write_table(path: Path | None, table: list[list[str]]) -> None:
    """The page's table as CSV (scripts/docs.py renders it), when ``path`` is given; and printed."""
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as f:
            csv.writer(f).writerows(table)
    for line in table:
        print("| " + " | ".join(line) + " |")

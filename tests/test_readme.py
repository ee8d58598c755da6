"""The README and the documentation pages: what they say that the code defines is kept true by a test, not by
hand; the README stays a user's page; history (issue numbers, commit hashes) stays in the changelog; the site
builds strictly from tables that are current."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from uav_model.wind import W20_PRESETS

pytestmark = pytest.mark.fast
ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = sorted((ROOT / "docs").rglob("*.md"))
ISSUE = re.compile(r"\bissues? #?\d+", re.I)
COMMIT = re.compile(r"\b(?=[0-9a-f]*[0-9])(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b")


def test_the_turbulence_presets_table_gives_the_models_w20():
    rows = dict(re.findall(r"^\| `(\w+)` \| ([0-9.]+)", (ROOT / "docs" / "scenarios.md").read_text(), flags=re.M))
    assert {name: rows.get(name) for name in W20_PRESETS} == {name: f"{w20:.1f}" for name, w20 in W20_PRESETS.items()}


def test_getting_started_names_every_option_of_the_main_command():
    from uav_graph import command

    options = set(re.findall(r"add_argument\(\"(--[a-z-]+)\"", Path(command.__file__).read_text()))
    usage = (ROOT / "docs" / "getting-started.md").read_text()
    assert options and {o for o in options if f"[{o}" not in usage and f"{o} " not in usage} == set()


def test_the_readme_is_a_short_page_whose_scenario_is_a_valid_one():
    from uav_model.scenario import parse_scenario

    text = README.read_text()
    assert len(text.splitlines()) <= 300
    example = next(block for block in re.findall(r"```yaml\n(.*?)```", text, flags=re.S) if "waypoints" in block)
    scenario = parse_scenario(yaml.safe_load(example), "README.md")
    assert scenario.name == "my_street" and scenario.faults


@pytest.mark.parametrize("page", [README, *PAGES], ids=lambda p: str(p.relative_to(ROOT)))
def test_no_page_but_the_changelog_names_an_issue_or_a_commit(page):
    text = page.read_text()
    assert ISSUE.findall(text) == [] and COMMIT.findall(text) == []


def test_no_file_of_the_repository_points_outside_it():
    tracked = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True,
                             text=True).stdout.split()
    outside = "../" + "shared"
    hits = [f for f in tracked if (ROOT / f).is_file() and not f.endswith((".png", ".csv", ".mcap"))
            and outside in (ROOT / f).read_text(errors="ignore")]
    assert hits == []


@pytest.mark.parametrize("page", sorted((ROOT / "docs" / "studies").glob("*.md")), ids=lambda p: p.stem)
def test_a_study_page_types_no_table(page):
    """Its tables come from CSVs (scripts/docs.py): from a campaign's flights, or docs/studies/tables/."""
    assert [line for line in page.read_text().splitlines() if line.startswith("|")] == []


def test_the_generated_tables_are_current_and_the_site_builds_strictly(tmp_path):
    check = subprocess.run([sys.executable, str(ROOT / "scripts" / "docs.py"), "--check"], cwd=ROOT,
                           capture_output=True, text=True, timeout=600)
    assert check.returncode == 0, check.stdout + check.stderr
    build = subprocess.run([str(Path(sys.executable).with_name("mkdocs")), "build", "--strict", "--site-dir",
                            str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True, timeout=600,
                           env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"})
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    for page in ("index.html", "design/index.html", "parameters/index.html", "studies/campaign/index.html",
                 "api/cloud/index.html"):
        assert (tmp_path / "site" / page).is_file(), page

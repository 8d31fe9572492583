"""The docs say what is true of this repository: paths they name exist, every guide is on the
site, nothing points outside the repository, and the README stays a short front page."""

import re

import pytest

from tests.helpers import ROOT

GUIDES = sorted((ROOT / "docs" / "guide").glob("*.md"))
PAGES = GUIDES + [ROOT / "README.md", ROOT / "CHANGELOG.md"]
FOLDERS = "tests|pm_dhj|benchmarks|examples|models|docs"
REPO_PATH = re.compile(rf"((?:{FOLDERS})/[\w/.\-]*\w)(?:::(\w+))?")


def test_the_readme_is_a_short_front_page():
    assert len((ROOT / "README.md").read_bytes()) < 20_000


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_every_path_a_page_names_exists(page):
    missing = []
    for match in REPO_PATH.finditer(page.read_text()):
        path, name = ROOT / match.group(1), match.group(2)
        if "_build" in match.group(1) or match.group(1).startswith("docs/api"):
            continue  # built by the docs command
        if not path.exists():
            missing.append(match.group(1))
        elif name and f"def {name}" not in path.read_text():
            missing.append(f"{match.group(1)}::{name}")
    assert missing == []


def test_every_guide_is_on_the_site():
    index = (ROOT / "docs" / "index.md").read_text()
    assert [g.stem for g in GUIDES if f"guide/{g.stem}" not in index] == []


def test_nothing_points_outside_the_repository():
    texts = [p.read_text() for p in PAGES]
    texts += [p.read_text() for p in (ROOT / "pm_dhj").rglob("*.py")]
    for text in texts:
        assert "MODEL_2PUS_2PRS" not in text and "../shared" not in text

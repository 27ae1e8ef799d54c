"""The documents hold together: every relative link leads to a file, the changelog is in ROS's
format, and the README names the commands CI and users rely on."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "bench" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_every_relative_link_leads_to_a_file():
    bad = []
    for page in PAGES:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
            if re.match(r"[a-z]+:", target):
                continue  # a URL
            path = (page.parent / target).resolve()
            if not path.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target}")
    assert not bad, bad


def test_the_changelog_is_in_ros_format():
    changelog = pytest.importorskip("catkin_pkg.changelog")
    import xml.etree.ElementTree as ET

    text = (ROOT / "CHANGELOG.rst").read_text()
    assert re.search(r"^Forthcoming\n-+\n", text, re.MULTILINE)  # what catkin_prepare_release renames
    versions = [v for v, _, _ in changelog.get_changelog_from_path(str(ROOT / "CHANGELOG.rst")).foreach_version()]
    assert versions and versions[-1] == ET.parse(ROOT / "package.xml").getroot().findtext("version"), versions


def test_the_readme_has_the_test_commands():
    readme = (ROOT / "README.md").read_text()
    assert re.search(r"^python -m pytest -q\s", readme, re.MULTILINE)  # the command .ci/run runs
    assert 'python -m pytest -q -m "not process"' in readme
    assert "python -m pytest -q" in (ROOT / ".ci" / "run").read_text()

"""What a lab needs to adopt the project: a license, a citation, authors, URLs and a changelog.

Each file is checked against the others it must agree with: the LICENSE against
``pyproject.toml``'s license, ``CITATION.cff`` against the package's version, license and
repository, the README's BibTeX against the citation's paper, the changelog's headings against
Keep a Changelog's shape.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROJECT: dict[str, Any] = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))[
    "project"
]
README = (ROOT / "README.md").read_text(encoding="utf-8")
DOI = "10.1109/DEVLRN.2009.5175513"


def _citation() -> dict[str, Any]:
    yaml = pytest.importorskip("yaml", reason='CITATION.cff is YAML (pip install -e ".[dev]")')
    data = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert isinstance(data, dict)
    return data


def test_the_license_file_is_the_license_pyproject_names() -> None:
    assert PROJECT["license"] == {"text": "MIT"}
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License\n")
    assert re.search(r"^Copyright \(c\) \d{4} The sbl developers$", text, flags=re.MULTILINE)
    assert "Permission is hereby granted, free of charge" in text
    assert 'THE SOFTWARE IS PROVIDED "AS IS"' in text


def test_pyproject_names_authors_and_urls() -> None:
    assert PROJECT["authors"] == [{"name": "The sbl developers"}]
    urls = PROJECT["urls"]
    assert set(urls) >= {"Repository", "Issues", "Changelog", "Paper"}
    assert all(url.startswith("https://") for url in urls.values())
    assert urls["Issues"].startswith(urls["Repository"])
    assert urls["Changelog"].startswith(urls["Repository"]) and urls["Changelog"].endswith(
        "CHANGELOG.md"
    )
    assert urls["Paper"] == f"https://doi.org/{DOI}"
    assert "License :: OSI Approved :: MIT License" in PROJECT["classifiers"]


def _check_paper(paper: dict[str, Any]) -> None:
    assert paper["type"] == "conference-paper"
    assert paper["title"] == (
        "Surprise-Based Developmental Learning and Experimental Results on Robots"
    )
    assert [a["family-names"] for a in paper["authors"]] == ["Ranasinghe", "Shen"]
    assert all(isinstance(a["given-names"], str) and a["given-names"] for a in paper["authors"])
    assert paper["year"] == 2009
    assert paper["doi"] == DOI
    assert "ICDL" in paper["collection-title"]
    assert "Development and Learning" in paper["conference"]["name"]


def test_the_citation_cites_this_software_and_the_paper() -> None:
    cff = _citation()
    # The keys CFF 1.2.0 requires of a file, and of each person or entity.
    assert cff["cff-version"] == "1.2.0"
    assert isinstance(cff["message"], str) and cff["message"]
    assert isinstance(cff["title"], str) and "sbl" in cff["title"]
    assert cff["type"] == "software"
    assert cff["authors"] == [{"name": "The sbl developers"}]
    # The software as pyproject.toml describes it.
    assert cff["version"] == PROJECT["version"]
    assert cff["license"] == PROJECT["license"]["text"]
    assert cff["repository-code"] == PROJECT["urls"]["Repository"]
    # The paper, as the preferred citation and among the references.
    _check_paper(cff["preferred-citation"])
    assert cff["references"] == [cff["preferred-citation"]]


def test_the_readme_says_how_to_cite() -> None:
    section = README[README.index("## How to cite") :]
    bibtex = section.split("```bibtex\n")[1].split("```")[0]
    assert "Ranasinghe, Nadeesha and Shen, Wei-Min" in bibtex
    assert "Surprise-Based Developmental Learning and Experimental Results on Robots" in bibtex
    assert f"doi       = {{{DOI}}}" in bibtex and "year      = {2009}" in bibtex
    for name in ("CITATION.cff", "LICENSE", "CHANGELOG.md"):
        assert f"({name})" in section and (ROOT / name).is_file()


def test_the_changelog_follows_keep_a_changelog() -> None:
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert text.startswith("# Changelog\n")
    assert "[Keep a Changelog](https://keepachangelog.com/" in text
    releases = re.findall(r"^## (.+)$", text, flags=re.MULTILINE)
    assert releases[0] == "[Unreleased]"
    for release in releases[1:]:
        assert re.fullmatch(r"\[\d+\.\d+\.\d+\] - \d{4}-\d{2}-\d{2}", release), release
    kinds = set(re.findall(r"^### (.+)$", text, flags=re.MULTILINE))
    assert kinds and kinds <= {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}
    # Each release heading has its link at the end.
    for release in releases:
        name = release.split(" - ")[0]
        assert re.search(rf"^{re.escape(name)}: https://", text, flags=re.MULTILINE), name

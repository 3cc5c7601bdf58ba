"""The players docs/ links are the ones scripts/make_players.py writes today, and
docs/findings.md links the player of every certificate it cites."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import make_players  # noqa: E402

from gatherlab.viz.animate import animate  # noqa: E402

CERTS = make_players.certificates()


@pytest.mark.parametrize("cert", CERTS, ids=[c.stem for c in CERTS])
def test_every_certificate_has_its_player_up_to_date(cert, tmp_path):
    page = make_players.player(cert)
    assert page.exists(), f"{page.relative_to(ROOT)} is missing: run scripts/make_players.py"
    animate(cert, tmp_path / "now.html", passes=make_players.PASSES, frames=make_players.FRAMES)
    assert (tmp_path / "now.html").read_text() == page.read_text(), \
        f"{page.relative_to(ROOT)} is out of date: run scripts/make_players.py"


def test_no_player_is_left_of_a_certificate_that_is_gone():
    pages = set((ROOT / "docs" / "players").glob("*.html"))
    assert pages == {make_players.player(c) for c in CERTS}, \
        "players without their certificate: run scripts/make_players.py"


def test_findings_link_the_player_of_every_certificate_they_cite():
    text = (ROOT / "docs" / "findings.md").read_text()
    cited = set(re.findall(r"certificates/((?:async/)?[\w.-]+)\.json", text))
    assert len(cited) >= 6
    for name in cited:
        cert = ROOT / "docs" / "certificates" / f"{name}.json"
        link = make_players.player(cert).relative_to(ROOT / "docs").as_posix()
        assert f"]({link})" in text, f"docs/findings.md cites {name}.json but does not link {link}"


def test_the_readme_opens_with_the_loop():
    readme = (ROOT / "README.md").read_text()
    assert "![" in readme.split("## ")[0] and "docs/loop.gif" in readme.split("## ")[0]
    assert Image.open(ROOT / "docs" / "loop.gif").n_frames >= 20

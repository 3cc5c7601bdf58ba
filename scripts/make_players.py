"""The pictures of docs/: an HTML player of every certificate in docs/certificates
(docs/players/NAME.html, linked from docs/findings.md) and the GIF of the
right-isosceles loop the README opens with (docs/loop.gif).

    .venv/bin/python scripts/make_players.py

tests/docs/test_players.py checks that every player is what this writes, and that
no player is left of a certificate that is gone.
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gatherlab.viz.animate import animate  # noqa: E402

PASSES, FRAMES = 6, 300


def certificates() -> list[Path]:
    base = ROOT / "docs" / "certificates"
    return sorted(base.glob("*.json")) + sorted((base / "async").glob("*.json"))


def player(cert: Path) -> Path:
    name = cert.stem if cert.parent.name == "certificates" else f"async-{cert.stem}"
    return ROOT / "docs" / "players" / f"{name}.html"


def main() -> None:
    (ROOT / "docs" / "players").mkdir(exist_ok=True)
    for page in sorted(set((ROOT / "docs" / "players").glob("*.html")) - {player(c) for c in certificates()}):
        page.unlink()  # (the player of a certificate no longer in docs/)
        print(f"{page.relative_to(ROOT)}: removed")
    for cert in certificates():
        rep = animate(cert, player(cert), passes=PASSES, frames=FRAMES)
        print(f"{player(cert).relative_to(ROOT)}: {rep['frames']} frames")
    rep = animate(ROOT / "docs" / "certificates" / "dieudonne-petit-right-isosceles-n3.json", ROOT / "docs" / "loop.gif",
                  passes=6, frames=FRAMES, fps=3)
    print(f"docs/loop.gif: {rep['frames']} frames")


if __name__ == "__main__":
    main()

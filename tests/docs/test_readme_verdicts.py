"""The README's verdict table is the headline of docs/verdicts.md, as generated
(its links made relative to the repository's root): the two never drift."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HEADER = "| algorithm | weakest model with a certificate | verdict there | models without one | its proved model |"


def _table(text: str) -> list[str]:
    lines = text.splitlines()
    start = lines.index(HEADER)
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append(line)
    return rows


def test_the_readme_shows_the_generated_headline():
    generated = _table((ROOT / "docs" / "verdicts.md").read_text())
    assert len(generated) > 10
    expected = [row.replace("](verdicts/", "](docs/verdicts/") for row in generated]
    assert _table((ROOT / "README.md").read_text()) == expected

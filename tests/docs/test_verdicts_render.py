"""docs/verdicts.md is what today's code renders from docs/verdicts.json (the
headline, the proved rows of PROOFS, every cell's words): scripts/render_verdicts.py
on a copy changes nothing."""
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_the_committed_table_is_rendered_from_its_json(tmp_path):
    for name in ("verdicts.json", "verdicts.md"):
        shutil.copy(ROOT / "docs" / name, tmp_path / name)
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "render_verdicts.py"), str(tmp_path / "verdicts.json")],
                       capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    for name in ("verdicts.json", "verdicts.md"):
        assert (tmp_path / name).read_text() == (ROOT / "docs" / name).read_text(), \
            f"docs/{name} is not what the code renders: run scripts/render_verdicts.py"

"""An earlier revision checked out in a temporary git worktree, for the benchmarks
that measure it beside the current tree (``--base REV``)."""
from __future__ import annotations

import contextlib
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@contextlib.contextmanager
def worktree(rev: str | None) -> Iterator[Path | None]:
    """The path of ``rev`` checked out (None for no revision), removed afterwards."""
    if rev is None:
        yield None
        return
    base = Path(tempfile.mkdtemp(prefix="gatherlab-base-"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), rev], check=True,
                   capture_output=True)
    try:
        yield base
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], capture_output=True)

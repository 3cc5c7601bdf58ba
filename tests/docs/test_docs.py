"""Every command the README and docs/ show is run here, so they cannot drift.

Rules for the documents (what this test reads):

* in a fenced block whose lines start with ``$ ``, every ``$ `` line is a shell
  command and the lines after it, up to the next one, are output that must appear
  in what it prints, in order (wall times ``0.004 s`` are compared as a time);
* in any other fenced block (not ``python``/``toml``), a line that starts with
  ``gatherlab `` is a command (a comment after two spaces and ``#`` is dropped);
* a ``python`` block whose first line is ``# NAME.py`` is a file the next
  commands use; any other ``python`` block is run as a script;
* ``make run`` is run and its output compared with the block the README shows;
  ``make test`` is what runs this test, so it is not run again.

Every command must exit 0. They run in order, in a fresh folder holding the
example files the README names (``start.json``, ``activations.txt``) and a link
to the repository's ``docs/``.
"""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BIN = Path(sys.executable).parent
FENCE = re.compile(r"^```([\w-]*)\s*$")
TIME = re.compile(r"\b\d+(\.\d+)?(e-?\d+)? s\b")


def blocks(path: Path):
    """(language, lines) of every fenced block, in order."""
    lang, body = None, []
    for line in path.read_text().splitlines():
        m = FENCE.match(line)
        if m and lang is None:
            lang, body = m.group(1), []
        elif line.startswith("```") and lang is not None:
            yield lang, body
            lang = None
        elif lang is not None:
            body.append(line)


def steps(path: Path):
    """('file', name, text) | ('python', text) | ('shell', command, expected lines)."""
    for lang, body in blocks(path):
        if lang == "python":
            if body and re.fullmatch(r"# [\w./-]+\.py", body[0].strip()):
                yield ("file", body[0].strip()[2:], "\n".join(body[1:]) + "\n")
            else:
                yield ("python", "\n".join(body))
            continue
        if lang in ("toml", "json"):
            continue
        if any(line.startswith("$ ") for line in body):
            cmd, expected = None, []
            for line in body:
                if line.startswith("$ "):
                    if cmd is not None:
                        yield ("shell", cmd, expected)
                    cmd, expected = line[2:], []
                elif cmd is not None and line.strip():
                    expected.append(line)
            if cmd is not None:
                yield ("shell", cmd, expected)
            continue
        for line in body:
            if line.startswith("gatherlab "):
                yield ("shell", re.split(r"\s{2,}#", line)[0].strip(), [])


def norm(line: str) -> str:
    return TIME.sub("<time> s", line.rstrip())


def in_order(expected, actual) -> str | None:
    """The first expected line missing from actual (in order), or None."""
    got = [norm(a) for a in actual]
    i = 0
    for e in expected:
        e = norm(e)
        while i < len(got) and got[i] != e:
            i += 1
        if i == len(got):
            return e
        i += 1
    return None


@pytest.fixture
def workdir(tmp_path):
    (tmp_path / "docs").symlink_to(ROOT / "docs")
    (tmp_path / "start.json").write_text('{"robots": [[0, 0], [0, 0], ["1/2", 0], [3, "-0.25"]]}\n')
    (tmp_path / "activations.txt").write_text("0 1\n2 3\n0,1,2,3\n")
    return tmp_path


def env():
    e = dict(os.environ)
    e["PATH"] = f"{BIN}{os.pathsep}{e.get('PATH', '')}"
    e.pop("PYTHONPATH", None)
    return e


def run_document(path: Path, cwd: Path) -> int:
    count = 0
    for step in steps(path):
        if step[0] == "file":
            (cwd / step[1]).write_text(step[2])
            continue
        if step[0] == "python":
            proc = subprocess.run([sys.executable, "-c", step[1]], cwd=cwd, env={**env(), "PYTHONPATH": str(cwd)},
                                  capture_output=True, text=True, timeout=600)
            assert proc.returncode == 0, f"{path.name}: python block failed:\n{step[1]}\n{proc.stderr[-2000:]}"
            count += 1
            continue
        _, cmd, expected = step
        proc = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env(), capture_output=True, text=True,
                              timeout=600)
        assert proc.returncode == 0, f"{path.name}: `{cmd}` exited {proc.returncode}:\n{proc.stderr[-2000:]}"
        missing = in_order(expected, proc.stdout.splitlines())
        assert missing is None, f"{path.name}: `{cmd}` did not print\n  {missing}\nit printed:\n{proc.stdout}"
        count += 1
    return count


FAST = [p for p in DOCS if p.name != "README.md"]


@pytest.mark.parametrize("path", FAST, ids=[p.name for p in FAST])
def test_every_command_of_the_document_runs(path, workdir):
    run_document(path, workdir)


@pytest.mark.slow
def test_every_command_of_the_readme_runs(workdir):
    """The README's commands include a million-robot run (about a minute)."""
    assert run_document(ROOT / "README.md", workdir) >= 15


def test_make_run_prints_what_the_readme_shows():
    text = (ROOT / "README.md").read_text()
    shown = text.split("`make run` runs `gatherlab run --seed 1` and prints", 1)[1].split("```", 2)[1]
    proc = subprocess.run(["make", "--no-print-directory", "run"], cwd=ROOT, env=env(), capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    lines = [ln for ln in shown.splitlines() if ln.strip()]
    assert in_order(lines, proc.stdout.splitlines()) is None, proc.stdout


def test_the_reader_finds_what_it_must():
    """The parser itself: commands, outputs and files are found (a test that can fail)."""
    found = list(steps(ROOT / "docs" / "plugins.md"))
    assert ("file", "weighted_cog.py") == found[0][:2]
    shell = [s for s in found if s[0] == "shell"]
    assert shell[0][1].startswith("gatherlab run --algorithm weighted_cog.py:") and shell[0][2]
    assert in_order(["b", "d"], ["a", "b", "c", "d"]) is None and in_order(["d", "b"], ["b", "d"]) == "b"
    assert norm("fast engine, 0.00411 s") == norm("fast engine, 12 s")


def test_the_fast_engine_column_of_the_algorithms_table_is_the_code():
    """docs/algorithms.md's last column says which algorithms have a vectorized
    path (the fast engine): each row as the registry has it."""
    from gatherlab.algorithms.base import get_algorithm

    rows = {}
    for line in (ROOT / "docs" / "algorithms.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `") and len(cells) == 6:
            rows[cells[0].strip("`")] = cells[5]
    assert len(rows) >= 15
    for name, fast in rows.items():
        has = getattr(get_algorithm(name), "vectorized", None) is not None
        assert fast.startswith("yes" if has else "no"), (name, fast)

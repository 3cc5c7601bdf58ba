"""Every certificate of docs/certificates is written by the one command that made
it (scripts/make_finding_certificates.py): a constructed loop by its
construction, a found one by the search named in its file name, whose command is
the one docs/findings.md and scripts/hunt_paper.sh give; what those write today
is what is committed."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import make_finding_certificates as made  # noqa: E402

DOCS = ROOT / "docs" / "certificates"


def test_every_certificate_has_the_command_that_made_it():
    for path in sorted(DOCS.glob("*.json")):
        search = path.stem.split("--")[0]
        assert path.stem in made.CONSTRUCTED or ("--" in path.stem and search in made.SEARCHES), \
            f"{path.name}: made by no command of scripts/make_finding_certificates.py"
    assert {p.stem for p in (DOCS / "async").glob("*.json")} == set(made.ASYNC_HUNTS)


@pytest.mark.parametrize("name", list(made.CONSTRUCTED))
def test_a_constructed_loop_is_what_its_construction_writes(name):
    cert = made.CONSTRUCTED[name]().to_dict()
    assert json.dumps(cert, indent=1) + "\n" == (DOCS / f"{name}.json").read_text(), \
        f"docs/certificates/{name}.json is out of date: run scripts/make_finding_certificates.py"


def test_the_paper_script_runs_the_searches_of_the_certificates():
    """scripts/hunt_paper.sh's random searches are the certificates' searches, with
    the same options (its variables at their defaults)."""
    script = (ROOT / "scripts" / "hunt_paper.sh").read_text()
    defaults = dict(re.findall(r'^(\w+)=\$\{\w+:-(\w+)\}', script, re.M))
    options = {}
    text = script.replace("\\\n", " ")
    for line in text.splitlines():
        m = re.search(r'\$G hunt (.*) --out "\$OUT/([^"]+)"', line)
        if not m or "--search random" not in line:
            continue
        words = m.group(1).replace("--budget 86400", "").replace('--jobs "$JOBS"', "").split()
        for var, value in defaults.items():
            words = [value if w in (f'"${var}"', f"${var}") else w for w in words]
        name = m.group(2)
        if name == "$a":  # the loop over the variants
            for v in re.search(r"for a in ([\w -]+); do", text).group(1).split():
                options[v] = " ".join(w if w != '"$a"' else v for w in words)
        else:
            options[name.replace("$R", "dieudonne-petit-repaired")] = " ".join(
                w.replace("$R", "dieudonne-petit-repaired") for w in words)
    for name, command in made.SEARCHES.items():
        assert _pairs(options[name]) == _pairs(command), name


def _pairs(command: str) -> dict:
    """A command's options and their values (every option here takes one)."""
    words = command.split()
    assert len(words) % 2 == 0 and all(w.startswith("--") for w in words[::2]), command
    return dict(zip(words[::2], words[1::2]))


@pytest.mark.slow
def test_a_search_writes_again_the_certificates_docs_keeps_of_it(tmp_path):
    """The quickest of the searches (32 s with 2 jobs here; its certificates include
    a loop, a broken claim and an artefact), run again by its command: docs/ keeps
    what it writes."""
    name = "dp-careless-maxp1"
    out = made.run_search(name, tmp_path, jobs=2)
    kept = made.kept(out)
    assert sorted(kept) == sorted(p.stem for p in DOCS.glob(f"{name}--*.json"))
    for cert_name, path in kept.items():
        data = json.loads(path.read_text())
        now = data if "float_trace" in data else made.Certificate.load(path).to_dict()
        assert json.dumps(now, indent=1) + "\n" == (DOCS / f"{cert_name}.json").read_text(), cert_name


@pytest.mark.slow
def test_the_async_certificates_are_what_their_hunts_write(tmp_path):
    made.async_certificates(tmp_path)
    for name in made.ASYNC_HUNTS:
        assert (tmp_path / f"{name}.json").read_text() == (DOCS / "async" / f"{name}.json").read_text(), name


@pytest.mark.parametrize("args, words", [
    (["no-such"], "no search 'no-such'"),
    (["dp-restless", "--from", "nowhere"], "--from nowhere: no folder 'dp-restless'"),
    (["--jobs", "0"], "--jobs is 1 to 256, got 0"),
    (["--jobs", "x"], "argument --jobs: invalid int value: 'x'"),
    (["--async", "dp-restless"], "--async takes no SEARCH and no --from"),
])
def test_bad_arguments_are_one_line_and_status_2(args, words, tmp_path):
    before = {p: p.stat().st_mtime_ns for p in DOCS.glob("*.json")}
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "make_finding_certificates.py"), *args],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1, proc.stderr
    assert proc.stderr.startswith(f"make_finding_certificates: {words}"), proc.stderr
    assert {p: p.stat().st_mtime_ns for p in DOCS.glob("*.json")} == before  # (nothing written)

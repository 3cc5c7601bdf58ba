"""Build, check and draw the certificates that docs/findings.md cites: every one
is written again by the command that made it.

    .venv/bin/python scripts/make_finding_certificates.py [--jobs N] [SEARCH ...]
    .venv/bin/python scripts/make_finding_certificates.py --from hunt-results
    .venv/bin/python scripts/make_finding_certificates.py --async
    .venv/bin/python scripts/make_finding_certificates.py --upgrade

With no option, every search of :data:`SEARCHES` (or the ones named) runs again
(exact, random episodes with a seed: its answer is the same on any machine and
with any ``--jobs``; 12.5 minutes for all of them with ``--jobs 2`` here), its
output kept in ``hunt-results/SEARCH`` (replaced only when the search ends
well), and the certificates docs/ keeps of it replace the old ones
(``SEARCH--FILE.json``, :func:`kept`); each is checked and drawn. The constructed loops are written
again as well: the right-isosceles loop of the paper's algorithm for n = 3 (as
the hunt found it), 9 and 15 (three co-located groups of 3 and 5), by replaying
the round-robin schedule of the groups with full moves through the engine and
closing the loop with the exact similarity search; and the round-robin loop of
common chirality unrolled over its eight passes under one global frame.
``--from`` takes the searches' output from an earlier run of those commands
(``scripts/hunt_paper.sh`` writes the same folders) instead of running them.

With ``--async``, every certificate of ``docs/certificates/async`` is written
again by the hunt that found it (:data:`ASYNC_HUNTS`: seconds each). With
``--upgrade``, every certificate of an older format in ``docs/certificates``,
``docs/certificates/async`` and ``docs/verdicts`` (and the certificate inside
each artefact) is read through :class:`Certificate` and written again in the
current format, unchanged otherwise (a file already current is left alone). ``scripts/make_players.py`` then draws
their players.
"""
import argparse
import json
import os
import re
import sys
from fractions import Fraction
from pathlib import Path

from gatherlab.algorithms import get_algorithm
from gatherlab.claims.certificate import FORMAT_3, Certificate
from gatherlab.claims.certify import certify_file, check
from gatherlab.engine.transition import transition
from gatherlab.geometry.frames import identity_frame
from gatherlab.geometry.kernel import ExactKernel
from gatherlab.model.configuration import Configuration
from gatherlab.geometry.canonical import labelled_similarity
from gatherlab.geometry.similarity import find_similarity
from gatherlab.viz.plot import plot_certificate

K = ExactKernel()
ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "certificates"


def right_isosceles(m: int) -> Certificate:
    """Three groups of m robots on a right isosceles triangle under the plain
    round-robin scheduler of the groups (group 0, 1, 2, 0, 1, 2, ...), each
    move all the way to the centre of the smallest enclosing circle.

    After group 0's first move the configuration is similar, robot for robot
    (identity relabelling), to the one three moves later: a loop of one whole
    round from instant 1, so the execution is round-robin forever (fairness
    bound 3, checked by ``certify`` on the loop repeated with its relabelling)."""
    alg = get_algorithm("dieudonne-petit")
    corners = [(Fraction(1), Fraction(1)), (Fraction(0), Fraction(1)), (Fraction(0), Fraction(2))]
    start = Configuration(tuple(c for c in corners for _ in range(m)))
    configs, steps = [start], []
    for g in (0, 1, 2, 0):
        config = configs[-1]
        active = set(range(g * m, (g + 1) * m))
        s = transition(config, active, frames={r: identity_frame(config.positions[r], K) for r in active},
                       algorithm=alg, kernel=K, detection="strong", stop=lambda r, q, d: Fraction(1))
        assert s.case == "sec-no-inside"
        steps.append({"active": sorted(active), "stops": {str(r): "1" for r in sorted(active)}, "frames": {}})
        configs.append(s.after)
    (z, reflect, w), perm = find_similarity(configs[1].positions, configs[4].positions)
    assert perm == list(range(3 * m)), perm  # robot for robot: the round-robin order repeats as it is
    n = 3 * m
    return Certificate.non_gathering(
        algorithm=alg.name, n=n,
        model={"scheduler": "round-robin over the three groups", "fairness_bound": 3, "movement": "rigid",
               "sigma": ["1"] * n, "multiplicity": "strong", "frames": "any"},
        start_shape="right isosceles triangle", initial=start.positions, steps=steps, loop_start=1,
        permutation=perm, similarity=(z, reflect, w), claims=["der", "theorem"],
        detail="every robot stays on the SEC; each group in turn reaches the SEC centre, which makes a right "
               "isosceles triangle again, smaller by 1/sqrt(2) at every move")


def global_turning_loop() -> Certificate:
    """The round-robin loop of common chirality that ``hunt --n 3 --lattice`` finds
    (robots 1, 2, 0 in turn, rigid moves, from the right isosceles triangle (−2, −2),
    (−2, −1), (−1, −2)) played with every robot in the one global frame: a pass
    turns it by 45°, so eight passes (24 instants) come back to a homothety of the
    start, scale 1/4096, a loop under global frames."""
    alg = get_algorithm("dieudonne-petit")
    start = Configuration(((Fraction(-2), Fraction(-2)), (Fraction(-2), Fraction(-1)), (Fraction(-1), Fraction(-2))))
    configs, steps = [start], []
    one = {"cos": "1", "sin": "0", "scale": "1", "mirror": False}
    for t in range(24):
        r = (1, 2, 0)[t % 3]
        config = configs[-1]
        s = transition(config, {r}, frames={r: identity_frame(config.positions[r], K)}, algorithm=alg, kernel=K,
                       detection="strong", stop=lambda r, q, d: Fraction(1))
        steps.append({"active": [r], "stops": {str(r): "1"}, "frames": {str(r): one}})
        configs.append(s.after)
    (z, reflect, w), perm = labelled_similarity(configs[0].positions, [0] * 3, configs[-1].positions, [0] * 3,
                                               "homothety")
    return Certificate.non_gathering(
        algorithm=alg.name, n=3,
        model={"timing": "ssync", "scheduler": "round-robin", "fairness_bound": 3, "movement": "rigid",
               "sigma": ["1/64"] * 3, "multiplicity": "strong", "frames": "global"},
        start_shape="grid [-2, 2]^2, class 4", initial=start.positions, steps=steps, loop_start=0,
        permutation=perm, similarity=(z, reflect, w), claims=["der", "theorem"], seed=0,
        detail="configuration 24 is similar to configuration 0")


#: The searches behind docs/certificates, each with its command as docs/findings.md and
#: scripts/hunt_paper.sh give it (aside from the options that change no answer: --jobs, --budget,
#: --out, --json). Every certificate ``SEARCH--FILE.json`` of docs/certificates is the FILE that search
#: wrote.
SEARCHES = {
    "dieudonne-petit": "--algorithm dieudonne-petit --n 3-11 --search random --seed 2026 --episodes 4000",
    "dieudonne-petit-rigid": "--algorithm dieudonne-petit --n 3-9 --search random --movement rigid --seed 2027 "
                             "--episodes 4000",
    "dieudonne-petit-sigma-half": "--algorithm dieudonne-petit --n 3-9 --search random --sigma 1/2 --seed 2028 "
                                  "--episodes 2000",
    "dieudonne-petit-chirality": "--algorithm dieudonne-petit --n 3-9 --search random --frames chirality "
                                 "--seed 2029 --episodes 2000",
    **{v: f"--algorithm {v} --n 3-9 --search random --seed 7 --episodes 1500"
       for v in ("dp-careless-maxp1", "dp-careless-maxp2", "dp-ignore-closest", "dp-restless", "dp-all-boundary",
                 "dp-halfway")},
}
#: the certificates built here, not found by a search
CONSTRUCTED = {**{f"dieudonne-petit-right-isosceles-n{3 * m}": (lambda m=m: right_isosceles(m)) for m in (1, 3, 5)},
               "dieudonne-petit-global--non-gathering-n3": global_turning_loop}


def kept(folder: Path) -> dict[str, Path]:
    """What docs/ keeps of a search's output folder: every artefact, and for every
    claim the certificate with the smallest n; of the search ``dieudonne-petit``
    every bivalent one too (the impossibility is shown once: the other searches'
    bivalent certificates are left out)."""
    best: dict = {}
    for path in sorted(folder.glob("*.json")):
        if path.name == "index.json":
            continue
        m = re.fullmatch(r"(.*)-n(\d+)", path.stem)
        claim, n = (m.group(1), int(m.group(2))) if m else (path.stem, 0)
        if claim == "bivalent" and folder.name != "dieudonne-petit":
            continue
        keep_all = folder.name.startswith("dieudonne-petit") and (claim == "bivalent" or not m)
        key = (claim, n if keep_all else None)
        if key not in best or n < best[key][0]:
            best[key] = (n, path)
    return {f"{folder.name}--{path.stem}": path for _, path in best.values()}


def run_search(name: str, results: Path, jobs: int) -> Path:
    """``gatherlab hunt`` with the search's command, into ``results/name`` (replaced)."""
    import shutil
    import subprocess

    out, new = results / name, results / f".{name}.running"
    results.mkdir(parents=True, exist_ok=True)
    if new.exists():
        shutil.rmtree(new)
    command = ["hunt", *SEARCHES[name].split(), "--jobs", str(jobs), "--budget", "86400", "--json"]
    proc = subprocess.run([sys.executable, "-m", "gatherlab", *command, "--out", str(new)], capture_output=True,
                          text=True)
    if proc.returncode != 0:  # the search's earlier output, if any, is kept as it was
        shutil.rmtree(new, ignore_errors=True)
        last = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
        print(f"make_finding_certificates: gatherlab {' '.join(command)} failed (status {proc.returncode}): {last}",
              file=sys.stderr)
        sys.exit(1)
    if out.exists():
        shutil.rmtree(out)
    new.rename(out)
    (results / f"{name}.json").write_text(proc.stdout.replace(str(new), str(out)))
    print(f"gatherlab {' '.join(command)} --out {out}", flush=True)
    return out


def write(name: str, cert: dict) -> None:
    (DOCS / f"{name}.json").write_text(json.dumps(cert, indent=1) + "\n")
    if "float_trace" in cert:  # an artefact, not a certificate: both traces of a float/exact disagreement
        return
    verdict = check(cert)
    plot_certificate(cert, DOCS / f"{name}.png")
    print(f"{name}: {verdict}", flush=True)


def main(names: list[str], results: Path, jobs: int, run: bool) -> None:
    DOCS.mkdir(parents=True, exist_ok=True)
    for name, build in CONSTRUCTED.items():
        write(name, build().to_dict())
    for name in names:
        folder = run_search(name, results, jobs) if run else results / name
        for old in [*DOCS.glob(f"{name}--*.json"), *DOCS.glob(f"{name}--*.png")]:
            old.unlink()  # (a certificate the search no longer keeps is not left behind)
        for cert_name, path in kept(folder).items():
            data = json.loads(path.read_text())
            write(cert_name, data if "float_trace" in data else Certificate.load(path).to_dict())


def upgrade() -> None:
    """Every certificate of an older format, read and written in the current one
    (a file already current is left as its command wrote it)."""
    for path in sorted([*DOCS.glob("*.json"), *DOCS.glob("async/*.json"), *(ROOT / "docs" / "verdicts").glob("*.json")]):
        data = json.loads(path.read_text())
        if data.get("format", data.get("certificate", {}).get("format")) == FORMAT_3:
            continue
        if "float_trace" in data:  # an artefact: its certificate is upgraded
            data["certificate"] = Certificate.from_dict(data["certificate"], f"{path}: certificate").to_dict()
        else:
            data = Certificate.load(path).to_dict()
        path.write_text(json.dumps(data, indent=1) + "\n")  # (as the hunts and compare write them)
        print(f"{path}: {data.get('format', data.get('certificate', {}).get('format'))}")


#: docs/certificates/async: each file and the one command that made it (as docs/findings.md and
#: docs/model.md name them), with the certificate of its output folder it keeps
ASYNC_HUNTS = {
    "dieudonne-petit-cas1-n3": ("hunt --timing async --algorithm dieudonne-petit --n 3 --episodes 100 --seed 1",
                                "async-cas1-n3"),
    "dieudonne-petit-non-gathering-n3": ("hunt --timing async --algorithm dieudonne-petit --n 3 --episodes 100 "
                                         "--seed 0", "async-non-gathering-n3"),
    "gather-r2-non-gathering-n3": ("hunt --timing async --algorithm gather-r2 --n 3 --episodes 100 --seed 0",
                                   "async-non-gathering-n3"),
    "viglietta-2-cm-atomic-rigid-n2": ("hunt --algorithm viglietta-2 --n 2 --timing async --async-model cm-atomic "
                                       "--movement rigid --episodes 500 --seed 1", "async-non-gathering-n2"),
    "gather-r2-crash-non-gathering-n3": ("hunt --algorithm gather-r2 --n 3 --crash 1 --episodes 20 --seed 0",
                                         "async-non-gathering-n3"),
}


def async_certificates(target: Path = DOCS / "async") -> None:
    """Every certificate of docs/certificates/async, written again (into ``target``)
    by the command that found it (seconds each: their searches are random ASYNC
    episodes with a seed), and checked."""
    import shutil
    import subprocess
    import tempfile

    for name, (command, found) in ASYNC_HUNTS.items():
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([sys.executable, "-m", "gatherlab", *command.split(), "--out", tmp], check=True,
                           capture_output=True, cwd=ROOT)
            shutil.copyfile(Path(tmp) / f"{found}.json", target / f"{name}.json")
        ok, words = certify_file(target / f"{name}.json")
        assert ok, (name, words)
        print(f"{name}: gatherlab {command}: {words}")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2 (argparse prints its usage block first)
        refuse(message)


def refuse(message: str) -> None:
    print(f"make_finding_certificates: {message}", file=sys.stderr)
    sys.exit(2)


if __name__ == "__main__":
    ap = _Parser(description=__doc__.splitlines()[0])
    ap.add_argument("searches", nargs="*", metavar="SEARCH", help=f"of: {', '.join(SEARCHES)} (default: all)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--from", dest="results", type=Path, help="the searches' output folders, already written")
    ap.add_argument("--async", dest="asynchronous", action="store_true", help="docs/certificates/async only")
    ap.add_argument("--upgrade", action="store_true", help="every certificate read and written again")
    args = ap.parse_args()
    if (args.upgrade or args.asynchronous) and (args.searches or args.results is not None):
        refuse(f"{'--upgrade' if args.upgrade else '--async'} takes no SEARCH and no --from")
    unknown = [s for s in args.searches if s not in SEARCHES]
    if unknown:
        refuse(f"no search {unknown[0]!r}: one of {', '.join(SEARCHES)}")
    if not 1 <= args.jobs <= 256:
        refuse(f"--jobs is 1 to 256, got {args.jobs}")
    names = args.searches or list(SEARCHES)
    missing = [n for n in names if args.results is not None and not (args.results / n).is_dir()]
    if missing:
        refuse(f"--from {args.results}: no folder {missing[0]!r} in it (scripts/hunt_paper.sh writes them)")
    if args.upgrade:
        upgrade()
    elif args.asynchronous:
        async_certificates()
    else:
        main(names, args.results or ROOT / "hunt-results", args.jobs, args.results is None)

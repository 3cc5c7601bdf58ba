"""Build, check and draw the certificates that docs/findings.md cites.

    .venv/bin/python scripts/make_finding_certificates.py [hunt-results]
    .venv/bin/python scripts/make_finding_certificates.py --upgrade
    .venv/bin/python scripts/make_finding_certificates.py --async

With ``--upgrade``, every certificate already in ``docs/certificates``,
``docs/certificates/async`` and ``docs/verdicts`` (and the certificate inside each
artefact) is read through :class:`Certificate` and written again in the current
format, unchanged otherwise (the searches that made them take hours; reading a
file upgrades it, and ``certify`` checks the result). With ``--async``, every
certificate of ``docs/certificates/async`` is written again by the hunt that
found it (:data:`ASYNC_HUNTS`: seconds each).

The right-isosceles loop of the paper's algorithm is written for n = 3 (as the
hunt found it) and for n = 9 and n = 15 (three co-located groups of 3 and 5),
by replaying the round-robin schedule of the groups with full moves through the
engine and closing the loop with the exact similarity search.
"""
import json
import re
import sys
from fractions import Fraction
from pathlib import Path

from gatherlab.algorithms import get_algorithm
from gatherlab.claims.certificate import Certificate
from gatherlab.claims.certify import certify_file, check
from gatherlab.engine.transition import transition
from gatherlab.geometry.frames import identity_frame
from gatherlab.geometry.kernel import ExactKernel
from gatherlab.model.configuration import Configuration
from gatherlab.geometry.similarity import find_similarity
from gatherlab.viz.plot import plot_certificate

K = ExactKernel()
DOCS = Path("docs/certificates")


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


def main(results: Path):
    DOCS.mkdir(parents=True, exist_ok=True)
    written = {}
    for m in (1, 3, 5):
        written[f"dieudonne-petit-right-isosceles-n{3 * m}"] = right_isosceles(m).to_dict()
    # what the hunts found: for every search and claim, the certificate with the
    # smallest n (and, for the paper's algorithm, every bivalent one and artefact)
    best: dict = {}
    for path in sorted(results.glob("*/*.json")) if results.exists() else []:
        m = re.fullmatch(r"(.*)-n(\d+)", path.stem)
        claim, n = (m.group(1), int(m.group(2))) if m else (path.stem, 0)
        keep_all = path.parent.name.startswith("dieudonne-petit") and (claim == "bivalent" or not m)
        key = (path.parent.name, claim, n if keep_all else None)
        if key not in best or n < best[key][0]:
            best[key] = (n, path)
    for _, path in best.values():
        if path.stem.startswith("bivalent") and path.parent.name != "dieudonne-petit":
            continue  # the impossibility is shown once, for the paper's algorithm
        if "artefact" in path.stem:
            written[f"{path.parent.name}--{path.stem}"] = json.loads(path.read_text())
        else:
            written[f"{path.parent.name}--{path.stem}"] = Certificate.load(path).to_dict()
    for name, cert in written.items():
        if "artefact" in name:  # not a certificate: both traces of a float/exact disagreement
            (DOCS / f"{name}.json").write_text(json.dumps(cert, indent=1) + "\n")
            continue
        verdict = check(cert)
        (DOCS / f"{name}.json").write_text(json.dumps(cert, indent=1) + "\n")
        plot_certificate(cert, DOCS / f"{name}.png")
        print(f"{name}: {verdict}")


def upgrade() -> None:
    for path in sorted([*DOCS.glob("*.json"), *DOCS.glob("async/*.json"), *Path("docs/verdicts").glob("*.json")]):
        data = json.loads(path.read_text())
        if "float_trace" in data:  # an artefact: its certificate is upgraded
            data["certificate"] = Certificate.from_dict(data["certificate"], f"{path}: certificate").to_dict()
        else:
            data = Certificate.load(path).to_dict()
        path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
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


def async_certificates() -> None:
    """Every certificate of docs/certificates/async, written again by the command
    that found it (seconds each: their searches are random ASYNC episodes with a
    seed), and checked."""
    import shutil
    import subprocess
    import tempfile

    target = DOCS / "async"
    for name, (command, found) in ASYNC_HUNTS.items():
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([sys.executable, "-m", "gatherlab", *command.split(), "--out", tmp], check=True,
                           capture_output=True)
            shutil.copyfile(Path(tmp) / f"{found}.json", target / f"{name}.json")
        ok, words = certify_file(target / f"{name}.json")
        assert ok, (name, words)
        print(f"{name}: gatherlab {command}: {words}")


if __name__ == "__main__":
    if sys.argv[1:] == ["--upgrade"]:
        upgrade()
    elif sys.argv[1:] == ["--async"]:
        async_certificates()
    else:
        main(Path(sys.argv[1] if len(sys.argv) > 1 else "hunt-results"))

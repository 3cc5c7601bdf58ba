"""Build, check and draw the certificates that docs/findings.md cites.

    .venv/bin/python scripts/make_finding_certificates.py [hunt-results]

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
from gatherlab.claims.certify import check
from gatherlab.engine.transition import transition
from gatherlab.geometry.frames import identity_frame
from gatherlab.geometry.kernel import ExactKernel
from gatherlab.model.configuration import Configuration
from gatherlab.search.similarity import find_similarity
from gatherlab.viz.plot import plot_certificate

K = ExactKernel()
DOCS = Path("docs/certificates")


def right_isosceles(m: int) -> dict:
    """Three groups of m robots on a right isosceles triangle; each group in turn
    moves (all the way) to the centre of the smallest enclosing circle."""
    alg = get_algorithm("dieudonne-petit")
    corners = [(Fraction(1), Fraction(1)), (Fraction(0), Fraction(1)), (Fraction(0), Fraction(2))]
    start = Configuration(tuple(c for c in corners for _ in range(m)))
    config, steps = start, []
    for g in range(3):
        active = set(range(g * m, (g + 1) * m))
        s = transition(config, active, frames={r: identity_frame(config.positions[r], K) for r in active},
                       algorithm=alg, kernel=K, detection="strong", stop=lambda r, q, d: Fraction(1))
        assert s.case == "sec-no-inside"
        steps.append({"active": sorted(active), "stops": {str(r): "1" for r in sorted(active)}, "frames": {}})
        config = s.after
    (z, reflect, w), perm = find_similarity(start.positions, config.positions)
    n = 3 * m
    f = lambda x: str(Fraction(x))  # noqa: E731
    return {"format": "gatherlab-certificate-1", "kind": "non-gathering", "algorithm": "dieudonne-petit",
            "n": n, "model": {"scheduler": "round-robin over the three groups", "fairness_bound": 3,
                              "movement": "rigid", "sigma": ["1"] * n, "multiplicity": "strong",
                              "frames": "any"},
            "start_shape": "right isosceles triangle", "initial": [[f(x), f(y)] for x, y in start.positions],
            "steps": steps, "loop_start": 0, "permutation": perm,
            "similarity": {"z": [f(z[0]), f(z[1])], "reflect": reflect, "w": [f(w[0]), f(w[1])]},
            "scale_squared": f(z[0] ** 2 + z[1] ** 2), "claims": ["der", "theorem"],
            "detail": "every robot stays on the SEC; each group in turn reaches the SEC centre, which makes "
                      "a right isosceles triangle again, smaller by 1/sqrt(2)"}


def main(results: Path):
    DOCS.mkdir(parents=True, exist_ok=True)
    written = {}
    for m in (1, 3, 5):
        cert = right_isosceles(m)
        written[f"dieudonne-petit-right-isosceles-n{3 * m}"] = cert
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
        written[f"{path.parent.name}--{path.stem}"] = json.loads(path.read_text())
    for name, cert in written.items():
        if "artefact" in name:  # not a certificate: both traces of a float/exact disagreement
            (DOCS / f"{name}.json").write_text(json.dumps(cert, indent=1) + "\n")
            continue
        verdict = check(cert)
        (DOCS / f"{name}.json").write_text(json.dumps(cert, indent=1) + "\n")
        plot_certificate(cert, DOCS / f"{name}.png")
        print(f"{name}: {verdict}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "hunt-results"))

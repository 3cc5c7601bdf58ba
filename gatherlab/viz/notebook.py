"""gatherlab in Jupyter: HTML displays, the inline player, results as DataFrames.

* :func:`player` — the player of ``gatherlab animate`` (the same self-contained
  page) for a run result, a certificate (a dict or a file) or a trace, embedded
  in the notebook as an ``<iframe srcdoc>``: no server, no network.
* :class:`Results` — what :func:`gatherlab.simulate_many` returns: the list of
  its :class:`~gatherlab.engine.RunResult` values, with :meth:`Results.to_pandas`
  giving the sweep's Parquet columns (docs/sweep.md), one row per run.
* :class:`HuntResult` — what :func:`gatherlab.hunt` returns: the hunt's report,
  its volume and its certificates, displayed as the table ``gatherlab hunt``
  prints.
* HTML displays for :class:`~gatherlab.engine.RunResult` (a summary table and the
  inline player), :class:`~gatherlab.claims.certificate.Certificate` (its verdict
  and its player) and :class:`VerdictTable` (``docs/verdicts.md``'s headline).

Nothing here is imported by the core: the package's ``__init__`` installs the
displays (:func:`install`), and the player is built only when a notebook asks for
it.
"""
from __future__ import annotations

import html as _html
import json
import tempfile
from pathlib import Path
from typing import Any

from ..claims.certificate import Certificate
from ..claims.certify import certify
from ..engine import outcome as _outcome
from ..engine.outcome import RunResult
from ..errors import GatherlabError
from ..experiments.runspec import RunSpec
from ..experiments.sweep import results_frame
from ..search.compare import NOTHING_FOUND
from .animate import film_of, html, thin
from .trace import run_with_trace

#: the frames of an inline player (its page grows with them: a notebook keeps it)
FRAMES = 200


class Player:
    """A player page, shown inline by Jupyter (``_repr_html_``); ``page`` is the
    whole HTML document, as ``gatherlab animate --out FILE.html`` writes it."""

    def __init__(self, page: str, title: str):
        self.page, self.title = page, title

    def _repr_html_(self) -> str:
        return (f'<iframe title="{_html.escape(self.title)}" style="width: 100%; height: 560px; border: 0" '
                f'srcdoc="{_html.escape(self.page, quote=True)}"></iframe>')

    def __repr__(self) -> str:
        return f"Player({self.title!r}, {len(self.page):,} characters of HTML)"

    def save(self, path) -> Path:
        """Write the page to ``path`` (an .html file anyone can open)."""
        path = Path(path)
        path.write_text(self.page, encoding="utf-8")
        return path


def player(source: Any, *, passes: int = 6, frames: int = FRAMES) -> Player:
    """The player of ``source``: a :class:`RunResult` (run again from its spec with a
    trace: the same execution), a certificate (a dict, a :class:`Certificate` or a
    file) or a trace file (``.jsonl``)."""
    with tempfile.TemporaryDirectory() as tmp:
        if isinstance(source, RunResult):
            if not source.spec:
                raise GatherlabError("this result has no spec to run again (a run of more than 100,000 robots "
                                     "from a file): write a trace with gatherlab run --trace instead")
            path = Path(tmp) / "run.jsonl"
            run_with_trace(RunSpec.from_dict(source.spec), path)
        elif isinstance(source, (dict, Certificate)):
            path = Path(tmp) / "certificate.json"
            data = source.to_dict() if isinstance(source, Certificate) else source
            path.write_text(json.dumps(data), encoding="utf-8")
        else:
            path = Path(source)
        film = thin(film_of(path, passes), frames)
        return Player(html(film), film["title"])


def _table(rows) -> str:
    cells = "".join(f"<tr><th style='text-align:left'>{_html.escape(str(k))}</th>"
                    f"<td style='text-align:left'>{_html.escape(str(v))}</td></tr>" for k, v in rows)
    return f"<table>{cells}</table>"


def run_html(r: RunResult) -> str:
    """A run's summary as an HTML table, and its inline player when it can be run again."""
    p = r.parameters or {}
    rows = [("algorithm", p.get("algorithm")), ("n", r.n), ("outcome", str(r.outcome)),
            ("instants" if r.unit == "instant" else "events", r.instants), ("epochs", r.epochs),
            ("model", ", ".join(str(p[k]) for k in ("scheduler", "movement", "arithmetic", "frames", "multiplicity")
                                if k in p)), ("seed", r.seed), ("engine", r.engine)]
    if r.cycle:
        rows.append(("cycle", ", ".join(f"{k} {v}" for k, v in r.cycle.items() if k != "certificate")))
    if r.point:
        rows.append(("gathering point", f"({r.point[0]}, {r.point[1]})"))
    if r.violations:
        rows.append(("claims failed", ", ".join(sorted({v['claim'] for v in r.violations}))))
    body = _table(rows)
    if r.spec and r.n <= 1000:
        try:
            body += player(r)._repr_html_()
        except GatherlabError as e:
            body += f"<p>(no player: {_html.escape(str(e))})</p>"
    return body


def certificate_html(c: Certificate) -> str:
    """A certificate's verdict (the certifier's words) and its inline player."""
    try:
        verdict = certify(c)
    except Exception as e:  # noqa: BLE001 - an invalid certificate is shown as such
        verdict = f"invalid: {e}"
    return _table([("algorithm", c.algorithm), ("kind", c.kind), ("verdict", verdict)]) + player(c)._repr_html_()


class Results(list):
    """The results of :func:`gatherlab.simulate_many`, in seed order (a list of
    :class:`RunResult`), with a table view."""

    def to_pandas(self):
        """One row per run with the sweep's Parquet columns (docs/sweep.md): the
        model's fields, the outcome and the metrics, the run's spec."""
        return results_frame(self)

    def __repr__(self) -> str:
        outcomes: dict = {}
        for r in self:
            outcomes[str(r.outcome)] = outcomes.get(str(r.outcome), 0) + 1
        said = ", ".join(f"{v} {k}" for k, v in sorted(outcomes.items()))
        return f"Results({len(self)} runs: {said or 'none'})"

    def _repr_html_(self) -> str:
        if not self:
            return "<p>no runs</p>"
        return self.to_pandas()[["seed", "n", "outcome", "instants", "epochs", "engine"]].to_html(index=False)


class HuntResult:
    """What :func:`gatherlab.hunt` returns: ``report`` (the dict ``hunt --json``
    prints), ``complete``, ``volume`` (by n: episodes and how each ended; the
    systematic searches in words), ``claims`` and ``certificates`` (each found
    certificate by ``CLAIM-nN``, the impossibility's as ``bivalent-nN``)."""

    def __init__(self, report: dict, certificates: dict, text: str):
        self.report, self.certificates, self.text = report, certificates, text
        self.complete = bool(report.get("complete", True))
        self.claims = report.get("claims", {})
        self.volume = {"by_n": report.get("by_n", {}), "systematic": [v.get("words") for v in
                                                                      report.get("systematic") or []]}

    def __repr__(self) -> str:
        broken = [c for c, v in self.claims.items() if v.get("status") == "broken"]
        return (f"HuntResult({self.report.get('algorithm')}, {'complete' if self.complete else 'INCOMPLETE'}, "
                f"{len(self.certificates)} certificate(s), broken: {', '.join(broken) or 'none'})")

    def __str__(self) -> str:
        return self.text

    def _repr_html_(self) -> str:
        return f"<pre>{_html.escape(self.text)}</pre>"

    def certificate(self, key: str) -> Certificate:
        """One found certificate as a :class:`Certificate` (``CLAIM-nN``)."""
        if key not in self.certificates:
            raise GatherlabError(f"no certificate {key!r} (found: {', '.join(self.certificates) or 'none'})")
        return Certificate.from_dict(self.certificates[key], source=key)


class VerdictTable:
    """A verdict table (the JSON ``gatherlab compare`` writes, e.g.
    ``docs/verdicts.json``), shown as its headline; ``rows`` as a DataFrame."""

    def __init__(self, path):
        self.path = Path(path)
        try:
            self.data = json.loads(self.path.read_text(encoding="utf-8"))
            self.rows = self.data["rows"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise GatherlabError(f"{path}: not a verdict table ({type(e).__name__})") from None

    def to_pandas(self):
        import pandas as pd  # noqa: PLC0415 - (an extra: only a notebook asks for it)
        return pd.DataFrame([{k: v for k, v in r.items() if k in ("algorithm", "model", "verdict", "proved",
                                                                   "certificate")} for r in self.rows])

    def __repr__(self) -> str:
        return f"VerdictTable({self.path.name}: {len(self.rows)} rows, {len(self.data.get('algorithms', []))} algorithms)"

    def _repr_html_(self) -> str:
        out = []
        for a in self.data.get("algorithms", []):
            rows = [r for r in self.rows if r["algorithm"] == a]
            bad = [r for r in rows if r["verdict"] not in NOTHING_FOUND]
            out.append((a, bad[0]["model"] + ": " + bad[0]["verdict"] if bad else "none: survives everything tried",
                        f"{len(rows) - len(bad)} of {len(rows)}"))
        cells = "".join(f"<tr><td><code>{_html.escape(a)}</code></td><td>{_html.escape(w)}</td><td>{k}</td></tr>"
                        for a, w, k in out)
        return ("<table><tr><th>algorithm</th><th>weakest model with a certificate</th><th>models without one</th>"
                f"</tr>{cells}</table>")


def install() -> None:
    """The HTML displays of the core's types (called once by the package)."""
    _outcome.HTML["run"] = run_html
    Certificate._repr_html_ = certificate_html  # type: ignore[attr-defined]

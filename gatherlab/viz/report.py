"""``gatherlab report``: tables and figures of a sweep's dataset.

It reads ``DIR/data`` (pandas, through pyarrow) and writes to ``DIR/report``
(or ``out``):

* ``summary.md`` and ``summary.csv``: one line per model (the combination of the
  swept fields other than the seed) with the runs, the share of each outcome,
  the failures, and the mean instants and epochs to gather with their 95 %
  confidence intervals (Student's t over the gathered runs) and the medians;
* ``instants_vs_n.png`` and ``epochs_vs_n.png``: the mean against n, one line per
  model, the 95 % intervals as error bars (when n is swept);
* ``outcomes.png``: the share of each outcome per model;
* ``instants_hist.png``: the distribution of the instants to gather, per model;
* ``slowest.md``: the slowest runs, each with its spec written to
  ``slowest/KEY.json`` and the command that runs it again
  (``gatherlab run --spec``).

A model's name lists its swept values, ``scheduler=random, movement=rigid``.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

from ..errors import GatherlabError
from ..experiments.sweep import FIELDS, read
from ..inputs import load_json, plain, read_json
from ..outputs import atomic, write_text

SLOWEST = 10
_SAFE_KEY = re.compile(r"[0-9a-f]{1,64}")  # a run's key names its spec file
#: the most bins of the histogram of instants (past that many instants, bins are wider than one)
MAX_BINS = 200
#: the columns the report reads, and what they hold
_NEEDS = {"key": "text", "seed": "number", "outcome": "text", "instants": "number", "epochs": "number",
          "spec": "text"}


def _swept(df, folder) -> list[str]:
    """The spec fields the sweep varies (from its ``sweep.json``: the fields whose
    given values differ between grid points; else those that vary in the data),
    n last (it is the x axis)."""
    try:
        points = [p for p in plain(read_json(Path(folder) / "sweep.json", "sweep record"))["points"]
                  if isinstance(p, dict)]  # (a record edited by hand may hold anything)
        given = {k for p in points for k in p}
        cols = [f for f in FIELDS if f in given and f != "seed" and f in df.columns
                and len({json.dumps(p.get(f), sort_keys=True) for p in points}) > 1]
    except (GatherlabError, ValueError, KeyError, TypeError):  # no record, or not one: what the data varies
        cols = [f for f in FIELDS if f in df.columns and f != "seed" and df[f].nunique(dropna=False) > 1]
    return [c for c in cols if c != "n"] + (["n"] if "n" in cols else [])


def _check_dataset(df, folder) -> None:
    """The columns the report reads must be there and hold what a sweep writes
    (a Parquet file of another program is refused in one line, not half drawn)."""
    from pandas.api.types import is_bool_dtype, is_numeric_dtype
    for col, kind in _NEEDS.items():
        if col not in df.columns:
            raise GatherlabError(f"{folder}: not a gatherlab sweep's dataset (it has no column {col!r})")
        values = df[col]
        if kind == "number" and (not is_numeric_dtype(values) or is_bool_dtype(values)):
            raise GatherlabError(f"{folder}: not a gatherlab sweep's dataset (its column {col!r} does not hold "
                                 f"numbers)")
        if kind == "text" and not values.dropna().map(lambda v: isinstance(v, str)).all():
            raise GatherlabError(f"{folder}: not a gatherlab sweep's dataset (its column {col!r} does not hold "
                                 f"text)")
    done = df[df.outcome != "error"]
    if done.instants.isna().any() or done.epochs.isna().any():
        raise GatherlabError(f"{folder}: not a gatherlab sweep's dataset (a run that is not an error has no "
                             f"instants or epochs)")
    if (df.instants.dropna() < 0).any() or (df.epochs.dropna() < 0).any():
        raise GatherlabError(f"{folder}: not a gatherlab sweep's dataset (a negative count of instants or epochs)")


def _save(fig, path: Path) -> None:
    with atomic(path, "report's figure") as tmp:
        fig.savefig(tmp, dpi=110, format="png")


def _model(row, fields) -> str:
    shown = [f"{f}={row[f]}" for f in fields if row[f] is not None and not (isinstance(row[f], float)
                                                                             and math.isnan(row[f]))]
    return ", ".join(shown) or "all runs"


def _ci(values) -> tuple[float, float, float]:
    """(mean, low, high): the 95 % interval of the mean (Student's t)."""
    from scipy import stats
    k = len(values)
    if k == 0:
        return math.nan, math.nan, math.nan
    mean = float(values.mean())
    if k == 1:
        return mean, mean, mean
    half = float(stats.t.ppf(0.975, k - 1) * values.std(ddof=1) / math.sqrt(k))
    return mean, mean - half, mean + half


def summary(df, fields) -> list[dict]:
    """One dict per group of ``fields`` (the models, and n)."""
    out = []
    groups = df.groupby(fields, dropna=False, sort=True) if fields else [((), df)]
    for values, g in groups:
        values = values if isinstance(values, tuple) else (values,)
        gathered = g[g.outcome == "gathered"]
        row = dict(zip(fields, values))
        row["runs"] = len(g)
        row["failures"] = int((g.outcome == "error").sum())
        for outcome, count in g.outcome.value_counts().sort_index().items():
            row[f"share {outcome}"] = round(count / len(g), 4)
        for metric in ("instants", "epochs"):
            mean, lo, hi = _ci(gathered[metric].astype(float))
            row[f"{metric} mean"] = round(mean, 3)
            # the 95 % interval as two numbers (NaN without gathered runs), so that a CSV reader gets numbers
            row[f"{metric} ci_low"], row[f"{metric} ci_high"] = (round(lo, 3), round(hi, 3)) if not math.isnan(mean) \
                else (math.nan, math.nan)
            row[f"{metric} median"] = float(gathered[metric].median()) if len(gathered) else math.nan
        out.append(row)
    return out


def _markdown(rows: list[dict]) -> str:
    cols = []
    for r in rows:
        cols += [c for c in r if c not in cols]
    lines = ["| " + " | ".join(cols) + " |", "|" + " --- |" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join("" if r.get(c) is None or (isinstance(r.get(c), float) and math.isnan(r[c]))
                                       else str(r[c]) for c in cols) + " |")
    return "\n".join(lines)


def report(folder, out=None) -> dict:
    """Write the report of the sweep in ``folder``; what was written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    df = read(folder)
    if df.empty:
        raise GatherlabError(f"{folder}: the sweep's dataset has no rows yet")
    _check_dataset(df, folder)
    out = Path(out) if out is not None else Path(folder) / "report"
    try:
        (out / "slowest").mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise GatherlabError(f"--out: cannot write to folder {out}: {e.strerror or e}") from None
    fields = _swept(df, folder)
    models = [f for f in fields if f != "n"]
    rows = summary(df, fields)
    write_text(out / "summary.csv", pd.DataFrame(rows).to_csv(index=False), "report's summary")
    write_text(out / "summary.md", f"# Sweep summary: {len(df):,} runs\n\n"
                                    f"Grouped by {', '.join(fields) or 'nothing (one model)'}; means and 95 % "
                                    f"intervals (Student's t) over the gathered runs.\n\n" + _markdown(rows) + "\n",
               "report's summary")
    figures = []
    df = df.assign(model=[_model(r, models) for r in df.to_dict("records")])
    if "n" in fields:
        for metric in ("instants", "epochs"):
            fig, ax = plt.subplots(figsize=(7, 4.5))
            for model, g in df[df.outcome == "gathered"].groupby("model", sort=True):
                pts = [(n, *_ci(h[metric].astype(float))) for n, h in g.groupby("n", sort=True)]
                xs = [p[0] for p in pts]
                ys = [p[1] for p in pts]
                err = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
                ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=model)
            ax.set_xlabel("n (robots)")
            ax.xaxis.get_major_locator().set_params(integer=True)
            ax.set_ylabel(f"{metric} to gather (mean, 95 % CI)")
            ax.grid(alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
            fig.tight_layout()
            _save(fig, out / f"{metric}_vs_n.png")
            plt.close(fig)
            figures.append(f"{metric}_vs_n.png")
    shares = df.groupby("model").outcome.value_counts(normalize=True).unstack(fill_value=0)
    fig, ax = plt.subplots(figsize=(7, max(2.5, 0.5 + 0.45 * len(shares))))
    left = [0.0] * len(shares)
    for outcome in shares.columns:
        ax.barh(list(shares.index), shares[outcome], left=left, label=outcome)
        left = [a + b for a, b in zip(left, shares[outcome])]
    ax.set_xlabel("share of runs")
    ax.set_xlim(0, 1)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    _save(fig, out / "outcomes.png")
    plt.close(fig)
    figures.append("outcomes.png")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    gathered = df[df.outcome == "gathered"]
    top = int(gathered.instants.max()) if len(gathered) else 1
    width = max(1, math.ceil((top + 1) / MAX_BINS))  # one bin per instant, or per `width` instants
    bins = range(0, top + width + 1, width)
    for model, g in gathered.groupby("model", sort=True):
        ax.hist(g.instants, bins=bins, histtype="step", label=model)
    ax.set_xlabel("instants to gather" + (f" (bins of {width})" if width > 1 else ""))
    ax.set_ylabel("runs")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out / "instants_hist.png")
    plt.close(fig)
    figures.append("instants_hist.png")
    done = df[df.outcome != "error"]
    slow = done.sort_values(["instants", "key"], ascending=[False, True]).head(SLOWEST)
    lines = ["# The slowest runs", "", "| key | model | n | seed | outcome | instants | epochs | run it again |",
             "| --- | --- | ---: | ---: | --- | ---: | ---: | --- |"]
    for r in slow.to_dict("records"):
        spec_file = out / "slowest" / f"{r['key']}.json"
        try:  # a row's spec as the sweep wrote it: JSON of a table
            spec = load_json(r["spec"], f"the spec of run {r['key']}") if isinstance(r["spec"], str) else None
        except GatherlabError:
            spec = None
        if isinstance(spec, dict) and _SAFE_KEY.fullmatch(str(r["key"])):
            write_text(spec_file, json.dumps(plain(spec), indent=1) + "\n", "run's spec")
            again = f"`gatherlab run --spec {spec_file}`"
        else:
            again = "(its spec in the dataset is not a run's spec)"
        lines.append(f"| {r['key']} | {r['model']} | {r.get('n')} | {r['seed']} | {r['outcome']} | {r['instants']} | "
                     f"{r['epochs']} | {again} |")
    write_text(out / "slowest.md", "\n".join(lines) + "\n", "report's table")
    return {"rows": len(df), "models": sorted(df.model.unique()), "out": str(out), "figures": figures,
            "tables": ["summary.md", "summary.csv", "slowest.md"]}

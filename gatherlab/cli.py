"""The ``gatherlab`` command.

Every error a user can cause (bad option, bad file, model mismatch) ends with one
line on stderr and exit status 2; a warning (e.g. even n) is one line too.
"""
from __future__ import annotations

import dataclasses
import json
import os
import re
import signal
import sys
import tempfile
import threading
import warnings
from pathlib import Path

import click

from .algorithms.base import (capabilities, get_algorithm, plugin_entry_points, registered_algorithms, trust_files, trusted,
                              trusting)
from .algorithms.check import check_algorithm
from .api import decide_all
from .claims.artefact import check_artefact
from .claims.certificate import Certificate
from .claims.certify import Invalid, certify_file
from .claims.certify import certify as certify_certificate
from .engine.loop import Progress
from .engine.outcome import FairnessError, Outcome
from .errors import GatherlabError, suggest
from .experiments.files import read_configuration
from .experiments.run import run as run_spec
from .experiments.runspec import DEFAULTS, RunSpec
from .experiments.runspec import options as spec_options
from .experiments.sweep import CHUNK_ROWS, CHUNK_SECONDS, Sweep
from .experiments.sweep import sweep as run_sweep
from .inputs import MAX_DIGITS, Limits, check_number_text, parse_size, set_limits
from .guard import (PROGRESS_EVERY, OutOfTime, Terminated, TimeLimits, allow_hard_stop, note_signal, on_sigint,
                    on_sigterm, set_time_limits, timeout_error)
from .guard import reset as guard_reset
from .outputs import write_text
from .viz.text import ROUNDED_NOTE, _pt, summary
from .lab.app import serve as serve_lab
from .algorithms.template import render as render_template
from .literature import load_cases, run_case, table
from .policies.movement import STOP_POLICIES
from .engine.schedule_check import check_scheduler
from .policies.faults import FAULT_MODELS
from .policies.schedulers import SCHEDULERS
from .policies.timing import ASYNC_MODELS
from .search import Hunt, format_report
from .search.against import against_file
from .search.compare import ASYNC_NS, VISIBILITY_NS, Compare, markdown
from .search.async_hunt import AsyncHunt
from .search.exhaustive import Exhaustive, run_exhaustive
from .search.hunt import Interrupted, parse_ns
from .viz.animate import FORMATS, animate
from .viz.plot import plot_certificate, plot_run
from .viz.trace import check_replay, run_with_trace, source_trace
from .viz.report import report as sweep_report


class _StrictInt(click.ParamType):
    """A whole number written with the digits 0-9 only (click's int would take
    full-width digits and underscores), at most 4,300 digits."""

    name = "integer"

    def convert(self, value, param, ctx):
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        text = str(value).strip()
        if not _INT.fullmatch(text):
            self.fail(f"{text[:40]!r} is not a whole number (digits 0-9)", param, ctx)
        if len(text) > MAX_DIGITS:
            self.fail(f"{text[:20]}... has more than {MAX_DIGITS} digits", param, ctx)
        return int(text)


class _StrictFloat(click.ParamType):
    """A decimal number written with the digits 0-9 only, within the digit and
    exponent limits of every number gatherlab reads."""

    name = "number"

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            return value
        text = str(value).strip()
        if not _FLOAT.fullmatch(text):
            self.fail(f"{text[:40]!r} is not a number (digits 0-9, a point, an exponent)", param, ctx)
        try:
            check_number_text(text, "")
        except GatherlabError as e:
            self.fail(str(e).removeprefix("number: "), param, ctx)
        return float(text)


_INT = re.compile(r"[+-]?[0-9]+")
_FLOAT = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(inf|infinity|nan)", re.IGNORECASE)
INT, FLOAT = _StrictInt(), _StrictFloat()


def _set_limit(name, convert):
    def callback(ctx, param, value):
        if value is not None:
            set_limits(**{name: convert(value)})
    return callback


def _trust_option(f):
    """``--trust``: the one trust rule. Code the user names on the command line
    runs; code named only inside a file this command reads (a spec, a sweep, a
    trace, a certificate) runs only with --trust."""
    def callback(ctx, param, value):
        if value:
            trust_files()
    return click.option("--trust", is_flag=True, expose_value=False, is_eager=True, callback=callback,
                        help="Run a plugin algorithm that a file (spec, sweep, trace, certificate) names: its code "
                             "runs (without --trust only built-in algorithms named in files run).")(f)


def _limit_options(f):
    """--max-file-size and --max-robots: raise (or lower) the input limits of
    docs/reliability.md for this command."""
    f = click.option("--max-robots", type=INT, default=None, expose_value=False, is_eager=True,
                     callback=_set_limit("max_robots", _at_least_one("--max-robots")),
                     help=f"Refuse more robots than this (default {Limits().max_robots}).")(f)
    return click.option("--max-file-size", default=None, expose_value=False, is_eager=True,
                        callback=_set_limit("max_file_bytes", parse_size),
                        help="Refuse larger input files, e.g. 64M or 2G (default 256M).")(f)


def _set_time_limit(name):
    def callback(ctx, param, value):
        if value is not None:
            set_time_limits(**{name: value})
    return callback


def _decision_time_option(f):
    """--decision-time-limit: how long one decision of a plugin may take."""
    return click.option("--decision-time-limit", type=FLOAT, default=None, expose_value=False, is_eager=True,
                        callback=_set_time_limit("decision"),
                        help=f"Stop a plugin algorithm whose one decision takes longer than this many seconds "
                             f"(default {TimeLimits().decision:g}); a line every {PROGRESS_EVERY:g} s says what "
                             f"is waited for.")(f)


def _time_options(f):
    """--time-limit (one run) and --decision-time-limit (one decision of a plugin)."""
    f = click.option("--time-limit", type=FLOAT, default=None, expose_value=False, is_eager=True,
                     callback=_set_time_limit("run"),
                     help="Stop a run that takes longer than this many seconds of wall time (an error, exit 2; "
                          "in a sweep, a row with error: timeout). Default: none.")(f)
    return _decision_time_option(f)


def _at_least_one(option):
    def convert(v):
        if v < 1:
            raise GatherlabError(f"{option} must be a whole number >= 1, got {v}")
        return v
    return convert


#: the command-line metadata of every RunSpec field (flags, kinds, help): the one source
SPEC_OPTIONS = spec_options()
_CLICK_TYPES = {"int": INT, "float": FLOAT, "path": click.Path(dir_okay=False)}


def _spec_option(name: str, default=None, show_default: bool = False):
    """The flag of RunSpec field ``name``, as RunSpec's metadata states it."""
    o = SPEC_OPTIONS[name]
    kind = {"is_flag": True} if o.kind == "bool" else (
        {"type": _CLICK_TYPES[o.kind]} if o.kind in _CLICK_TYPES else {})
    return click.option(o.flag, o.param, default=default, show_default=show_default, help=o.help, **kind)


def _spec_options(*names: str):
    """The flags of these RunSpec fields (all of them when none is named), in
    RunSpec's order."""
    def decorate(f):
        for name in reversed(names or tuple(SPEC_OPTIONS)):
            f = _spec_option(name)(f)
        return f
    return decorate


def _model_options(f):
    """The model options shared by run and decide (None: the default, see RunSpec)."""
    f = click.option("--json", "as_json", is_flag=True, help="Print one JSON object on stdout.")(f)
    return _spec_options("algorithm", "arithmetic", "tolerance", "frames", "multiplicity", "force", "seed")(f)


@click.group(invoke_without_command=True, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="gatherlab")
@click.pass_context
def cli(ctx):
    """gatherlab: oblivious robots in the Look-Compute-Move model."""
    if ctx.invoked_subcommand is None:
        click.echo(ctx.get_help())


def _parse_multiplicities(text):
    if text is None:
        return None
    parts = [t.strip() for t in text.split(",") if t.strip()]
    if not all(_INT.fullmatch(t) and len(t) <= 18 for t in parts):
        raise GatherlabError(f"--multiplicities must be whole numbers separated by commas, got {text[:40]!r}")
    return tuple(int(t) for t in parts)


def _check_output(path, suffixes, option: str, needs_matplotlib: bool) -> None:
    """An output file is checked before the work, not after it."""
    if path is None:
        return
    if not path.lower().endswith(suffixes):
        raise GatherlabError(f"{option} writes {' or '.join(suffixes)}: give such a file name, got {path!r}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder) or not os.access(folder, os.W_OK):
        raise GatherlabError(f"{option}: cannot write to folder {folder}")
    if os.path.lexists(path):
        if not os.path.isfile(path) or not os.access(path, os.W_OK):
            raise GatherlabError(f"{option}: cannot write {path} (not a writable regular file)")
    else:  # a folder may look writable and refuse new files (/proc): try one
        try:
            with open(path, "xb"):
                pass
            os.remove(path)
        except OSError as e:
            raise GatherlabError(f"{option}: cannot write {path}: {e.strerror or e}") from None
    if needs_matplotlib:
        try:
            import matplotlib  # noqa: F401  (checked before a long run, not after)
        except ImportError:
            raise GatherlabError(f"{option} needs matplotlib: pip install 'gatherlab[plot]'") from None


@cli.command()
@_time_options
@click.option("--spec", "spec_file", type=click.Path(dir_okay=False), default=None,
              help="Re-run a stored spec (a spec JSON, or the output of run --json); no other model option.")
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), default=None,
              help="Write a PNG of the trajectories.")
@click.option("--trace", "trace_file", type=click.Path(dir_okay=False), default=None,
              help="Write the whole execution, instant by instant, as JSON Lines (docs/formats.md, Traces): "
                   "gatherlab replay re-runs it, gatherlab animate draws it.")
@click.option("--fail-on", "fail_on", multiple=True,
              help="Exit 3 when the outcome is this one (repeatable): gathered, budget, cycle, bivalent, "
                   "too-large, precision, range, or not-gathered (any but gathered).")
@click.option("--certificate", "cert_file", type=click.Path(dir_okay=False), default=None,
              help="Write the certificate of a loop up to similarity the run recognises (exact arithmetic, a "
                   "fsync or round-robin scheduler and rigid moves): gatherlab certify FILE checks it.")
@click.option("--progress/--no-progress", default=None,
              help="A progress line on stderr every 5 s (default: when stderr is a terminal).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object on stdout.")
@_spec_options()
@_limit_options
@_trust_option
def run(spec_file, plot_file, trace_file, fail_on, cert_file, progress, as_json, config_file, events_file,
        **options):
    """Run one execution and report its outcome.

    Exit status: 0 done, 1 a monitored claim failed, 2 bad input, 3 an outcome
    named by --fail-on, 130/143 interrupted (docs/reliability.md)."""
    _check_output(plot_file, (".png",), "--plot", True)
    _check_output(trace_file, (".jsonl",), "--trace", False)
    _check_output(cert_file, (".json",), "--certificate", False)
    failing = _fail_on(fail_on)
    given = dict(options, multiplicities=_parse_multiplicities(options["multiplicities"]), events=events_file)
    given = {k: v for k, v in given.items() if v is not None}
    if spec_file is not None:
        if given or config_file:
            names = sorted(given) + (["config"] if config_file else [])
            raise GatherlabError(f"--spec gives the whole run; drop --{names[0].replace('_', '-')}")
        spec = RunSpec.load(spec_file)
    else:
        config = read_configuration(config_file) if config_file else None
        try:
            spec = RunSpec(config=None if config is None else tuple(config), **given)
        except GatherlabError as e:
            raise GatherlabError(_as_flag(str(e))) from None
    show = sys.stderr.isatty() if progress is None else progress
    observers = [Progress(lambda line: click.echo(line, err=True))] if show else []
    if trace_file:
        result = run_with_trace(spec, trace_file, observers=observers, record=plot_file is not None)
    else:
        result = run_spec(spec, record=plot_file is not None, observers=observers)
    if plot_file:
        plot_run(result, plot_file)
    certificate = (result.cycle or {}).get("certificate")
    if cert_file and certificate is not None:
        write_text(cert_file, json.dumps(certificate, indent=1) + "\n", "certificate")
    if as_json:
        d = result.to_dict()
        if config_file:
            d["parameters"] = {**d["parameters"], "config": config_file}
        click.echo(json.dumps(d))
    else:
        caps = capabilities(spec.algorithm_object)
        text = summary(result, plot_file, held=caps.claims + tuple(inv.claim for inv in caps.invariants))
        if trace_file:
            with open(trace_file, encoding="utf-8") as f:
                lines = sum(1 for line in f if line.startswith('{"t":'))  # instants or events
            text += (f"\ntrace: {trace_file} ({lines} "
                     f"{result.unit}s; "
                     f"gatherlab animate {trace_file} --out {Path(trace_file).with_suffix('.html')} draws it)")
        if cert_file:
            text += (f"\ncertificate: {cert_file} (gatherlab certify {cert_file} checks it)" if certificate is not None
                     else "\ncertificate: none written (the run was watched and recognised no loop up to similarity)"
                     if result.parameters.get("loops") == "certified" else
                     "\ncertificate: none written (this run was not watched for loops: only exact runs under fsync "
                     "or round-robin with rigid moves and frames that do not decide are; docs/model.md)")
        click.echo(text)
    if result.violations:
        sys.exit(EXIT_CLAIM_FAILED)
    if result.outcome in failing:
        sys.exit(EXIT_FAIL_ON)


_FIELDS = {f.name for f in dataclasses.fields(RunSpec)}

# The exit codes (docs/reliability.md): 0 done; 1 a claim or certificate failed;
# 2 bad input; 3 an outcome the user asked to treat as failure; 130/143 interrupted.
EXIT_CLAIM_FAILED, EXIT_BAD_INPUT, EXIT_FAIL_ON = 1, 2, 3
FAIL_ON = {"gathered": {Outcome.GATHERED}, "budget": {Outcome.BUDGET}, "cycle": {Outcome.CYCLE},
           "bivalent": {Outcome.BIVALENT}, "too-large": {Outcome.TOO_LARGE}, "precision": {Outcome.PRECISION},
           "range": {Outcome.RANGE},
           "not-gathered": set(Outcome) - {Outcome.GATHERED}}


def _fail_on(names) -> set:
    out: set = set()
    for name in names:
        key = next((k for k, v in FAIL_ON.items() if name == k or (len(v) == 1 and name == str(next(iter(v))))),
                   None)
        if key is None:
            raise GatherlabError(f"--fail-on {suggest(name, FAIL_ON)}")
        out |= FAIL_ON[key]
    return out


def _as_flag(message: str) -> str:
    """A RunSpec message that starts with a field name, with the option's flag instead."""
    head, sep, rest = message.partition(" ")
    return f"--{head.replace('_', '-')}{sep}{rest}" if head in _FIELDS else message


@cli.command("replay")
@_decision_time_option
@_limit_options
@click.argument("trace_file", type=click.Path(dir_okay=False))
@_trust_option
def replay_cmd(trace_file):
    """Re-run a trace (``run --trace``, or a certificate's trace) and check that
    it matches, instant by instant: exit 0 when it does, 1 when it does not."""
    with tempfile.TemporaryDirectory() as tmp:
        ok, message = check_replay(trace_file, Path(tmp) / "again.jsonl")
    click.echo(f"{trace_file}: {message}")
    if not ok:
        sys.exit(EXIT_CLAIM_FAILED)


@cli.command("animate")
@_decision_time_option
@_limit_options
@click.argument("source", type=click.Path(dir_okay=False))
@click.option("--out", "out_file", type=click.Path(dir_okay=False), required=True,
              help="The animation: .gif, .mp4 (needs ffmpeg) or .html (a self-contained player).")
@click.option("--passes", type=INT, default=6, show_default=True,
              help="A non-gathering certificate: play its loop this many more times.")
@click.option("--frames", type=INT, default=300, show_default=True,
              help="At most this many frames, taken evenly from a longer execution (first and last kept).")
@click.option("--fps", type=FLOAT, default=4.0, show_default=True, help=".gif and .mp4: frames per second.")
@click.option("--trace", "trace_out", type=click.Path(dir_okay=False), default=None,
              help="A certificate: also write its trace (JSON Lines) here.")
@click.option("--quiet", is_flag=True, help="No progress.")
@_trust_option
def animate_cmd(source, out_file, passes, frames, fps, trace_out, quiet):
    """Draw an execution: a trace (run --trace), a certificate or an artefact,
    as a GIF, an MP4 or an HTML player with play, step, scrub and speed."""
    _check_output(out_file, FORMATS, "--out", not out_file.lower().endswith(".html"))
    if trace_out:
        _check_output(trace_out, (".jsonl",), "--trace", False)
        if Path(source).suffix == ".jsonl":
            raise GatherlabError("--trace writes the trace of a certificate; SOURCE is a trace already")
        source_trace(source, passes, trace_out)
    rep = animate(source, out_file, passes=passes, frames=frames, fps=fps, quiet=quiet)
    click.echo(f"{rep['out']}: {rep['frames']} frames" + (f", {rep['panels']} panels" if rep["panels"] > 1 else "")
               + f" of {rep['n']} robots" + (f"; trace {trace_out}" if trace_out else ""))


@cli.command()
@_decision_time_option
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--timing", default=None,
              help="ssync (default) | async: FILE is a robot's snapshot at its Look, robots under way seen where "
                   "they are (the Compute is the same; its result is what the robot moves on, however late).")
@click.option("--colours", default=None, help="Luminous robots: their lights (as for run).")
@click.option("--visibility", default=None, help="Limited visibility: each robot sees the robots within V.")
@_model_options
@_limit_options
def decide(file, timing, colours, visibility, algorithm, arithmetic, tolerance, frames, multiplicity, force, seed, as_json):
    """One Compute step for every robot of FILE, each in its own random frame."""
    out = decide_all(read_configuration(file), algorithm=DEFAULTS["algorithm"] if algorithm is None else algorithm,
                     arithmetic=arithmetic or DEFAULTS["arithmetic"], tolerance=tolerance, seed=seed,
                     frames=frames or DEFAULTS["frames"], multiplicity=multiplicity or DEFAULTS["multiplicity"],
                     force=bool(force), timing=timing, colours=colours, visibility=visibility)
    if as_json:
        click.echo(json.dumps(out))
        return
    lit = bool(out["robots"]) and "colour" in out["robots"][0]
    rows = [("robot", "position", "case", "action", "destination") + (("light", "new light") if lit else ())]
    for r in out["robots"]:
        rows.append((str(r["index"]), _pt(r["position"]), r["case"],
                     r["action"] + (" (tie)" if r["tie"] else ""), _pt(r["destination"]))
                    + ((r["colour"], r["new_colour"]) if lit else ()))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    click.echo(f"{out['algorithm']}, {out['arithmetic']} arithmetic, {out['frames']} frames, seed {out['seed']}"
               + ("; ASYNC: each robot's Compute on this snapshot, what it moves on however late"
                  if out["timing"] == "async" else ""))
    for row in rows:
        click.echo("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
    if any("≈" in c for row in rows for c in row):
        click.echo(ROUNDED_NOTE)


@cli.command()
@_decision_time_option
@_spec_option("algorithm", default=DEFAULTS["algorithm"])
@click.option("--n", "ns", default="3-9", show_default=True, help="Robot counts: 5, 3-9 or 3,5,7.")
@click.option("--movement", default="non-rigid", show_default=True,
              help="non-rigid (the adversary picks every stop) or rigid.")
@click.option("--sigma", default=None, help="Non-rigid: σ of every robot (default 1/64).")
@click.option("--frames", default="random", show_default=True,
              help="Frames the adversary may hand out: random (rotations and mirrors), chirality, global.")
@_spec_option("multiplicity", default=DEFAULTS["multiplicity"])
@_spec_option("force", default=False)
@click.option("--fairness-bound", type=INT, default=None,
              help="No robot idles this many instants (default 2n); --timing async: the option of --scheduler.")
@click.option("--seed", type=INT, default=None, help="Seed of the search (default: drawn and reported).")
@click.option("--budget", type=FLOAT, default=None,
              help="An outer guard in seconds of wall time (default: none). The volume searched is counted "
                   "(--episodes, --max-states, --depth); a search the budget cuts says so in its first line and "
                   "its JSON (complete: false).")
@click.option("--episodes", type=INT, default=None, help="Random episodes (default 200).")
@click.option("--max-steps", type=INT, default=40, show_default=True, help="Instants per episode.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="hunt-out", show_default=True,
              help="Folder for certificates and artefacts.")
@click.option("--overwrite", is_flag=True, help="Replace files of an earlier hunt in --out (default: add to them).")
@click.option("--search", default="auto", show_default=True,
              help="auto (systematic for n = 3, then random episodes), systematic or random; with --timing async, "
                   "random (episodes) or exhaustive (every event order of the model, docs/search.md).")
@click.option("--cuts", default=None,
              help="--search exhaustive: the points a move may stop at, e.g. sigma,1/2,whole (default: 1/2,whole for "
                   "rigid moves, sigma,1/2,whole for non-rigid; occupied: every occupied point of the path).")
@click.option("--start-colours", "start_colours", default=None,
              help="--search exhaustive, luminous robots: every (every assignment of the lights, the default) or "
                   "same (each colour on every robot: spin-light's QUASISS starts).")
@click.option("--max-memory", type=FLOAT, default=None,
              help="--search exhaustive: stop when the state store (counted) reaches this many megabytes.")
@click.option("--systematic", "systematic_only", is_flag=True, help="The same as --search systematic.")
@click.option("--box", type=INT, default=None,
              help="Systematic: starts with integer coordinates in [-B, B]^2 (default by n: 2 for n = 3, else 1).")
@click.option("--starts", "start_kind", default="box", show_default=True,
              help="Systematic: box (integer points of --box), line (the integer points of [-B, B] on one line: "
                   "robots on a line, the default of an algorithm of robots on a line), circle (the 12 integer "
                   "points of x²+y²=25 and its centre) or circle:K (those of x²+y²=K and its centre).")
@click.option("--depth", type=INT, default=None, help="Systematic: instants searched with whole moves (default by n).")
@click.option("--partial-depth", type=INT, default=2, show_default=True,
              help="Systematic: instants searched with every stop kind (--stops all, --lattice's non-rigid models).")
@click.option("--max-states", type=INT, default=200_000, show_default=True,
              help="Systematic: stop after this many states (the answer then says how deep it got).")
@click.option("--stops", default="full", show_default=True,
              help="Systematic, non-rigid: full (whole moves) or all (whole moves first, then every stop kind).")
@click.option("--lookahead", type=INT, default=2, show_default=True,
              help="Random episodes: instants the adversary looks ahead when it scores a move.")
@click.option("--jobs", type=INT, default=None, help="Worker processes (default: every core).")
@click.option("--executor", default="process", show_default=True,
              help="process (--jobs on this machine) or dask (the workers of --address).")
@click.option("--address", default=None, help="The Dask scheduler, tcp://HOST:PORT (with --executor dask).")
@click.option("--from", "seed_from", type=click.Path(file_okay=False), default=None,
              help="A folder of certificates whose starts the search tries first.")
@click.option("--lattice", is_flag=True,
              help="Walk the models from the weakest adversary to the strongest and report, for each claim, "
                   "the first that breaks it (systematic search in each).")
@click.option("--timing", default="ssync", show_default=True,
              help="ssync, or async: random ASYNC episodes looking for a broken closure or a loop that never "
                   "gathers (with --episodes, --seed, --k, --k-fair, --frames, --movement, --out).")
@click.option("--k", "k_async", type=INT, default=None, help="--timing async: k-ASYNC.")
@click.option("--k-fair", "k_fair", type=INT, default=None, help="--timing async: k-fair.")
@_spec_option("async_model")
@_spec_option("reads")
@_spec_option("fault_model")
@click.option("--visibility", default=None,
              help="Limited visibility V: random episodes (SSYNC as instants of events, or --timing async) from "
                   "starts scaled to a connected visibility graph, connectivity watched where claimed.")
@click.option("--crash", "crash", type=INT, default=None,
              help="f crash faults: random episodes (SSYNC as instants of events, or --timing async) in which f "
                   "robots crash at random events; the claims are of the correct robots.")
@click.option("--scheduler", "hunt_scheduler", default=None,
              help="A registered scheduler (gatherlab schedulers) that chooses every instant's active robots in "
                   "the random SSYNC episodes, or every event with --timing async (which robot acts, the reads, how "
                   "far a move goes); the adversary keeps the starts and the frames, and in SSYNC the stops "
                   "(default: the adversary chooses everything).")
@click.option("--json", "as_json", is_flag=True, help="Print the final table as one JSON object.")
def hunt(algorithm, ns, movement, sigma, frames, multiplicity, force, fairness_bound, seed, budget, hunt_scheduler,
         episodes, max_steps, out_dir, overwrite, search, cuts, start_colours, max_memory, systematic_only, box,
         start_kind, depth, partial_depth,
         max_states,
         stops, lookahead, jobs, executor, address, seed_from, lattice, timing, k_async, k_fair, async_model, reads,
         fault_model, visibility, crash, as_json):
    """Search adversarially for executions that break a claim or never gather."""
    if timing not in ("ssync", "async"):
        raise GatherlabError(f"--timing is ssync or async, got {timing!r}")
    alg = get_algorithm(algorithm)
    if fault_model is not None and crash is None:
        raise GatherlabError("--fault-model applies to crash faults: give --crash f")
    if search == "exhaustive" or cuts is not None or max_memory is not None or start_colours is not None:
        if search != "exhaustive":
            flag = "--cuts" if cuts is not None else "--max-memory" if max_memory is not None else "--start-colours"
            raise GatherlabError(f"{flag} applies to --search exhaustive")
        if timing == "ssync" and (async_model is not None or reads is not None):
            raise GatherlabError(f"{'--async-model' if async_model is not None else '--reads'} applies to "
                                 f"--timing async only")
        return _hunt_exhaustive(alg, ns, movement, sigma, frames, multiplicity, out_dir, as_json, k_async, k_fair,
                                timing,
                                async_model or "lc-atomic", reads or "atomic", visibility, crash, cuts, box,
                                start_kind, depth, max_states, max_memory, jobs, executor, address, budget, overwrite,
                                force, start_colours or "every",
                                refused={"--seed": seed is not None, "--stops": stops != "full",
                                         "--lookahead": lookahead != 2, "--partial-depth": partial_depth != 2,
                                         "--max-steps": max_steps != 40,
                                         "--scheduler": hunt_scheduler, "--fault-model": fault_model,
                                         "--episodes": episodes is not None, "--lattice": lattice,
                                         "--from": seed_from,
                                         "--fairness-bound": fairness_bound, "--systematic": systematic_only})
    if timing == "async" or capabilities(alg).luminous or visibility is not None or \
            capabilities(alg).needs_visibility or crash is not None:
        if timing != "async" and (async_model is not None or reads is not None):
            raise GatherlabError(f"{'--async-model' if async_model is not None else '--reads'} applies to "
                                 f"--timing async only")
        return _hunt_async(algorithm, ns, movement, frames, seed, episodes, out_dir, k_async, k_fair, as_json,
                           timing, multiplicity, visibility, crash, async_model or "lc-atomic", reads or "atomic",
                           hunt_scheduler, fairness_bound, fault_model, budget,
                           refused={"--systematic": systematic_only, "--lattice": lattice, "--from": seed_from,
                                    "--box": box, "--depth": depth, "--search " + search: search not in ("auto", "random"),
                                    "--stops": stops != "full", "--sigma": sigma,
                                    "--executor": executor != "process", "--address": address})
    for flag, given in (("--k", k_async), ("--k-fair", k_fair), ("--async-model", async_model), ("--reads", reads)):
        if given is not None:
            raise GatherlabError(f"{flag} applies to --timing async only")
    if fairness_bound is not None and fairness_bound < 1:
        raise GatherlabError(f"--fairness-bound must be >= 1, got {fairness_bound}")
    if max_steps < 1:
        raise GatherlabError(f"--max-steps must be >= 1, got {max_steps}")
    if systematic_only:
        if search not in ("auto", "systematic"):
            raise GatherlabError(f"--systematic and --search {search} ask for different searches")
        search = "systematic"
    if episodes is not None and (search == "systematic" or lattice):
        raise GatherlabError("--episodes counts random episodes, and " + (
            "--lattice has a fixed volume (its SSYNC models: --depth and --max-states; its ASYNC rungs: 100 "
            "episodes per n)" if lattice else "--search systematic runs none (its volume: --depth and --max-states)"))
    if jobs is None:
        jobs = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    progress = None if as_json else (lambda line: click.echo(line, err=True))
    h = Hunt(algorithm, ns, movement=movement, sigma=sigma, frames=frames, multiplicity=multiplicity,
             force=force, fairness_bound=fairness_bound, seed=seed, budget=budget, episodes=episodes, out=out_dir,
             max_steps=max_steps, progress=progress, overwrite=overwrite, search=search, box=box, depth=depth,
             max_states=max_states, stops=stops, lookahead=lookahead, jobs=jobs, executor=executor,
             address=address, lattice=lattice, starts=start_kind, seed_from=seed_from,
             partial_depth=partial_depth, scheduler=hunt_scheduler)

    def on_term(signum, frame):
        note_signal(signum)
        raise Interrupted(143)

    old = signal.signal(signal.SIGTERM, on_term)
    try:
        rep = h.run()
    finally:
        signal.signal(signal.SIGTERM, old)
    click.echo(json.dumps(rep) if as_json else format_report(rep))
    if rep["interrupted"]:
        sys.exit(rep["interrupted"])


def _hunt_exhaustive(alg, ns, movement, sigma, frames, multiplicity, out_dir, as_json, k, k_fair, timing,
                     async_model, reads,
                     visibility, crash, cuts, box, start_kind, depth, max_states, max_memory, jobs, executor, address,
                     budget, overwrite, force, start_colours, refused) -> None:
    """``hunt --search exhaustive``: every event order of the model for each n (``--timing ssync``: every
    SSYNC instant, as events of the core), its certificates in OUT."""
    bad = [name for name, given in refused.items() if given]
    if bad:
        raise GatherlabError(f"{bad[0]} does not apply to --search exhaustive (it searches every schedule)")
    if budget is not None and not 0 < budget < float("inf"):
        raise GatherlabError(f"--budget must be a finite number of seconds > 0, got {budget!r}")
    searches = [Exhaustive(alg, n, async_model=async_model, reads=reads, movement=movement,
                           sigma="1/64" if sigma is None else sigma, cuts=cuts, frames=frames,
                           multiplicity=multiplicity or "strong", visibility=visibility, crash=crash, starts=start_kind,
                           box=box, depth=depth, max_states=max_states, max_memory=max_memory,
                           instants="ssync" if timing == "ssync" else None, force=force, k=k, k_fair=k_fair,
                           start_colours=start_colours)
                for n in parse_ns(ns)]
    if jobs is None:
        jobs = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    rep = run_exhaustive(searches, jobs=jobs, executor=executor, address=address, budget=budget)
    out = Path(out_dir)
    files = {}
    try:
        out.mkdir(parents=True, exist_ok=True)
        for tag, cert in rep["found"].items():
            path, j = out / f"exhaustive-{tag}.json", 2
            while path.exists() and not overwrite:  # an earlier search's finding is kept
                path, j = out / f"exhaustive-{tag}-{j}.json", j + 1
            files[tag] = str(path)
            write_text(path, json.dumps(cert, indent=1) + "\n", "certificate")
    except OSError as e:
        raise GatherlabError(f"--out: cannot write to folder {out}: {e.strerror or e}") from None
    if as_json:
        click.echo(json.dumps({k_: v for k_, v in rep.items() if k_ != "found"} | {"certificates": files}))
    else:
        click.echo("\n".join([rep["head"], *rep["words"]]))
        for tag in rep["found"]:
            click.echo(f"certificate: {files[tag]}")


def _hunt_async(algorithm, ns, movement, frames, seed, episodes, out_dir, k, k_fair, as_json, timing,
                multiplicity, visibility, crash, async_model, reads, scheduler, fairness_bound, fault_model, budget,
                refused) -> None:
    """``hunt --timing async``: random ASYNC episodes (closure, loops), their certificates in OUT; for
    luminous robots also SSYNC, as instants of events."""
    bad = [name for name, given in refused.items() if given]
    if bad:
        what = "--timing async" if timing == "async" else "--visibility" if visibility is not None else \
            "--crash" if crash is not None else "luminous robots"
        raise GatherlabError(f"{bad[0]} does not apply to {what} (its hunt is random episodes"
                             + (", or every event order with --search exhaustive)" if timing == "async" else ")"))
    rep = AsyncHunt(algorithm, parse_ns(ns), episodes=200 if episodes is None else episodes,
                    seed=0 if seed is None else seed, k=k, k_fair=k_fair, frames=frames, movement=movement,
                    instants=timing == "ssync", multiplicity=multiplicity or "strong", visibility=visibility,
                    crash=crash, async_model=async_model, reads=reads, scheduler=scheduler,
                    fairness_bound=fairness_bound, fault_model=fault_model, budget=budget).run()
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        for tag, cert in rep["found"].items():
            write_text(out / f"async-{tag}.json", json.dumps(cert, indent=1) + "\n", "certificate")
    except OSError as e:
        raise GatherlabError(f"--out: cannot write to folder {out}: {e.strerror or e}") from None
    if as_json:
        click.echo(json.dumps({k_: v for k_, v in rep.items() if k_ != "found"}
                              | {"certificates": {t: str(out / f"async-{t}.json") for t in rep["found"]}}))
    else:
        click.echo("\n".join([rep["head"], *rep["words"]]))
        for tag in rep["found"]:
            click.echo(f"certificate: {out / f'async-{tag}.json'}")


@cli.command()
@_decision_time_option
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), default=None,
              help="Write a PNG of the replayed execution.")
@click.option("--against", "other", default=None,
              help="Replay the certificate's start and schedule against this algorithm and say what it does.")
@click.option("--passes", type=INT, default=30, show_default=True, help="--against: passes of the loop played.")
@click.option("--json", "as_json", is_flag=True, help="--against: print the answer as one JSON object.")
@click.option("--as-async", "as_async", type=click.Path(dir_okay=False), default=None,
              help="An SSYNC non-gathering certificate, once valid, written to this file as the 1-ASYNC "
                   "execution it is (each instant's Looks, then its Moves) and checked as an ASYNC certificate.")
@_limit_options
@_trust_option
def certify(file, plot_file, other, passes, as_json, as_async):
    """Re-check a certificate on its own: prints valid (exit 0) or why not (exit 1).

    A malformed file (not a certificate by its schema) is exit 2. With
    --against ALG, the (valid) certificate's schedule is played against ALG."""
    if other is not None:
        if plot_file or as_async:
            raise GatherlabError(f"{'--plot' if plot_file else '--as-async'} and --against: one at a time")
        if passes < 1:
            raise GatherlabError(f"--passes must be >= 1, got {passes}")
        ans = against_file(file, other, passes)
        click.echo(json.dumps(ans) if as_json else ans["text"])
        return
    if as_json:
        raise GatherlabError("--json goes with --against")
    _check_output(plot_file, (".png",), "--plot", True)
    if as_async is not None:
        _check_output(as_async, (".json",), "--as-async", False)
    ok, message = certify_file(file)
    cert = Certificate.load(file) if ok and (as_async or plot_file) else None
    if cert is not None and cert.events is not None:
        raise GatherlabError("--as-async takes an SSYNC certificate; this one is ASYNC already" if as_async else
                             "--plot does not draw ASYNC certificates yet")
    if as_async is not None and cert is not None:
        converted = cert.as_async()
        try:
            said = certify_certificate(converted)
        except Invalid as e:  # a valid SSYNC loop is a valid ASYNC loop in the models both check
            raise GatherlabError(f"--as-async: the ASYNC check rejects this loop's events: {e}") from None
        converted.save(as_async)
        message += f"\nas ASYNC ({as_async}): {said}"
    click.echo(message)
    if cert is not None and plot_file:
        plot_certificate(cert.to_dict(), plot_file)
    sys.exit(0 if ok else 1)


@cli.command()
@_decision_time_option
@click.argument("file", type=click.Path(dir_okay=False))
@_limit_options
@_trust_option
def artefact(file):
    """Re-check a float-versus-exact artefact of the hunt: the exact trace is
    certified on its own, then replayed in float arithmetic; prints reproduced
    (exit 0) or not (exit 1)."""
    ok, message = check_artefact(file)
    click.echo(message)
    sys.exit(0 if ok else 1)


@cli.command("check-algorithm")
@_decision_time_option
@click.argument("name")
@click.option("--seed", type=INT, default=0, show_default=True, help="Seed of the views and frames tried.")
def check_algorithm_cmd(name, seed):
    """Check that an algorithm keeps what it declares (deterministic, pure,
    frame-equivariant, its cases and its multiplicity needs): exit 0 when every
    check passes, 1 with the first counter-example view otherwise."""
    if seed < 0:
        raise GatherlabError(f"--seed must be a whole number >= 0, got {seed}")
    report = check_algorithm(get_algorithm(name), seed=seed)
    for line in report.lines():
        click.echo(line)
    sys.exit(0 if report.ok else 1)


@cli.command("lab")
@click.option("--port", type=INT, default=8765, show_default=True, help="The port on 127.0.0.1.")
@_trust_option
def lab_cmd(port):
    """The interactive lab in the browser, on 127.0.0.1 only: place robots, choose
    the algorithm and the model, run, step, hunt, certify and watch (Ctrl-C stops it)."""
    if isinstance(port, bool) or not 1024 <= port <= 65535:
        raise GatherlabError(f"--port must be from 1024 to 65535, got {port}")
    try:
        import starlette  # noqa: F401  (an extra: checked before the server starts)
        import uvicorn  # noqa: F401
    except ImportError:
        raise GatherlabError("gatherlab lab needs starlette and uvicorn: pip install 'gatherlab[lab]'") from None
    import socket
    with socket.socket() as probe:
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as e:
            raise GatherlabError(f"--port {port}: cannot listen on 127.0.0.1:{port} ({e.strerror or e}): "
                                 f"give another --port") from None
    serve_lab(port, trust=trusted(), ready=lambda url: click.echo(f"gatherlab lab: {url} (Ctrl-C stops it)"))


@cli.command("new-algorithm")
@click.argument("name")
@click.option("--dir", "folder", type=click.Path(file_okay=False), default=".", show_default=True,
              help="The folder to write NAME.py in.")
def new_algorithm_cmd(name, folder):
    """Write NAME.py, a plugin to start from: every declaration a plugin may make, a
    rule that check-algorithm passes, and the commands that run it. An existing
    file is never overwritten."""
    file, cls, text = render_template(name)
    path = Path(folder) / file
    if not Path(folder).is_dir():
        raise GatherlabError(f"new-algorithm: --dir {folder} is not a folder")
    if path.exists():
        raise GatherlabError(f"new-algorithm: {path} exists (it is never overwritten): choose another NAME or --dir")
    write_text(path, text, "algorithm template")
    ref = f"{path}:{cls}"
    click.echo(f"wrote {path} (class {cls})\n"
               f"  gatherlab check-algorithm {ref}     # checks what it declares\n"
               f"  gatherlab run --algorithm {ref} --n 7 --seed 1\n"
               f"  docs/plugins.md: the view, the kernel, Decision and every declaration")


@cli.command("check-scheduler")
@click.argument("name")
def check_scheduler_cmd(name):
    """Check that a scheduler keeps its contract (non-empty sets, its fairness
    bound, deterministic for a seed, what it declares, its options): exit 0 when
    every check passes, 1 otherwise."""
    report = check_scheduler(name)
    for line in report.lines():
        click.echo(line)
    sys.exit(0 if report.ok else 1)


@cli.command("compare")
@_decision_time_option
@click.option("--algorithms", required=True, help="Comma-separated algorithms, e.g. gather-r2,dieudonne-petit.")
@click.option("--n", "ns", default="3-11", show_default=True, help="Robot counts of the random batches: 5, 3-9, 3,5,7.")
@click.option("--systematic-n", default="3", show_default=True, help="Odd robot counts searched systematically.")
@click.option("--runs", type=INT, default=10, show_default=True, help="Random executions per n and model.")
@click.option("--max-states", type=INT, default=3000, show_default=True, help="States per systematic search.")
@click.option("--max-instants", type=INT, default=2000, show_default=True, help="Instants per random execution.")
@click.option("--schedulers", default="fsync,round-robin,ssync,1-async,async", show_default=True,
              help="The lattice's schedulers kept (1-async and async: its ASYNC rungs).")
@click.option("--movements", default="rigid,non-rigid", show_default=True, help="The lattice's movements kept.")
@click.option("--frames", default="global,chirality,random", show_default=True, help="The lattice's frames kept.")
@click.option("--multiplicities", default="strong,weak", show_default=True,
              help="The lattice's multiplicity detections kept (weak only where an algorithm allows it).")
@click.option("--async-n", default=ASYNC_NS, show_default=True,
              help="Odd robot counts of the ASYNC rungs' random episodes (beyond the exhaustive search of "
                   "--systematic-n).")
@click.option("--visibility-n", default=VISIBILITY_NS, show_default=True,
              help="Robot counts of the limited-visibility models' random episodes (float runs).")
@click.option("--seed", type=INT, default=0, show_default=True)
@click.option("--jobs", type=INT, default=1, show_default=True,
              help="Worker processes, one cell each (the table is the same with any number).")
@click.option("--out", "out_dir", default="verdicts", show_default=True,
              help="Folder for verdicts.md, verdicts.json and the certificates (in verdicts/).")
def compare_cmd(algorithms, ns, systematic_n, runs, max_states, max_instants, schedulers, movements, frames,
                multiplicities, async_n, visibility_n, seed, jobs, out_dir):
    """The verdict table: every algorithm in every model of the hunt's lattice
    (systematic search, random batches, certificates replayed against the others);
    writes OUT/verdicts.md and OUT/verdicts.json."""
    if seed < 0:
        raise GatherlabError(f"--seed must be a whole number >= 0, got {seed}")
    split = lambda t: tuple(x for x in t.split(",") if x)  # noqa: E731
    cmp = Compare(algorithms, ns, systematic_ns=systematic_n, runs=runs, max_states=max_states,
                  max_instants=max_instants, schedulers=split(schedulers), movements=split(movements),
                  frames=split(frames), multiplicities=split(multiplicities), out=out_dir, seed=seed,
                  progress=lambda line: click.echo(line, err=True), async_ns=async_n, visibility_ns=visibility_n,
                  jobs=jobs)
    rep = cmp.run()
    out = Path(out_dir)
    command = (f"gatherlab compare --algorithms {algorithms} --n {ns} --systematic-n {systematic_n} --runs {runs} "
               f"--max-states {max_states} --max-instants {max_instants} --schedulers {schedulers} "
               f"--movements {movements} --frames {frames} --multiplicities {multiplicities} --async-n {async_n} "
               f"--visibility-n {visibility_n} --seed {seed} --jobs {jobs} --out {out_dir}")
    write_text(out / "verdicts.json", json.dumps(rep, indent=1) + "\n", "verdict table")
    write_text(out / "verdicts.md", markdown(rep, command), "verdict table")
    click.echo(f"wrote {out / 'verdicts.md'} and {out / 'verdicts.json'} ({len(rep['rows'])} cells)")


@cli.command("sweep")
@_time_options
@_limit_options
@click.argument("spec_file", type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", type=click.Path(file_okay=False), required=True,
              help="The sweep's folder: its Parquet dataset goes to OUT/data.")
@click.option("--jobs", type=INT, default=None, help="Worker processes (default: every core).")
@click.option("--executor", default="process", show_default=True,
              help="process (--jobs on this machine) or dask (the workers of --address).")
@click.option("--address", default=None, help="The Dask scheduler, tcp://HOST:PORT (with --executor dask).")
@click.option("--chunk-rows", type=INT, default=None,
              help=f"Rows per Parquet file at most (default {CHUNK_ROWS}; a file also every {CHUNK_SECONDS:g} s).")
@click.option("--quiet", is_flag=True, help="No progress.")
@_trust_option
def sweep_cmd(spec_file, out_dir, jobs, executor, address, chunk_rows, quiet):
    """Run a grid of runs (a TOML spec) to a resumable Parquet dataset: killed at
    any moment, the same command again finishes it, skipping the runs on disk."""
    if quiet:  # no progress, no waiting lines, and no warnings from the workers
        set_time_limits(quiet=True)
    spec = Sweep.load(spec_file)
    if chunk_rows is not None and not 1 <= chunk_rows <= 10 ** 6:
        raise GatherlabError(f"--chunk-rows must be from 1 to 1000000, got {chunk_rows}")
    rep = run_sweep(spec, out_dir, executor=executor, jobs=jobs, address=address, quiet=quiet,
                    chunk_rows=chunk_rows)
    click.echo(f"{rep['runs']:,} runs: {rep['ran']:,} run now, {rep['skipped']:,} already on disk, "
               f"{rep['failures']} failures; dataset {rep['out']}")


@cli.command("report")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Where the tables and figures go (default FOLDER/report).")
def report_cmd(folder, out_dir):
    """Tables (Markdown, CSV) and figures (PNG) of a sweep's dataset: instants and
    epochs against n with 95 % intervals, outcome shares, the distribution of
    instants, the slowest runs with the commands that run them again."""
    rep = sweep_report(folder, out_dir)
    click.echo(f"{rep['rows']:,} runs, {len(rep['models'])} model(s): wrote "
               + ", ".join(rep["tables"] + rep["figures"]) + f" to {rep['out']}")


@cli.command("literature")
@click.option("--case", "only", default=None, help="Run only the cases whose id contains this text.")
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON.")
def literature_cmd(only, as_json):
    """Run the conformance suite of published results (each case with its source)
    and print a table: exit 0 when every case passes, 1 otherwise."""
    if only is not None and not only.strip():
        raise GatherlabError("--case: give part of a case id (gatherlab literature lists them all)")
    cases = [c for c in load_cases() if only is None or only in c["id"]]
    if not cases:
        raise GatherlabError(f"--case {only!r}: no literature case has that in its id")
    results = [run_case(c) for c in cases]
    if as_json:
        click.echo(json.dumps([r.to_dict() for r in results], indent=1, ensure_ascii=False))
    else:
        click.echo(table(results))
        click.echo(f"{sum(r.ok for r in results)} of {len(results)} cases pass")
    sys.exit(0 if all(r.ok for r in results) else 1)


@cli.command("algorithms")
def algorithms_cmd():
    """List the registered algorithms (ids, their aliases, sources and proved models; installed plugins)."""
    builtin = set()
    for ident, cls, alias in registered_algorithms():
        builtin |= {ident, alias}
        needs = "no multiplicity detection" if cls.requires == "none" else f"{cls.requires} multiplicity detection"
        click.echo(f"{ident:30} {'(= ' + alias + ')' if alias else '':30} needs {needs:26}  {cls.summary}")
        for key in ("source", "proved"):  # declared by the algorithm's own class (a variant inherits neither)
            if isinstance(cls.__dict__.get(key), str):
                click.echo(f"{'':32}{key}: {cls.__dict__[key]}")
    for name, value in plugin_entry_points():
        shadow = "  (shadowed by the built-in of that name: not used)" if name in builtin else ""
        click.echo(f"{name:22} {'(plugin)':22} {value}{shadow}")


@cli.command("schedulers")
def schedulers_cmd():
    """List the schedulers, the stop policies, the ASYNC timing models and the fault models."""
    def flags(opts) -> str:
        return ", ".join("--" + o.replace("_", "-") for o in opts)

    for name, cls in SCHEDULERS.items():
        timings = getattr(cls, "timings", ("ssync",))
        opts = [f"{t.upper()} options: {flags(o)}" for t, o in (("ssync", cls.options),
                                                                ("async", getattr(cls, "event_options", ())))
                if t in timings and o]
        click.echo(f"{name:12} {cls.summary} [{' and '.join(t.upper() for t in timings)}"
                   + "".join(f"; {o}" for o in opts) + "]")
    click.echo("")
    for name, cls in STOP_POLICIES.items():
        click.echo(f"{name:12} {cls.summary}")
    click.echo("")
    for name, model in ASYNC_MODELS.items():  # --async-model
        click.echo(f"{name:12} ASYNC: {model.summary}")
    click.echo("")
    for name, cls in FAULT_MODELS.items():  # --fault-model
        click.echo(f"{name:12} faults: {cls.summary}")


def main(argv=None) -> int:
    """Entry point: one-line errors, exit status 2."""
    set_limits(**dataclasses.asdict(Limits()))  # each invocation starts from the documented limits
    set_time_limits(**dataclasses.asdict(TimeLimits()))
    main_thread = threading.current_thread() is threading.main_thread()
    # a real Ctrl-C is told apart from a plugin's own KeyboardInterrupt
    old_sigint = signal.signal(signal.SIGINT, on_sigint) if main_thread else None
    old_sigterm = signal.signal(signal.SIGTERM, on_sigterm) if main_thread else None
    allow_hard_stop(argv is None)  # the command line's own process (not a Python session calling main)
    try:
        _main(argv)
    finally:
        allow_hard_stop(False)
        guard_reset()  # no alarm, no signal, no time limit outlives the command
        set_time_limits(**dataclasses.asdict(TimeLimits()))
        if main_thread:
            signal.signal(signal.SIGINT, old_sigint)
            signal.signal(signal.SIGTERM, old_sigterm)
    return 0


def _main(argv) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _show_warning
        try:
            with trusting(False):  # code named inside files runs only with --trust
                code = cli.main(args=argv, prog_name="gatherlab", standalone_mode=False)
        except click.exceptions.Exit as e:
            code = e.exit_code
        except (click.exceptions.Abort, KeyboardInterrupt):
            click.echo("gatherlab: interrupted", err=True)
            code = 130
        except Terminated:
            click.echo("gatherlab: interrupted (SIGTERM)", err=True)
            code = 143
        except click.ClickException as e:
            click.echo(f"gatherlab: error: {e.format_message().splitlines()[0]}", err=True)
            sys.exit(2)
        except (GatherlabError, FairnessError) as e:  # (a scheduler that broke its stated bound: its bug)
            click.echo(f"gatherlab: error: {str(e).splitlines()[0] if str(e) else type(e).__name__}", err=True)
            sys.exit(2)
        except OutOfTime as e:  # a limit that struck outside the code that names it
            click.echo(f"gatherlab: error: {timeout_error(e, 'gatherlab')}", err=True)
            sys.exit(2)
        except MemoryError:
            click.echo("gatherlab: error: out of memory: the run is too large for this machine "
                       "(fewer robots, or a lower --max-robots to be refused early)", err=True)
            sys.exit(2)
    sys.exit(code or 0)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    click.echo(f"gatherlab: warning: {message}", err=True)


if __name__ == "__main__":  # pragma: no cover
    main()

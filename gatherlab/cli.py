"""The ``gatherlab`` command.

Every error a user can cause (bad option, bad file, model mismatch) ends with one
line on stderr and exit status 2; a warning (e.g. even n) is one line too.
"""
from __future__ import annotations

import json
import sys
import warnings

import click

from .errors import GatherlabError

_RUN_DEFAULTS = dict(init="disk", algorithm="dieudonne-petit", scheduler="random", p=0.5,
                     movement="random", sigma="0.05", arithmetic="float", frames="random",
                     multiplicity="strong", max_instants=100_000)


def _model_options(f):
    """The model options shared by run and decide."""
    opts = [
        click.option("--algorithm", default=_RUN_DEFAULTS["algorithm"], show_default=True,
                     help="Algorithm name (see `gatherlab algorithms`)."),
        click.option("--arithmetic", default=_RUN_DEFAULTS["arithmetic"], show_default=True,
                     help="exact (rationals) or float (explicit tolerance)."),
        click.option("--tolerance", type=float, default=1e-9, show_default=True,
                     help="Float mode: relative tolerance of equality predicates."),
        click.option("--frames", default=_RUN_DEFAULTS["frames"], show_default=True,
                     help="random | fixed | chirality | global."),
        click.option("--multiplicity", default=_RUN_DEFAULTS["multiplicity"], show_default=True,
                     help="Multiplicity detection: strong | weak | none."),
        click.option("--force", is_flag=True, help="Run an algorithm with less multiplicity detection than it needs."),
        click.option("--seed", type=int, default=None, help="Seed of every random choice (default: drawn and reported)."),
        click.option("--json", "as_json", is_flag=True, help="Print one JSON object on stdout."),
    ]
    for o in reversed(opts):
        f = o(f)
    return f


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
    try:
        return [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise GatherlabError(f"--multiplicities must be whole numbers separated by commas, got {text!r}") from None


@cli.command()
@click.option("--n", type=int, default=None, help="Number of robots (default 11 without --config).")
@click.option("--init", default=_RUN_DEFAULTS["init"], show_default=True,
              help="Initial configuration generator (see the README).")
@click.option("--multiplicities", default=None, help="With --init clusters: group sizes, e.g. 3,2,2.")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
              help="Start from a JSON or CSV configuration file.")
@click.option("--scheduler", default=_RUN_DEFAULTS["scheduler"], show_default=True,
              help="fsync | round-robin | random | replay.")
@click.option("--p", type=float, default=_RUN_DEFAULTS["p"], show_default=True,
              help="random scheduler: activation probability, in (0, 1].")
@click.option("--fairness-bound", type=int, default=None, help="random scheduler: no robot idles this many instants.")
@click.option("--replay", type=click.Path(dir_okay=False), default=None, help="replay scheduler: activation sets file.")
@click.option("--movement", default=_RUN_DEFAULTS["movement"], show_default=True, help="rigid | sigma | random.")
@click.option("--sigma", default=_RUN_DEFAULTS["sigma"], show_default=True,
              help="σ: one number, or one per robot separated by commas.")
@click.option("--max-instants", type=int, default=_RUN_DEFAULTS["max_instants"], show_default=True,
              help="Budget of instants.")
@click.option("--max-bits", type=int, default=4096, show_default=True,
              help="Exact mode: stop when a coordinate's numerator or denominator exceeds this many bits.")
@click.option("--check-claims", is_flag=True, help="Monitor every checkable claim of the paper on every instant.")
@click.option("--engine", default="auto", show_default=True,
              help="fast (vectorized, float) | faithful (every robot in its own frame) | auto.")
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), default=None,
              help="Write a PNG of the trajectories.")
@_model_options
def run(n, init, multiplicities, config_file, scheduler, p, fairness_bound, replay, movement, sigma,
        max_instants, max_bits, check_claims, engine, plot_file, algorithm, arithmetic, tolerance, frames, multiplicity, force, seed, as_json):
    """Run one execution and report its outcome."""
    from .api import simulate
    from .experiments.files import read_configuration

    if plot_file is not None:
        if not plot_file.lower().endswith(".png"):
            raise GatherlabError(f"--plot writes a PNG: give a file name ending in .png, got {plot_file!r}")
        import os

        folder = os.path.dirname(os.path.abspath(plot_file))
        if not os.path.isdir(folder) or not os.access(folder, os.W_OK):
            raise GatherlabError(f"--plot: cannot write to folder {folder}")
        try:
            import matplotlib  # noqa: F401  (checked before a long run, not after)
        except ImportError:
            raise GatherlabError("--plot needs matplotlib: pip install 'gatherlab[plot]'") from None
    if config_file is not None and (init != _RUN_DEFAULTS["init"] or multiplicities):
        raise GatherlabError("--config and --init/--multiplicities are exclusive: give one start")
    config = read_configuration(config_file) if config_file else None
    if config is None and n is None:
        n = 11
    if replay is not None and scheduler != "replay":
        raise GatherlabError("--replay goes with --scheduler replay")
    result = simulate(config, n=n, init=init, multiplicities=_parse_multiplicities(multiplicities),
                      seed=seed, algorithm=algorithm, scheduler=scheduler, p=p,
                      fairness_bound=fairness_bound, replay=replay, movement=movement, sigma=sigma,
                      arithmetic=arithmetic, tolerance=tolerance, frames=frames,
                      multiplicity=multiplicity, force=force, max_instants=max_instants, max_bits=max_bits,
                      record=plot_file is not None, check_claims=check_claims, engine=engine)
    if config_file:
        result.parameters["config"] = config_file
    if plot_file:
        from .geometry.kernel import make_kernel
        from .viz.plot import plot_run

        plot_run(result, plot_file, make_kernel(arithmetic, tolerance=tolerance))
    if as_json:
        click.echo(json.dumps(result.to_dict()))
        return
    click.echo(summary(result, plot_file))


def _num(x) -> str:
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def summary(r, plot_file=None) -> str:
    p = r.parameters
    sched = p["scheduler"] + (f" (p = {p['p']})" if "p" in p else "")
    sigma = p["sigma"] if not isinstance(p["sigma"], list) else "per robot"
    lines = [
        f"{p['algorithm']}: n = {r.n} ({p['init']}), {sched}, {p['movement']} movement "
        f"(σ = {_num(sigma) if not isinstance(sigma, str) else sigma}), {p['arithmetic']} arithmetic, "
        f"{p['frames']} frames, {p['multiplicity']} multiplicity, seed {r.seed}",
    ]
    if r.gathered:
        lines.append(f"outcome: gathered at instant {r.instants} (epoch {r.epochs}), "
                     f"at ({_num(r.point[0])}, {_num(r.point[1])})")
    elif r.cycle:
        lines.append(f"outcome: cycle detected ({r.cycle['kind']}, from instant {r.cycle['start']}, "
                     f"length {r.cycle['length']}) after {r.instants} instants")
    else:
        lines.append(f"outcome: {r.outcome} ({r.instants} instants, {r.epochs} epochs)")
    if r.cases:
        lines.append("cases: " + " -> ".join(r.cases))
    lines.append(f"distance travelled: {r.distance:.6g}; activations: {r.activations}; "
                 f"{r.engine} engine, {r.wall_seconds:.3g} s"
                 + (f"; largest exact number: {r.max_bits} bits" if r.max_bits is not None else ""))
    for v in r.violations:
        lines.append(f"claim failed: {v['claim']} at instant {v['instant']}: {v['detail']}")
    if p.get("check_claims") and not r.violations:
        lines.append("claims: every monitored claim held on this execution")
    if plot_file:
        lines.append(f"plot: {plot_file}")
    return "\n".join(lines)


@cli.command()
@click.argument("file", type=click.Path(dir_okay=False))
@_model_options
def decide(file, algorithm, arithmetic, tolerance, frames, multiplicity, force, seed, as_json):
    """One Compute step for every robot of FILE, each in its own random frame."""
    from .api import decide_all
    from .experiments.files import read_configuration

    out = decide_all(read_configuration(file), algorithm=algorithm, arithmetic=arithmetic,
                     tolerance=tolerance, seed=seed, frames=frames, multiplicity=multiplicity,
                     force=force)
    if as_json:
        click.echo(json.dumps(out))
        return
    rows = [("robot", "position", "case", "action", "destination")]
    for r in out["robots"]:
        rows.append((str(r["index"]), _pt(r["position"]), r["case"],
                     r["action"] + (" (tie)" if r["tie"] else ""), _pt(r["destination"])))
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    click.echo(f"{out['algorithm']}, {out['arithmetic']} arithmetic, {out['frames']} frames, seed {out['seed']}")
    for row in rows:
        click.echo("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())


def _pt(p) -> str:
    return f"({_num(p[0])}, {_num(p[1])})"


@cli.command()
@click.option("--algorithm", default="dieudonne-petit", show_default=True, help="Algorithm name.")
@click.option("--n", "ns", default="3-9", show_default=True, help="Robot counts: 5, 3-9 or 3,5,7.")
@click.option("--movement", default="non-rigid", show_default=True,
              help="non-rigid (the adversary picks every stop) or rigid.")
@click.option("--sigma", default="1/64", show_default=True, help="σ of every robot.")
@click.option("--frames", default="random", show_default=True,
              help="Frames the adversary may hand out: random (rotations and mirrors), chirality, global.")
@click.option("--multiplicity", default="strong", show_default=True, help="strong | weak | none.")
@click.option("--force", is_flag=True, help="Run an algorithm with less multiplicity detection than it needs.")
@click.option("--fairness-bound", type=int, default=None, help="No robot idles this many instants (default 2n).")
@click.option("--seed", type=int, default=None, help="Seed of the search (default: drawn and reported).")
@click.option("--budget", type=float, default=30.0, show_default=True, help="Seconds of search.")
@click.option("--episodes", type=int, default=None, help="Stop after this many episodes (reproducible counts).")
@click.option("--max-steps", type=int, default=40, show_default=True, help="Instants per episode.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="hunt-out", show_default=True,
              help="Folder for certificates and artefacts.")
@click.option("--json", "as_json", is_flag=True, help="Print the final table as one JSON object.")
def hunt(algorithm, ns, movement, sigma, frames, multiplicity, force, fairness_bound, seed, budget,
         episodes, max_steps, out_dir, as_json):
    """Search adversarially for executions that break a claim or never gather."""
    from .search import Hunt, format_report

    if fairness_bound is not None and fairness_bound < 1:
        raise GatherlabError(f"--fairness-bound must be >= 1, got {fairness_bound}")
    if max_steps < 1:
        raise GatherlabError(f"--max-steps must be >= 1, got {max_steps}")
    progress = None if as_json else (lambda line: click.echo(line, err=True))
    h = Hunt(algorithm, ns, movement=movement, sigma=sigma, frames=frames, multiplicity=multiplicity,
             force=force, fairness_bound=fairness_bound, seed=seed, budget=budget, episodes=episodes, out=out_dir,
             max_steps=max_steps, progress=progress)
    rep = h.run()
    click.echo(json.dumps(rep) if as_json else format_report(rep))


@cli.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), default=None,
              help="Write a PNG of the replayed execution.")
def certify(file, plot_file):
    """Re-check a certificate on its own: prints valid (exit 0) or why not (exit 1)."""
    from .claims.certify import certify_file

    ok, message = certify_file(file)
    click.echo(message)
    if ok and plot_file:
        from .viz.plot import plot_certificate

        from pathlib import Path

        plot_certificate(json.loads(Path(file).read_text()), plot_file)
    sys.exit(0 if ok else 1)


@cli.command("algorithms")
def algorithms_cmd():
    """List the registered algorithms."""
    from .algorithms.base import _REGISTRY

    for name in sorted(_REGISTRY):
        cls = _REGISTRY[name]
        click.echo(f"{name:18} needs {cls.requires:6} multiplicity  {cls.summary}")


@cli.command("schedulers")
def schedulers_cmd():
    """List the schedulers (and movement policies, frames, detection modes)."""
    from .schedulers import SCHEDULERS

    for name, text in SCHEDULERS.items():
        click.echo(f"{name:12} {text}")


def main(argv=None) -> int:
    """Entry point: one-line errors, exit status 2."""
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _show_warning
        try:
            code = cli.main(args=argv, prog_name="gatherlab", standalone_mode=False)
        except click.exceptions.Exit as e:
            code = e.exit_code
        except click.exceptions.Abort:
            click.echo("gatherlab: aborted", err=True)
            code = 1
        except click.ClickException as e:
            click.echo(f"gatherlab: error: {e.format_message().splitlines()[0]}", err=True)
            sys.exit(2)
        except GatherlabError as e:
            click.echo(f"gatherlab: error: {e}", err=True)
            sys.exit(2)
    sys.exit(code or 0)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    click.echo(f"gatherlab: warning: {message}", err=True)


if __name__ == "__main__":  # pragma: no cover
    main()

"""``gatherlab.simulate`` and ``decide_all``: the CLI's ``run`` and ``decide`` from Python."""
from __future__ import annotations

from typing import Any, Sequence

from ._random import draw_seed, streams
from .algorithms.base import check_detection, get_algorithm
from .engine.loop import Observer
from .engine.outcome import RunResult
from .engine.transition import decide
from .errors import GatherlabError, ModelWarning, suggest
from .experiments.run import run, to_configuration
from .experiments.runspec import DEFAULTS, RunSpec, _configuration
from .geometry.kernel import make_kernel
from .model.frames import FRAME_POLICIES, FrameSource

__all__ = ["simulate", "decide_all", "ModelWarning", "RunSpec"]


def simulate(config: Sequence | None = None, *, spec: RunSpec | None = None, record: bool = False,
             observers: Sequence[Observer] = (), **options: Any) -> RunResult:
    """Run one execution and return its :class:`~gatherlab.engine.RunResult`.

    ``options`` are the fields of :class:`~gatherlab.experiments.RunSpec`
    (``n``, ``init``, ``seed``, ``scheduler``, ``p``, ``movement``, ``sigma``,
    ``arithmetic`` ...), with the same defaults and the same checks as
    ``gatherlab run``: an option that does not apply is an error naming it.
    ``config`` (a sequence of ``(x, y)``; numbers or strings such as ``"-3/4"``)
    or ``n`` with a generator ``init`` gives the start; or pass a whole ``spec``.
    ``record=True`` keeps every configuration in ``result.trajectory``.

    >>> r = simulate(n=7, init="clusters", seed=3, scheduler="fsync", movement="rigid")
    >>> r.outcome, r.gathered, r.spec["algorithm"]
    ('gathered', True, 'dieudonne-petit-v1')
    >>> simulate(n=7, scheduler="fsync", p=0.5)
    Traceback (most recent call last):
    ...
    gatherlab.errors.GatherlabError: p does not apply to the fsync scheduler (it is an option of: random)
    """
    if spec is None:
        spec = RunSpec(config=None if config is None else tuple(config), **options)
    elif config is not None or options:
        raise GatherlabError("give a spec or options, not both")
    return run(spec, record=record, observers=observers)


def decide_all(config: Sequence, *, algorithm: Any = DEFAULTS["algorithm"], arithmetic: str = DEFAULTS["arithmetic"],
               tolerance: float | None = None, seed: int | None = None, frames: str = DEFAULTS["frames"],
               multiplicity: str = DEFAULTS["multiplicity"], force: bool = False) -> dict:
    """One Compute step for every robot of ``config``, each through its own local
    frame, with the destination mapped back to the global frame.

    >>> out = decide_all([(0, 0), (0, 0), (2, 0), (2, 0), (0, 1)], arithmetic="exact", seed=0)
    >>> [(r["case"], r["action"], r["destination"]) for r in out["robots"]][4]
    ('maxp2', 'move-carefully', ['0', '0'])
    """
    if arithmetic == "exact" and tolerance is not None:
        raise GatherlabError("tolerance does not apply to exact arithmetic (it is an option of: float)")
    if frames not in FRAME_POLICIES:
        raise GatherlabError(f"unknown frame policy {suggest(str(frames), FRAME_POLICIES)}")
    seed = draw_seed() if seed is None else seed
    st = streams(seed)
    kernel = make_kernel(arithmetic, tolerance=DEFAULTS["tolerance"] if tolerance is None else tolerance)
    alg = get_algorithm(algorithm)
    check_detection(alg, multiplicity, force)
    start = to_configuration(_configuration(config), kernel)
    source = FrameSource(frames, kernel, st.frames_key)
    out = kernel.to_output
    robots = []
    for i, q in enumerate(start.positions):
        decision, d = decide(start, i, source.frame(i, q), alg, kernel, multiplicity)
        robots.append({"index": i, "position": [out(q[0]), out(q[1])], "case": decision.case,
                       "action": decision.action, "tie": decision.tie,
                       "destination": [out(d[0]), out(d[1])]})
    return {"algorithm": alg.name, "arithmetic": kernel.name, "seed": st.seed, "frames": frames,
            "robots": robots}

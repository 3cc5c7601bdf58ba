"""``gatherlab.simulate``: the options of ``gatherlab run`` as keyword arguments."""
from __future__ import annotations

import warnings
from typing import Sequence

import numpy as np

from .algorithms import get_algorithm
from .engine.simulation import RunResult, Simulation
from .errors import GatherlabError, suggest
from .experiments.generators import generate
from .geometry.frames import FRAME_POLICIES, FrameSource
from .geometry.kernel import make_kernel, parse_number
from .model.configuration import Configuration
from .model.view import DETECTION, detection_at_least
from .movement import Movement
from .schedulers import make_scheduler


class ModelWarning(UserWarning):
    """The run is legal but outside what the paper guarantees (e.g. even n)."""


def rngs(seed):
    """The seed of a run and its independent streams: init, scheduler, frames, movement."""
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2**63))
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise GatherlabError(f"--seed must be a whole number >= 0, got {seed!r}")
    children = np.random.SeedSequence(int(seed)).spawn(4)
    return int(seed), [np.random.default_rng(c) for c in children]


def check_detection(alg, multiplicity: str, force: bool) -> None:
    """Refuse to run an algorithm with less multiplicity detection than it needs."""
    if multiplicity not in DETECTION:
        raise GatherlabError(f"unknown multiplicity detection {suggest(str(multiplicity), DETECTION)}")
    if not detection_at_least(multiplicity, alg.requires) and not force:
        raise GatherlabError(
            f"{alg.name} needs {alg.requires} multiplicity detection, got {multiplicity} "
            f"(--force, or force=True, runs it anyway)")


def model(algorithm, arithmetic: str, tolerance: float, multiplicity: str, frames: str, force: bool):
    """The kernel and the algorithm of a run, every model option checked."""
    kernel = make_kernel(arithmetic, tolerance=tolerance)
    alg = get_algorithm(algorithm)
    check_detection(alg, multiplicity, force)
    if frames not in FRAME_POLICIES:
        raise GatherlabError(f"unknown frame policy {suggest(str(frames), FRAME_POLICIES)}")
    return kernel, alg


def to_configuration(points, kernel) -> Configuration:
    out = []
    for i, p in enumerate(points):
        try:
            x, y = p
        except (TypeError, ValueError):
            raise GatherlabError(f"robot {i} must be a pair (x, y), got {p!r}") from None
        try:
            out.append((kernel.num(parse_number(x, where=f"robot {i}")),
                        kernel.num(parse_number(y, where=f"robot {i}"))))
        except OverflowError:
            raise GatherlabError(f"coordinate of robot {i} is too large for float arithmetic") from None
    if not out:
        raise GatherlabError("the configuration has no robot")
    return Configuration(tuple(out))


def simulate(config: Sequence | None = None, *, n: int | None = None, init: str = "disk",
             multiplicities=None, seed: int | None = None, algorithm: str = "dieudonne-petit",
             scheduler: str = "random", p: float = 0.5, fairness_bound: int | None = None,
             replay=None, movement: str = "random", sigma=0.05, arithmetic: str = "float",
             tolerance: float = 1e-9, frames: str = "random", multiplicity: str = "strong",
             force: bool = False, max_instants: int = 100_000, max_bits: int = 4096,
             record: bool = False, check_claims: bool = False, engine: str = "auto") -> RunResult:
    """Run one execution and return its :class:`~gatherlab.engine.RunResult`.

    Either ``config`` (a sequence of ``(x, y)``; numbers or strings such as
    ``"-3/4"``) or ``n`` with a generator ``init`` gives the start.

    >>> r = simulate(n=7, init="clusters", seed=3, scheduler="fsync", movement="rigid")
    >>> r.outcome, r.gathered
    ('gathered', True)
    """
    seed, (r_init, r_sched, r_frames, r_move) = rngs(seed)
    kernel, alg = model(algorithm, arithmetic, tolerance, multiplicity, frames, force)
    if not isinstance(max_instants, int) or max_instants < 0:
        raise GatherlabError(f"--max-instants must be a whole number >= 0, got {max_instants!r}")
    if not isinstance(max_bits, int) or max_bits < 1:
        raise GatherlabError(f"--max-bits must be a whole number >= 1, got {max_bits!r}")
    engine = choose_engine(engine, alg, kernel, multiplicity, check_claims)
    start = None
    if config is None:
        if n is None:
            raise GatherlabError("give a configuration or n with a generator")
        if engine == "fast" and not kernel.exact and multiplicities is None and not record:
            # large float runs: no n rationals and tuples, straight to an array
            from .experiments.generators import generate_array

            start = generate_array(init, n, r_init)
        if start is None:
            start = to_configuration(generate(init, n, r_init, multiplicities=multiplicities), kernel)
    else:
        if n is not None and n != len(config):
            raise GatherlabError(f"--n {n} does not match the {len(config)} robots of the configuration")
        start = to_configuration(config, kernel)
    positions = start.positions if isinstance(start, Configuration) else start
    n = len(positions)
    if n % 2 == 0 and alg.name == "dieudonne-petit":
        warnings.warn(f"n = {n} is even: the theorem gives no guarantee of gathering", ModelWarning,
                      stacklevel=2)
    sched = make_scheduler(scheduler, n, r_sched, p=p, fairness_bound=fairness_bound, replay=replay)
    move = Movement(movement, sigma, n, kernel, r_move)
    frame_source = FrameSource(frames, n, kernel, r_frames)
    parameters = {
        "algorithm": alg.name, "n": n, "init": init if config is None else "file",
        **({"multiplicities": list(multiplicities)} if multiplicities else {}),
        **sched.describe(), **move.describe(), "arithmetic": kernel.name,
        **({"tolerance": tolerance} if not kernel.exact else {}),
        "frames": frames, "multiplicity": multiplicity, "max_instants": max_instants, "check_claims": check_claims,
        **({"max_bits": max_bits} if kernel.exact else {}),
        "seed": seed,
        # the seed and the generator replay a large start; listing it would swamp the output
        "initial": [[kernel.to_output(x), kernel.to_output(y)] for x, y in positions] if n <= 100_000 else None,
    }
    parameters["engine"] = engine
    sim = Simulation(start, algorithm=alg, scheduler=sched, movement=move, frames=frame_source,
                     kernel=kernel, detection=multiplicity, max_instants=max_instants, max_bits=max_bits,
                     record=record, parameters=parameters, seed=seed, check_claims=check_claims,
                     engine=engine)
    return sim.run()


ENGINES = ("auto", "fast", "faithful")


def choose_engine(engine: str, alg, kernel, multiplicity: str, check_claims: bool) -> str:
    """``auto``: the fast engine where it applies (dieudonne-petit, strong
    multiplicity, no claim monitors; vectorized in float, analysed once per
    instant in exact arithmetic), the faithful one elsewhere."""
    if engine not in ENGINES:
        raise GatherlabError(f"unknown engine {suggest(str(engine), ENGINES)}")
    why = None
    if alg.name != "dieudonne-petit":
        why = f"{alg.name} has no fast engine"
    elif multiplicity != "strong":
        why = "the fast engine reads strong multiplicity"
    elif check_claims:
        why = "the claim monitors run on the faithful engine"
    if engine == "fast" and why:
        raise GatherlabError(f"--engine fast is not available here: {why} (use --engine faithful)")
    if engine == "auto":
        return "faithful" if why else "fast"
    return engine


def decide_all(config: Sequence, *, algorithm: str = "dieudonne-petit", arithmetic: str = "exact",
               tolerance: float = 1e-9, seed: int | None = None, frames: str = "random",
               multiplicity: str = "strong", force: bool = False) -> dict:
    """One Compute step for every robot of ``config``, each through its own local
    frame, with the destination mapped back to the global frame.

    >>> out = decide_all([(0, 0), (0, 0), (2, 0), (2, 0), (0, 1)], seed=0)
    >>> [(r["case"], r["action"], r["destination"]) for r in out["robots"]][4]
    ('maxp2', 'move-carefully', ['0', '0'])
    """
    from .engine.transition import decide

    seed, (_, _, r_frames, _) = rngs(seed)
    kernel, alg = model(algorithm, arithmetic, tolerance, multiplicity, frames, force)
    start = to_configuration(config, kernel)
    source = FrameSource(frames, start.n, kernel, r_frames)
    out = kernel.to_output
    robots = []
    for i, q in enumerate(start.positions):
        decision, d = decide(start, i, source.frame(i, q), alg, kernel, multiplicity)
        robots.append({"index": i, "position": [out(q[0]), out(q[1])], "case": decision.case,
                       "action": decision.action, "tie": decision.tie,
                       "destination": [out(d[0]), out(d[1])]})
    return {"algorithm": alg.name, "arithmetic": kernel.name, "seed": seed, "frames": frames,
            "robots": robots}

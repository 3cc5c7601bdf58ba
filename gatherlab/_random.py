"""The random streams of a run: one seed, named streams, counter-based draws.

Two kinds of randomness, both pure functions of the run's seed:

* **Sequential streams** (numpy generators spawned from one ``SeedSequence``),
  one per consumer, named in :class:`Streams`: the start generator, the
  scheduler, and the keys of the frames and of the stops.
* **Counter-based draws**: a value for every ``(key, instant, robot, slot)``.
  The faithful engine (one robot at a time) and a vectorized path (all robots
  at once) must see the same frames and the same stop fractions on the same
  seed. Drawing them from a sequential stream would tie the draws to the order
  in which robots are visited; hashing ``(key, t, robot, slot)`` with
  splitmix64 makes every draw a pure function of its coordinates, vectorized in
  numpy. The slots are named in :class:`Slot`; a new consumer takes a new slot.

>>> s = streams(7)
>>> s.seed, int(uniform_int(s.frames_key, 0, [0, 1], Slot.FRAME_SCALE, 1, 64)[0]) >= 1
(7, True)
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .errors import GatherlabError

_C1, _C2, _C3 = np.uint64(0x9E3779B97F4A7C15), np.uint64(0xD1B54A32D192ED03), np.uint64(0xABC98388FB8FAC03)
_M1, _M2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)


class Slot(IntEnum):
    """The named draw slots. Their numbers are part of what a seed means: a
    changed number changes the executions every recorded seed replays."""

    FRAME_TRIPLE_U = 0   # the larger generator u of the Pythagorean triple
    FRAME_TRIPLE_V = 1   # the smaller generator v
    FRAME_BITS = 2       # swap, the signs of cos and sin, the mirror
    FRAME_SCALE = 3      # the scale k/16
    STOP_FRACTION = 7    # the random stop policy's u on the grid k/2^16


def _mix(x):
    x = (x ^ (x >> np.uint64(30))) * _M1
    x = (x ^ (x >> np.uint64(27))) * _M2
    return x ^ (x >> np.uint64(31))


def draws(key: int, t: int, robots, slot: int) -> np.ndarray:
    """Uniform 64-bit words, one per robot (``robots`` an int array)."""
    r = np.asarray(robots, dtype=np.uint64)
    with np.errstate(over="ignore"):
        x = (np.uint64(key & 0xFFFFFFFFFFFFFFFF) + np.uint64(t & 0xFFFFFFFFFFFFFFFF) * _C1
             + (r + np.uint64(1)) * _C2 + np.uint64(int(slot)) * _C3)
        return _mix(_mix(x))


def uniform_int(key: int, t: int, robots, slot: int, low: int, high: int) -> np.ndarray:
    """Integers in [low, high] (both included), one per robot."""
    span = np.uint64(high - low + 1)
    return (draws(key, t, robots, slot) % span).astype(np.int64) + low


@dataclass(frozen=True)
class Streams:
    """The independent streams of one run, all spawned from ``seed``."""

    seed: int
    init: np.random.Generator       # the start generator's draws
    scheduler: np.random.Generator  # the random scheduler's draws
    frames_key: int                 # key of the counter-based frame draws
    stops_key: int                  # key of the counter-based stop draws


def check_seed(seed) -> int:
    """A seed as a whole number >= 0 (a bool is not one)."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise GatherlabError(f"seed must be a whole number >= 0, got {seed!r}")
    return int(seed)


def draw_seed() -> int:
    """A fresh seed for a run that was given none (reported with its result)."""
    return int(np.random.SeedSequence().entropy % (2**63))


def streams(seed: int) -> Streams:
    """The named streams of a run with this seed.

    The spawn order (init, scheduler, frames, stops) is part of what a seed
    means, as are the slot numbers.
    """
    seed = check_seed(seed)
    init, sched, frames, stops = (np.random.default_rng(c) for c in np.random.SeedSequence(seed).spawn(4))
    return Streams(seed, init, sched, int(frames.integers(0, 2**63)), int(stops.integers(0, 2**63)))

"""Counter-based random draws: a value for every (key, instant, robot, slot).

The faithful engine (one robot at a time) and the fast engine (all robots at once)
must see the same frames and the same stop fractions on the same seed. Drawing
them from a sequential stream would tie the draws to the order in which robots
are visited; hashing ``(key, t, robot, slot)`` with splitmix64 makes every draw a
pure function of its coordinates, vectorized in numpy for the fast engine and
the same numbers for the faithful one.
"""
from __future__ import annotations

import numpy as np

_C1, _C2, _C3 = np.uint64(0x9E3779B97F4A7C15), np.uint64(0xD1B54A32D192ED03), np.uint64(0xABC98388FB8FAC03)
_M1, _M2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)


def _mix(x):
    x = (x ^ (x >> np.uint64(30))) * _M1
    x = (x ^ (x >> np.uint64(27))) * _M2
    return x ^ (x >> np.uint64(31))


def draws(key: int, t: int, robots, slot: int) -> np.ndarray:
    """Uniform 64-bit words, one per robot (``robots`` an int array)."""
    r = np.asarray(robots, dtype=np.uint64)
    with np.errstate(over="ignore"):
        x = (np.uint64(key & 0xFFFFFFFFFFFFFFFF) + np.uint64(t & 0xFFFFFFFFFFFFFFFF) * _C1
             + (r + np.uint64(1)) * _C2 + np.uint64(slot) * _C3)
        return _mix(_mix(x))


def uniform_int(key: int, t: int, robots, slot: int, low: int, high: int) -> np.ndarray:
    """Integers in [low, high] (both included), one per robot."""
    span = np.uint64(high - low + 1)
    return (draws(key, t, robots, slot) % span).astype(np.int64) + low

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
    # key + t·C1 + (r + 1)·C2 + slot·C3 mod 2^64, its robot-free part in Python's integers: array
    # arithmetic on uint64 wraps silently, where numpy's scalars would warn of the overflow (so one
    # robot given as a scalar is an array of one, and its word comes back in the shape it came in)
    base = np.uint64(((int(key) & _MASK) + (int(t) & _MASK) * _C1i + _C2i + int(slot) * _C3i) & _MASK)
    return _mix(_mix(np.atleast_1d(r) * _C2 + base)).reshape(r.shape)


_MASK = (1 << 64) - 1
_C1i, _C2i, _C3i, _M1i, _M2i = int(_C1), int(_C2), int(_C3), int(_M1), int(_M2)


def draw(key: int, t: int, robot: int, slot: int) -> int:
    """One word of :func:`draws` (``draws(key, t, [robot], slot)[0]``) in Python's
    integers: the same splitmix64 without numpy's per-call cost, for the engines
    that ask for one robot at a time."""
    x = ((int(key) & _MASK) + (int(t) & _MASK) * _C1i + (int(robot) + 1) * _C2i + int(slot) * _C3i) & _MASK
    for _ in range(2):
        x = ((x ^ (x >> 30)) * _M1i) & _MASK
        x = ((x ^ (x >> 27)) * _M2i) & _MASK
        x ^= x >> 31
    return x


def draws_many(keys, t: int, robots, slot: int) -> np.ndarray:
    """:func:`draws` for many runs at once: ``keys`` (L,) and robots (n,) give (L, n),
    row i equal to ``draws(keys[i], t, robots, slot)``."""
    k = np.asarray(keys, dtype=np.uint64)[:, None]
    r = np.asarray(robots, dtype=np.uint64)[None, :]
    with np.errstate(over="ignore"):
        x = (k + np.uint64(t & 0xFFFFFFFFFFFFFFFF) * _C1 + (r + np.uint64(1)) * _C2 + np.uint64(int(slot)) * _C3)
        return _mix(_mix(x))


def uniform_int(key: int, t: int, robots, slot: int, low: int, high: int) -> np.ndarray:
    """Integers in [low, high] (both included), one per robot."""
    span = np.uint64(high - low + 1)
    return (draws(key, t, robots, slot) % span).astype(np.int64) + low


def uniform_int_one(key: int, t: int, robot: int, slot: int, low: int, high: int) -> int:
    """One value of :func:`uniform_int`, in Python's integers (:func:`draw`)."""
    return draw(key, t, robot, slot) % (high - low + 1) + low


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
    entropy = np.random.SeedSequence().entropy
    assert isinstance(entropy, int)  # drawn from the OS: a whole number
    return entropy % (2**63)


def streams(seed: int) -> Streams:
    """The named streams of a run with this seed.

    The spawn order (init, scheduler, frames, stops) is part of what a seed
    means, as are the slot numbers.
    """
    seed = check_seed(seed)
    # Generator(PCG64(c)) is what default_rng(c) builds, without its argument checks
    init, sched, frames, stops = (np.random.Generator(np.random.PCG64(c))
                                  for c in np.random.SeedSequence(seed).spawn(4))
    return Streams(seed, init, sched, int(frames.integers(0, 2**63)), int(stops.integers(0, 2**63)))


# --- numpy's SeedSequence and PCG64 for many seeds at once (the batched engine) ---
#
# ``streams`` spawns numpy generators one seed at a time, which costs more than a
# whole small run of the batched engine. :class:`Lanes` computes the same
# streams for B seeds as arrays: SeedSequence's hash (numpy's bit_generator.pyx),
# PCG64's seeding and its 128-bit LCG with the XSL-RR output (pcg64.h), and the
# two draws the runs make of them — uniform doubles (``Generator.random``) and
# bounded integers by Lemire's method on the 32-bit halves (``Generator.integers``).
# The tests compare every one with numpy's own on many seeds.

_M32 = np.uint64(0xFFFFFFFF)
_INIT_A, _MULT_A, _INIT_B, _MULT_B = 0x43B0D7E5, 0x931E8875, 0x8B51F9DD, 0x58F38DED
_MIX_L, _MIX_R = np.uint32(0xCA01F9DD), np.uint32(0x4973F715)
_PCG_MULT = 0x2360ED051FC65DA44385DF649FCCF645
_MULT_HI, _MULT_LO = np.uint64(_PCG_MULT >> 64), np.uint64(_PCG_MULT & 0xFFFFFFFFFFFFFFFF)


def _mul64(a, b):
    """The full 128-bit product of uint64 arrays: (high, low)."""
    a0, a1, b0, b1 = a & _M32, a >> np.uint64(32), b & _M32, b >> np.uint64(32)
    p00, p01, p10, p11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
    mid = (p00 >> np.uint64(32)) + (p01 & _M32) + (p10 & _M32)
    return p11 + (p01 >> np.uint64(32)) + (p10 >> np.uint64(32)) + (mid >> np.uint64(32)), \
        (p00 & _M32) | (mid << np.uint64(32))


def _step(hi, lo, inc_hi, inc_lo):
    """One step of the LCG: state * MULT + inc (mod 2^128)."""
    h, low = _mul64(lo, _MULT_LO)
    h = h + lo * _MULT_HI + hi * _MULT_LO
    new_lo = low + inc_lo
    carry = (new_lo < low).astype(np.uint64)
    return h + inc_hi + carry, new_lo


def _hashmix(value, const: int):
    """SeedSequence's hashmix on a uint32 array; returns (value, next constant)."""
    value = value ^ np.uint32(const)
    const = (const * _MULT_A) & 0xFFFFFFFF
    value = value * np.uint32(const)
    return value ^ (value >> np.uint32(16)), const


def _ss_mix(x, y):
    r = _MIX_L * x - _MIX_R * y
    return r ^ (r >> np.uint32(16))


def seed_states(seeds: np.ndarray, spawn: int):
    """PCG64's (state, inc) as (hi, lo, inc_hi, inc_lo) uint64 arrays for
    ``default_rng(SeedSequence(seed, spawn_key=(spawn,)))`` of every seed (< 2^128)."""
    s = [int(x) for x in seeds]
    words = [np.array([(x >> (32 * w)) & 0xFFFFFFFF for x in s], dtype=np.uint32) for w in range(4)]
    entropy = words + [np.full(len(s), spawn, dtype=np.uint32)]
    with np.errstate(over="ignore"):
        const = _INIT_A
        mixer = []
        for i in range(4):
            v, const = _hashmix(entropy[i], const)
            mixer.append(v)
        for src in range(4):
            for dst in range(4):
                if src != dst:
                    h, const = _hashmix(mixer[src], const)
                    mixer[dst] = _ss_mix(mixer[dst], h)
        for dst in range(4):
            h, const = _hashmix(entropy[4], const)
            mixer[dst] = _ss_mix(mixer[dst], h)
        out, const = [], _INIT_B
        for i in range(8):
            v = mixer[i % 4] ^ np.uint32(const)
            const = (const * _MULT_B) & 0xFFFFFFFF
            v = v * np.uint32(const)
            out.append((v ^ (v >> np.uint32(16))).astype(np.uint64))
        val = [out[2 * k] | (out[2 * k + 1] << np.uint64(32)) for k in range(4)]
        # pcg64_set_seed: initstate = val[0]:val[1], initseq = val[2]:val[3]
        inc_hi = (val[2] << np.uint64(1)) | (val[3] >> np.uint64(63))
        inc_lo = (val[3] << np.uint64(1)) | np.uint64(1)
        zero = np.zeros(len(s), dtype=np.uint64)
        hi, lo = _step(zero, zero, inc_hi, inc_lo)
        lo2 = lo + val[1]
        hi = hi + val[0] + (lo2 < lo).astype(np.uint64)
        hi, lo = _step(hi, lo2, inc_hi, inc_lo)
    return hi, lo, inc_hi, inc_lo


class Lanes:
    """The PCG64 generators of B seeds' stream ``spawn``, stepped together."""

    #: seeds beyond this have more than four 32-bit words of entropy (not covered)
    MAX_SEED = 1 << 128

    def __init__(self, seeds, spawn: int):
        self.hi, self.lo, self.inc_hi, self.inc_lo = seed_states(np.asarray(seeds), spawn)
        self.has32 = np.zeros(len(self.hi), dtype=bool)  # PCG64's buffered upper half of a 32-bit draw
        self.u32 = np.zeros(len(self.hi), dtype=np.uint64)

    def integer(self, lane: int, n: int) -> int:
        """``Generator.integers(n)`` of one generator (n < 2^32): Lemire's method
        on the 32-bit draws, the upper half of a 64-bit output kept for the next."""
        if n == 1:
            return 0
        threshold = ((1 << 32) - n) % n
        while True:
            if self.has32[lane]:
                self.has32[lane] = False
                u = int(self.u32[lane])
            else:
                x = int(self.raw(np.array([lane]), 1)[0, 0])
                self.has32[lane], self.u32[lane] = True, x >> 32
                u = x & 0xFFFFFFFF
            m = u * n
            if (m & 0xFFFFFFFF) >= threshold:
                return m >> 32

    def raw(self, lanes, k: int) -> np.ndarray:
        """The next k 64-bit outputs of the generators ``lanes``: (len(lanes), k)."""
        hi, lo, ih, il = self.hi[lanes], self.lo[lanes], self.inc_hi[lanes], self.inc_lo[lanes]
        out = np.empty((len(hi), k), dtype=np.uint64)
        with np.errstate(over="ignore"):
            for j in range(k):
                hi, lo = _step(hi, lo, ih, il)
                x = hi ^ lo
                rot = hi >> np.uint64(58)
                out[:, j] = (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))
        self.hi[lanes], self.lo[lanes] = hi, lo
        return out

    def doubles(self, lanes, k: int) -> np.ndarray:
        """``Generator.random(k)`` of each generator: (len(lanes), k)."""
        return (self.raw(lanes, k) >> np.uint64(11)) * (1.0 / 9007199254740992.0)

    def bounded(self, lanes, k: int, low: int, high: int):
        """``Generator.integers(low, high + 1, size=k)`` for a span of at most 2^32
        values, from a fresh generator (no buffered 32-bit half): (values (L, k),
        exact (L,)); a generator whose draw Lemire's method would reject and
        redraw is not exact (its values are to be drawn by numpy)."""
        span = np.uint64(high - low + 1)
        raw = self.raw(lanes, (k + 1) // 2)
        halves = np.empty((len(raw), 2 * raw.shape[1]), dtype=np.uint64)
        halves[:, 0::2], halves[:, 1::2] = raw & _M32, raw >> np.uint64(32)
        m = halves[:, :k] * span
        exact = ~((m & _M32) < span).any(axis=1)
        return (m >> np.uint64(32)).astype(np.int64) + low, exact

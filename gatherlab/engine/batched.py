"""The batched engine: B independent SSYNC executions advanced as one set of arrays.

In the spirit of vector environments: the positions of B runs of n robots are
one array ``(B, n, 2)``, and every part of the run loop of
:mod:`gatherlab.engine.loop` is an array operation over the runs still going —
the scheduler's draws (:class:`~gatherlab.policies.schedulers.RandomFairMany`),
the algorithm's Compute for every robot of every run (the algorithm's
``batched`` path), the stop policy's λ (``lambdas_many``), the epoch clock, the
closure window, the fixed-point test of the cycle detector, the fairness
record and the float precision guard. A run that ends leaves the arrays.

It is the run loop's semantics, not a new model: the same instants, epochs,
activations, cases and outcome as :class:`~gatherlab.engine.loop.Simulation`
with the fast backend. Where it could not be sure to agree, it does not
answer: a run is handed back (``handed_back``) when the algorithm's path calls
an instant unsure, when a float operation fails, when the float range would
need the rescaler, when two robots end an instant apart but within 16·eps of
each other (the single engine snaps points within eps together), or when a
gathered configuration breaks up (a violation to report in full). When the precision guard fires (the configuration too small for
its coordinates' rounding: ``float precision exhausted``) the run ends there, as
the single engine ends it. The caller
(:func:`gatherlab.experiments.batch.run_many`) re-runs those with the single engine.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .loop import _ROUNDING, FLOAT_MAX, FLOAT_MIN_SIZE

#: outcome codes of :class:`BatchResult` (``RUNNING`` while a run goes on)
RUNNING, GATHERED, BUDGET, CYCLE, BIVALENT, HANDED_BACK, PRECISION = range(7)


@dataclass
class BatchResult:
    """Per-run arrays of one batch (index = the run's place in the batch)."""

    outcome: np.ndarray      # codes above
    instants: np.ndarray     # the instant it gathered (gathered) or the instants run
    epochs: np.ndarray
    activations: np.ndarray
    distance: np.ndarray
    max_idle: np.ndarray
    final: np.ndarray        # (B, n, 2)
    cases: np.ndarray        # (B, T) case codes per instant before gathering, -1 elsewhere
    why: list                # why a run was handed back ("" for the others)


def _float_trouble(X: np.ndarray, Y: np.ndarray, rel_tol: float):
    """Per run: (range exceeded, precision exhausted), as the loop's ``float_verdict``
    (``X``, ``Y`` (B, n): the coordinates, each contiguous: reductions along a row are fast)."""
    x0, x1, y0, y1 = X.min(axis=1), X.max(axis=1), Y.min(axis=1), Y.max(axis=1)
    top = np.maximum(np.maximum(-x0, -y0), np.maximum(x1, y1))
    with np.errstate(over="ignore", invalid="ignore"):
        size = np.maximum(x1 - x0, y1 - y0)
    out = ~(top <= FLOAT_MAX) | ((size > 0) & (size < FLOAT_MIN_SIZE))
    lost = ~out & (rel_tol > 0) & (size > 0) & (size * rel_tol < _ROUNDING * top)
    return out, lost


def _coordinates(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.ascontiguousarray(P[..., 0]), np.ascontiguousarray(P[..., 1])


def _gathered(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    return ((X == X[:, :1]) & (Y == Y[:, :1])).all(axis=1)


def run_batch(P0: np.ndarray, *, decide: Callable, scheduler, movement, stop_keys: np.ndarray, rel_tol: float,
              max_instants: int, random_scheduler: bool = True,
              fixed_points: bool = True) -> BatchResult:
    """Run B executions from the starts ``P0`` (B, n, 2) to their outcomes.

    ``decide(P, rel_tol) -> (destinations, case codes, unsure, eps)`` is the
    algorithm's batched Compute on runs that are not gathered; ``scheduler``
    answers ``active(t, lanes)`` with masks; ``movement`` is a stop policy with
    ``lambdas_many``."""
    B, n, _ = P0.shape
    P = np.array(P0, dtype=np.float64)
    outcome = np.zeros(B, dtype=np.int8)
    instants = np.zeros(B, dtype=np.int64)
    activations = np.zeros(B, dtype=np.int64)
    distance = np.zeros(B)
    max_idle = np.zeros(B, dtype=np.int64)
    idle = np.zeros((B, n), dtype=np.int64)
    cases = np.full((B, 64), -1, dtype=np.int8)
    why = [""] * B
    # the epoch clock, the closure window, the fixed point test
    pending = np.ones((B, n), dtype=bool)
    left = np.full(B, n)
    done = np.zeros(B, dtype=np.int64)
    at = np.full(B, -1, dtype=np.int64)         # the instant it gathered (-1: not gathered)
    at_epochs = np.zeros(B, dtype=np.int64)
    cl_pending = np.zeros((B, n), dtype=bool)
    cl_left = np.zeros(B, dtype=np.int64)
    epoch_moved = np.zeros(B, dtype=bool)

    def hand_back(lanes, reason: str):
        for i in lanes:
            outcome[i] = HANDED_BACK
            why[i] = reason

    X, Y = _coordinates(P)
    out_of_range, _ = _float_trouble(X, Y, rel_tol)
    hand_back(np.flatnonzero(out_of_range), "float range exceeded at the start (the rescaler decides)")
    x = P[..., 0]
    eq = (x[:, :, None] == x[:, None, :]) & (P[..., 1][:, :, None] == P[..., 1][:, None, :])
    cnt = eq.sum(axis=2)
    two_points = ((cnt == cnt[:, :1]) & (2 * cnt[:, :1] == n)).all(axis=1) & (n % 2 == 0)
    if random_scheduler:
        outcome[(outcome == RUNNING) & two_points] = BIVALENT
    now_gathered = _gathered(X, Y)  # per run, of its current configuration (kept up to date below)
    start_gathered = (outcome == RUNNING) & now_gathered
    at[start_gathered] = 0
    cl_pending[start_gathered] = True
    cl_left[start_gathered] = n

    pi, pj = np.triu_indices(n, 1)
    whole = bool(getattr(movement, "whole", False))  # a stop policy of whole moves: every λ is 1
    t = 0
    live = np.flatnonzero(outcome == RUNNING)
    while len(live):
        complete = (at[live] >= 0) & (cl_left[live] == 0)
        outcome[live[complete]] = GATHERED
        if t >= max_instants:
            rest = live[~complete]
            outcome[rest] = np.where(at[rest] >= 0, GATHERED, BUDGET)
            instants[rest] = t
            break
        live = live[~complete]
        if not len(live):
            break
        mask = scheduler.active(t, live)
        Pl = P[live]
        open_ = at[live] >= 0
        failed = np.zeros(len(live), dtype=bool)
        go = ~now_gathered[live]
        dest = Pl  # a gathered configuration: nobody moves (case 0: maxp1)
        case = np.zeros(len(live), dtype=np.int8)
        eps = np.zeros(len(live))
        unsure = np.zeros(len(live), dtype=bool)
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            everyone = go.all()
            if go.any():
                try:
                    d, c, u, e = decide(Pl if everyone else Pl[go], rel_tol)
                except FloatingPointError:
                    failed[go] = True
                else:
                    if everyone:  # (the common case: the algorithm's arrays as they come, nothing copied)
                        dest, case, eps = d, c, e
                        unsure |= u
                    else:
                        dest = Pl.copy()
                        dest[go], case[go], unsure[go], eps[go] = d, c, u, e
            delta = dest - Pl
            try:
                dist = np.hypot(delta[..., 0], delta[..., 1])
                if whole:  # every robot reaches its destination
                    stop = dest
                else:
                    lam = movement.lambdas_many(stop_keys[live], t, dist)
                    stop = np.where((lam == 1)[..., None], dest, Pl + lam[..., None] * delta)
                    partial = lam != 1
                    if partial.any():
                        gap = np.hypot(*(stop - dest).transpose(2, 0, 1))
                        close = partial & (gap <= eps[:, None])
                        stop = np.where(close[..., None], dest, stop)
                        # a stop near eps of its destination: the single engine's eps, equal to rounding, may
                        # snap otherwise
                        unsure |= (mask & partial & (gap > eps[:, None] / 16) & (gap < 16 * eps[:, None])).any(axis=1)
                new = np.where(mask[..., None], stop, Pl)
                # (whole moves: an active robot's way, new - Pl, is delta, and its length dist)
                way = dist if whole else np.hypot(*(new - Pl).transpose(2, 0, 1))
                travelled = np.where(mask, way, 0.0).sum(axis=1)
                # two robots apart but within 16·eps of each other: the single engine snaps points within eps
                # together, and a rounding could put them on either side of it
                X, Y = _coordinates(new)
                gx = X[:, pi] - X[:, pj]  # every pair once (the squares are symmetric)
                gy = Y[:, pi] - Y[:, pj]
                g2 = gx * gx + gy * gy
                band = (16 * eps) ** 2
                unsure |= ((g2 > 0) & (g2 <= band[:, None])).any(axis=1)
            except FloatingPointError:
                failed[:] = True
        bad = unsure | failed
        if bad.any():
            hand_back(live[unsure], "an unsure instant (a quantity near the tolerance, a tie or a near-degenerate SEC)")
            hand_back(live[failed & ~unsure], "a float operation failed")
            if bad.all():  # (the instant's arrays may not all exist: nothing of it is kept)
                break
            keep = ~bad
            live, mask, Pl, open_, case = live[keep], mask[keep], Pl[keep], open_[keep], case[keep]
            new, travelled, dist, X, Y = new[keep], travelled[keep], dist[keep], X[keep], Y[keep]
        moved = (mask & (dist > 0)).any(axis=1)
        P[live] = new
        activations[live] += mask.sum(axis=1)
        idl = np.where(mask, 0, idle[live] + 1)
        idle[live] = idl
        max_idle[live] = np.maximum(max_idle[live], idl.max(axis=1))
        if t >= cases.shape[1]:
            cases = np.concatenate([cases, np.full_like(cases, -1)], axis=1)
        cases[live, t] = np.where(open_, -1, case)
        epoch_moved[live] |= moved
        distance[live] += np.where(moved, travelled, 0.0)
        t += 1
        out, lost = _float_trouble(X, Y, rel_tol)
        out &= ~open_
        lost &= ~open_
        if out.any() or lost.any():
            hand_back(live[out], "float range exceeded (the rescaler decides)")
            exhausted = live[lost & ~out]  # the run loop's precision guard: the run ends after this instant
            outcome[exhausted] = PRECISION
            instants[exhausted] = t
            keep = ~(out | lost)
            live, mask, new, open_, X, Y = live[keep], mask[keep], new[keep], open_[keep], X[keep], Y[keep]
        instants[live] = t
        # the epoch clock
        pend = pending[live] & ~mask
        lft = pend.sum(axis=1)
        ended = lft == 0
        done[live] += ended
        pend[ended] = True
        lft[ended] = n
        pending[live], left[live] = pend, lft
        # the closure window
        gathered = _gathered(X, Y)
        now_gathered[live] = gathered
        broken = open_ & ~gathered
        if broken.any():
            hand_back(live[broken], "a gathered configuration broke up (a closure violation)")
        cpend = cl_pending[live] & ~mask
        cl_pending[live] = cpend
        cl_left[live] = np.where(open_, cpend.sum(axis=1), cl_left[live])
        opened = ~open_ & gathered
        if opened.any():
            lanes = live[opened]
            at[lanes] = t
            at_epochs[lanes] = done[lanes] + ~ended[opened]
            cl_pending[lanes] = True
            cl_left[lanes] = n
        # a whole epoch in which no robot moved (frame-invariant rules, no tie: ties are handed back)
        fixed = ended & (at[live] < 0) & ~epoch_moved[live] & fixed_points
        outcome[live[fixed & ~broken]] = CYCLE
        epoch_moved[live[ended]] = False
        live = live[(outcome[live] == RUNNING)]

    gathered_run = outcome == GATHERED
    instants = np.where(gathered_run, at, instants)
    started = done + (left != n)
    epochs = np.where(gathered_run, at_epochs, started)
    return BatchResult(outcome, instants, epochs, activations, distance, max_idle, P, cases, why)

"""The exact pieces both replays of the certifier use: exact numbers, frames,
views and their inverse, in plain rational arithmetic.

``gatherlab certify`` replays a certificate with these and the algorithm's
``compute`` alone, nothing of the engine: the instants of an SSYNC execution
(:mod:`gatherlab.claims.certify`) and the events of any other
(:mod:`gatherlab.claims.certify_async`) build each robot's view with
:func:`view_of` through a frame read by :func:`frame_of` and allowed by the
model's frame policy (:func:`frame_allowed`), and map the decision back with
:func:`to_global`.

>>> from fractions import Fraction as F
>>> view, sources = view_of([(F(0), F(0)), (F(2), F(0)), (F(2), F(0))], 0, frame_of(None, "frame"), "strong")
>>> view.counts, [(str(x), str(y)) for x, y in view.points], [(str(x), str(y)) for x, y in sources]
((1, 2), [('0', '0'), ('2', '0')], [('0', '0'), ('2', '0')])
>>> to_global((F(1), F(0)), (F(5), F(5)), (F(0), F(1), F(2), False))
(Fraction(5, 1), Fraction(9, 2))
"""
from __future__ import annotations

from fractions import Fraction

from ..algorithms.base import is_alias, resolve_id
from ..model.view import View
from .certificate import FORMAT_1

__all__ = ["Invalid", "counts", "exact", "frame_allowed", "frame_of", "pair", "resolve_algorithm", "to_global",
           "view_of"]


class Invalid(Exception):
    """The certificate does not prove what it says (the first reason found)."""


def exact(v, what):
    """``v`` (an int, a decimal or fraction string, a float by its repr) as a
    Fraction, or :class:`Invalid` naming ``what``."""
    try:
        if isinstance(v, bool) or v is None:
            raise ValueError
        return Fraction(v) if not isinstance(v, float) else Fraction(repr(v))
    except (ValueError, ZeroDivisionError, TypeError):
        raise Invalid(f"{what} is not an exact number: {v!r}") from None


def pair(v, what):
    """A point ``[x, y]`` of exact numbers."""
    if not isinstance(v, list) or len(v) != 2:
        raise Invalid(f"{what} is not a pair [x, y]")
    return (exact(v[0], what), exact(v[1], what))


def counts(positions):
    """Point to the number of robots on it."""
    out = {}
    for p in positions:
        out[p] = out.get(p, 0) + 1
    return out


def view_of(positions, r, frame, detection, visibility=None):
    """Robot r's view through ``frame``; with ``visibility`` V only the points
    within V of it (a closed disk), V shown in local units."""
    cos, sin, scale, mirror = frame
    own = positions[r]
    local = []
    for p, k in counts(positions).items():
        dx, dy = p[0] - own[0], p[1] - own[1]
        if visibility is not None and dx * dx + dy * dy > visibility * visibility:
            continue
        if mirror:
            dy = -dy
        lp = (scale * (cos * dx - sin * dy), scale * (sin * dx + cos * dy))
        seen = k if detection == "strong" else (1 if detection == "none" or k == 1 else 2)
        local.append((lp, seen, p))
    local.sort(key=lambda t: t[0])
    me = next(i for i, t in enumerate(local) if t[2] == own)
    return View(tuple(t[0] for t in local), tuple(t[1] for t in local), me, detection,
                visibility=None if visibility is None else scale * visibility), [t[2] for t in local]


def to_global(lp, own, frame):
    """A point ``lp`` of the local frame of a robot at ``own``, in global coordinates."""
    cos, sin, scale, mirror = frame
    x, y = lp[0] / scale, lp[1] / scale
    dx, dy = cos * x + sin * y, -sin * x + cos * y
    if mirror:
        dy = -dy
    return (own[0] + dx, own[1] + dy)


def frame_of(spec, what):
    """A frame ``{cos, sin, scale, mirror}`` (None: the identity) as
    ``(cos, sin, scale, mirror)``, checked to be a similarity."""
    if spec is None:
        return (Fraction(1), Fraction(0), Fraction(1), False)
    if not isinstance(spec, dict):
        raise Invalid(f"{what} is not a frame")
    cos, sin = exact(spec.get("cos", 1), what), exact(spec.get("sin", 0), what)
    scale = exact(spec.get("scale", 1), what)
    if cos * cos + sin * sin != 1 or scale <= 0:
        raise Invalid(f"{what} is not a similarity frame (cos² + sin² = {cos * cos + sin * sin}, scale {scale})")
    return (cos, sin, scale, bool(spec.get("mirror", False)))


def frame_allowed(policy: str, frame, first, t: int, r: int) -> None:
    """The model's frame policy, honoured: no mirror under chirality, the identity
    under global frames, one frame per robot under fixed frames."""
    cos, sin, scale, mirror = frame
    if policy == "chirality" and mirror:
        raise Invalid(f"step {t}: robot {r} gets a mirrored frame, but the model declares common chirality")
    if policy == "global" and frame != (1, 0, 1, False):
        raise Invalid(f"step {t}: robot {r} gets a rotated, scaled or mirrored frame, but the model declares "
                      f"global frames")
    if policy == "fixed" and frame != first:
        raise Invalid(f"step {t}: robot {r} gets another frame than before, but the model declares fixed frames")


def resolve_algorithm(name: str, fmt: str | None = None) -> str:
    """The id a certificate's algorithm field means (plugins as they are)."""
    if ":" in name:
        return name
    if fmt == FORMAT_1 and is_alias(name):
        return f"{name}-v1"  # format 1 predates versions: it was made with v1
    return resolve_id(name)

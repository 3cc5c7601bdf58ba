"""``gatherlab new-algorithm NAME``: a plugin file to start from, which
``gatherlab check-algorithm`` passes as it is written.

The file holds one class with every declaration a plugin may make
(docs/plugins.md), a ``compute`` that uses the view, the kernel's tolerance-bound
predicates and :class:`~gatherlab.algorithms.base.Decision` labels, and a rule
that is frame-equivariant and honest about the multiplicity it reads: go to the
point of largest multiplicity when there is one, else to the centre of gravity of
the occupied points. It converges; it need not gather (it claims closure only).
"""
from __future__ import annotations

import builtins
import keyword
import re
import sys

from ..errors import GatherlabError

TEMPLATE = '''"""{title}: a gatherlab algorithm (``gatherlab new-algorithm {name}`` wrote this file).

Run it wherever an algorithm is named, as ``{file}:{cls}``:

    gatherlab check-algorithm {file}:{cls}
    gatherlab run --algorithm {file}:{cls} --n 7 --seed 1
    gatherlab hunt --algorithm {file}:{cls} --n 3

What a plugin may declare and what the view and the kernel offer: docs/plugins.md.
"""
from gatherlab.algorithms import Decision


class {cls}:
    """Go to the point of largest multiplicity, else to the centre of gravity of the occupied points."""

    requires = "strong"          # the multiplicity detection it needs: it reads the exact counts
    frame_invariant = True       # its destinations commute with rotations, reflections and scales
    cases = ("gathered", "tower", "centre")  # the case labels its decisions carry
    claims = ("closure",)        # the claims it is held to (add "gathering" once it gathers)

    def compute(self, view, kernel):
        k = kernel.scaled(view.points)  # predicates within the run's tolerance of this view (exact: exact)
        if len(view.points) == 1:  # every robot on one point: stay
            return Decision(view.me, "gathered", "stay")
        top = max(view.counts)
        towers = [i for i, c in enumerate(view.counts) if c == top]
        if len(towers) == 1:  # one point of largest multiplicity: go there (an index: exactly that point)
            return Decision(towers[0], "tower", "to-the-tower")
        m = len(view.points)
        centre = (sum(p[0] for p in view.points) / m, sum(p[1] for p in view.points) / m)
        if k.same(centre, view.position):
            return Decision(view.me, "centre", "stay")
        return Decision(centre, "centre", "to-the-centre")  # a point in the robot's own frame
'''


def names(name: str) -> tuple[str, str]:
    """(file stem, class name) of an algorithm called ``name`` (letters, digits, ``-``, ``_``)."""
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]{0,63}", name):
        raise GatherlabError(f"new-algorithm: NAME is a letter then letters, digits, '-' or '_' (at most 64), got "
                             f"{str(name)[:40]!r}")
    stem = name.replace("-", "_").lower()
    cls = "".join(part[:1].upper() + part[1:] for part in re.split(r"[-_]", name) if part)
    # the file is a module of its folder and the class a name of the file: neither may be a keyword, a
    # built-in, a module of Python's own or one the template imports, nor the template's Decision
    taken = set(sys.stdlib_module_names) | {"gatherlab", "numpy", "scipy"}
    if keyword.iskeyword(stem) or keyword.iskeyword(cls) or stem in taken or cls in ("Decision",) \
            or hasattr(builtins, cls) or hasattr(builtins, stem):
        raise GatherlabError(f"new-algorithm: {name!r} would shadow a Python name ({stem}.py, class {cls}); "
                             f"choose another")
    return stem, cls


def render(name: str) -> tuple[str, str, str]:
    """(file name, class name, text) of the template for ``name``."""
    stem, cls = names(name)
    file = f"{stem}.py"
    return file, cls, TEMPLATE.format(title=name, name=name, file=file, cls=cls)

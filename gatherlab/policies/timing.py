"""ASYNC timing models: which events of a robot's cycle are one, and what a Look
reads of a light that is being changed.

A cycle is Look, Compute (its end shows the new light) and Move (others may Look
while it is under way). A timing model is a set of switches over that cycle, not
an engine: the pure events take it as an argument, the schedulers and the hunt
choose only the events it allows, and the certifier checks every event against
it. The built-in models are those the model checker spin-light names
(repository xdefago/spin-light, ``src/promela/Schedulers.pml``); a new one is one
call of :func:`timing_model`, in your own module, and every command takes it by
name (``--async-model NAME``).

The switches:

- ``split``: the end of Compute is an event of its own, after the Look (a robot
  is *computing* in between: its decision fixed by its snapshot, its new light
  not shown yet);
- ``joint_looks``: robots may look at the same instant (one snapshot, lights
  included);
- ``atomic_moves``: every Move is one event, from the start of its path to its
  end (nobody sees a robot mid-path);
- ``compute_moves``: the end of Compute and the whole Move are one step (nothing
  comes between them; needs ``split`` and ``atomic_moves``).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import GatherlabError, suggest


@dataclass(frozen=True)
class TimingModel:
    """One named ASYNC timing model: its words and its switches (module docstring)."""

    name: str
    summary: str
    split: bool = False
    joint_looks: bool = False
    atomic_moves: bool = False
    compute_moves: bool = False


#: The ASYNC timing models by name (:func:`timing_model` adds one).
ASYNC_MODELS: dict[str, TimingModel] = {}

#: What a Look reads of a light whose robot is computing (between its Look and
#: the end of its Compute), as spin-light's register semantics: ``atomic`` the old
#: colour, ``regular`` the old or the new, ``safe`` any colour of the algorithm.
READS = {"atomic": "the old colour until the end of Compute",
         "regular": "the old colour or the new one, the adversary's choice",
         "safe": "any colour of the algorithm's, the adversary's choice"}


def timing_model(name: str, summary: str, *, split: bool = False, joint_looks: bool = False,
                 atomic_moves: bool = False, compute_moves: bool = False) -> TimingModel:
    """Register an ASYNC timing model; returns it. A combination the events cannot
    play is refused: ``compute_moves`` needs ``split`` and ``atomic_moves``
    (the step is the end of a Compute and a whole Move), and ``joint_looks``
    goes without ``split`` (robots that look together compute together)."""
    if not isinstance(name, str) or not name or len(name) > 40 or not name.replace("-", "").isalnum():
        raise GatherlabError(f"a timing model's name is letters, digits and '-', at most 40, got {str(name)[:40]!r}")
    if compute_moves and not (split and atomic_moves):
        raise GatherlabError(f"timing model {name}: compute_moves (the end of a Compute and its whole Move one step) "
                             f"needs split and atomic_moves")
    if joint_looks and split:
        raise GatherlabError(f"timing model {name}: joint_looks goes without split (robots that look at the same "
                             f"instant end their Computes with it)")
    model = TimingModel(name, summary, split, joint_looks, atomic_moves, compute_moves)
    if name in ASYNC_MODELS and ASYNC_MODELS[name] != model:
        raise GatherlabError(f"timing model {name} is registered already, with other switches")
    ASYNC_MODELS[name] = model
    return model


timing_model("lc-atomic", "Look and Compute one event (the new light shown at the Look); robots may look at the "
             "same instant (one snapshot); Moves split, robots under way seen mid-path", joint_looks=True)
timing_model("lc-strict", "as lc-atomic, but no two robots look at the same instant")
timing_model("full", "Look, the end of Compute (the new light shown) and Move separate events: a robot may read "
             "another's old light while that one computes; Moves split", split=True)
timing_model("cm-atomic", "Look separate; the end of Compute and the whole Move one event (the new light and the "
             "new position appear together)", split=True, atomic_moves=True, compute_moves=True)
timing_model("move-atomic", "Look, the end of Compute separate; each Move one event (nobody sees a robot "
             "mid-path)", split=True, atomic_moves=True)


def split_models() -> tuple[str, ...]:
    """The models whose Compute ends after its Look (reads other than atomic apply there)."""
    return tuple(name for name, m in ASYNC_MODELS.items() if m.split)


@dataclass(frozen=True)
class Timing:
    """An ASYNC timing model (:data:`ASYNC_MODELS`) and its light reads (:data:`READS`)."""

    model: str = "lc-atomic"
    reads: str = "atomic"

    def __post_init__(self):
        if self.model not in ASYNC_MODELS:
            raise GatherlabError(f"unknown ASYNC model {suggest(str(self.model), ASYNC_MODELS)}")
        if self.reads not in READS:
            raise GatherlabError(f"unknown light reads {suggest(str(self.reads), READS)}")
        if self.reads != "atomic" and not ASYNC_MODELS[self.model].split:
            raise GatherlabError(f"reads {self.reads} apply to a Compute that ends after its Look (ASYNC models "
                                 f"{', '.join(split_models())}); in {self.model} a light changes at the Look")

    @property
    def split(self) -> bool:
        """The end of Compute is an event of its own, after the Look."""
        return ASYNC_MODELS[self.model].split

    @property
    def joint_looks(self) -> bool:
        """Robots may look at the same instant (one snapshot, lights included)."""
        return ASYNC_MODELS[self.model].joint_looks

    @property
    def atomic_moves(self) -> bool:
        """Every Move is one event (nobody sees a robot mid-path)."""
        return ASYNC_MODELS[self.model].atomic_moves

    @property
    def compute_moves(self) -> bool:
        """The end of a Compute and the whole Move are one step (cm-atomic)."""
        return ASYNC_MODELS[self.model].compute_moves

    @property
    def words(self) -> str:
        """The model in an answer: ``cm-atomic``, ``full, regular reads``."""
        return self.model + ("" if self.reads == "atomic" else f", {self.reads} reads")

    def to_dict(self) -> dict:
        """The model's fields of a certificate or spec (nothing for the default)."""
        return {**({"async_model": self.model} if self.model != "lc-atomic" else {}),
                **({"reads": self.reads} if self.reads != "atomic" else {})}


LC_ATOMIC = Timing()

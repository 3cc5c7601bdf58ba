"""The one exception a user sees: bad input or a model mismatch.

The command-line interface turns it into one line on stderr and exit status 2.
"""
import difflib


class GatherlabError(ValueError):
    """Invalid input, options or model combination, with a one-line message."""


class ModelWarning(UserWarning):
    """The run is legal but outside what its algorithm's paper guarantees (e.g. even n)."""


def suggest(name: str, valid) -> str:
    """'unknown X' message tail: a "did you mean" plus the list of valid names."""
    valid = sorted(valid)
    close = difflib.get_close_matches(name, valid, n=3, cutoff=0.5)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    return f"{name!r}{hint} (valid: {', '.join(valid)})"

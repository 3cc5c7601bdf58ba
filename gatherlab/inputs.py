"""Everything gatherlab reads from a user goes through here.

* :func:`read_text`: a file, read only if it is a regular file (never a FIFO,
  a device such as ``/dev/zero``, or a socket) no larger than the file-size limit.
* :func:`load_json`: one strict JSON reader for every file format: a key given
  twice, ``NaN``/``Infinity``, an integer of more than :data:`MAX_DIGITS` digits
  or a decimal with an exponent beyond ±:data:`MAX_DIGITS` are refused; decimals
  are kept exactly (as :class:`decimal.Decimal`), never rounded to a float.
* :func:`parse_number`: one strict number parser (ints, exact floats, decimals and
  fractions such as ``"-3/4"``; no booleans, no digits other than 0-9).
* :class:`Limits`: the file-size and robot-count limits, checked before any work,
  named with the option that raises them (``--max-file-size``, ``--max-robots``
  on the command line; :func:`raised_limits` in Python).

Every refusal is a :class:`~gatherlab.errors.GatherlabError` with one line naming
the file or the argument.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import re
import stat
from decimal import Decimal
from fractions import Fraction
from numbers import Rational

import numpy as np

from .errors import GatherlabError

#: The largest decimal exponent and number of digits a number may be written with:
#: Python's own limit on the digits of an int. ``1e999999999`` would otherwise take
#: forever to become a fraction.
MAX_DIGITS = 4300
_MAX_BITS = int(MAX_DIGITS * 3.3219280948873626) + 1  # the most bits of a 4300-digit number
_LIMIT = 10 ** MAX_DIGITS  # the least number of 4301 digits


def too_many_digits(q: Fraction) -> bool:
    """Whether the numerator or the denominator of ``q`` has more than MAX_DIGITS digits
    (exactly: bit lengths decide all but the few numbers near the boundary)."""
    bits = max(q.numerator.bit_length(), q.denominator.bit_length())
    if bits < _MAX_BITS:
        return False
    return bits > _MAX_BITS or abs(q.numerator) >= _LIMIT or q.denominator >= _LIMIT


@dataclasses.dataclass(frozen=True)
class Limits:
    """What gatherlab accepts before it starts any work."""

    #: The largest input file, in bytes (256 MiB: about five million robots in JSON).
    max_file_bytes: int = 256 * 2**20
    #: The most robots in one run, configuration or certificate. A million-robot
    #: float run takes about a minute and half a GiB; ten million, ten times that.
    max_robots: int = 10_000_000

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise GatherlabError(f"{f.name} must be a whole number >= 1, got {v!r}")


_limits = Limits()


def limits() -> Limits:
    """The limits in force."""
    return _limits


def set_limits(**changes) -> Limits:
    """Change some limits (``max_file_bytes=``, ``max_robots=``); returns the previous ones."""
    global _limits
    unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(Limits)})
    if unknown:
        raise GatherlabError(f"unknown limit {unknown[0]!r} (valid: max_file_bytes, max_robots)")
    old, _limits = _limits, dataclasses.replace(_limits, **changes)
    return old


@contextlib.contextmanager
def raised_limits(**changes):
    """``with raised_limits(max_robots=10**8): ...`` — the limits changed for a block."""
    old = set_limits(**changes)
    try:
        yield _limits
    finally:
        set_limits(**dataclasses.asdict(old))


def check_robots(n: int, what: str = "n") -> None:
    """Refuse more robots than :attr:`Limits.max_robots`, naming the option that raises it."""
    m = _limits.max_robots
    if n > m:
        raise GatherlabError(f"{what} = {n} robots is above the limit of {m} (raise it with --max-robots)")


_SIZE = re.compile(r"^\s*([0-9]+)\s*([kKmMgGtT]?)i?[bB]?\s*$")
_UNIT = {"": 1, "k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40}


def parse_size(text: str, option: str = "--max-file-size") -> int:
    """``"512M"`` → bytes (units k, M, G, T, binary)."""
    m = _SIZE.match(str(text))
    if not m or len(m.group(1)) > 15 or int(m.group(1)) < 1:
        raise GatherlabError(f"{option} must be a size such as 64M or 2G, got {str(text)[:40]!r}")
    size = int(m.group(1)) * _UNIT[m.group(2).lower()]
    if size > 2 ** 40:
        raise GatherlabError(f"{option} is at most 1T, got {text!r}")
    return size


# -- files -----------------------------------------------------------------------
def read_text(path, what: str) -> str:
    """The text of a regular file of at most ``max_file_bytes``, decoded as UTF-8.

    ``what`` names the file in messages ("configuration file", "certificate", ...).
    A FIFO or a device is refused without being read (it could block or never end).
    """
    try:
        name = os.fspath(path)
    except TypeError:
        raise GatherlabError(f"not the name of {_a(what)}: {_short(path)}") from None
    try:
        fd = os.open(name, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise GatherlabError(f"{name}: {what} not found") from None
    except IsADirectoryError:
        raise GatherlabError(f"{name}: a folder, not {_a(what)}") from None
    except (OSError, ValueError) as e:
        raise GatherlabError(f"{name}: cannot read the {what}: {getattr(e, 'strerror', None) or e}") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        if stat.S_ISDIR(st.st_mode):
            raise GatherlabError(f"{name}: a folder, not {_a(what)}")
        raise GatherlabError(f"{name}: not a regular file (a FIFO, device or socket); "
                             f"{_a(what)} must be a regular file")
    with open(fd, "rb", closefd=True) as f:
        limit = _limits.max_file_bytes
        too_big = f"{name}: {_a(what)} larger than the limit of {limit} bytes (raise it with --max-file-size)"
        if st.st_size > limit:
            raise GatherlabError(too_big)
        try:
            raw = f.read(limit + 1)
        except OSError as e:
            raise GatherlabError(f"{name}: cannot read the {what}: {e.strerror or e}") from None
    if len(raw) > limit:
        raise GatherlabError(too_big)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise GatherlabError(f"{name}: the {what} is not UTF-8 text (byte {e.start}: {e.reason})") from None


# -- JSON ------------------------------------------------------------------------
class _BadJSON(ValueError):
    pass


def no_duplicate_keys(pairs):
    """``object_pairs_hook`` for json: a key given twice is refused."""
    out: dict = {}
    for k, v in pairs:
        if k in out:
            raise _BadJSON(f"the key {k!r} is given twice")
        out[k] = v
    return out


def _int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_DIGITS:
        raise _BadJSON(f"an integer of {digits} digits (more than {MAX_DIGITS})")
    return int(text)


def _decimal(text: str) -> Decimal:
    check_number_text(text, "")
    return Decimal(text)


def _constant(name: str):
    raise _BadJSON(f"{name} is not a number JSON allows")


def load_json(text: str, source: str, *, constants: bool = False):
    """Strict JSON: decimals as exact :class:`~decimal.Decimal`, no repeated key,
    no oversized number; one-line errors naming ``source``. ``NaN`` and
    ``Infinity`` are refused, or with ``constants=True`` read as non-finite
    decimals for the caller to refuse where it can say which value it was."""
    try:
        return json.loads(text, parse_float=_decimal, parse_int=_int,
                          parse_constant=Decimal if constants else _constant, object_pairs_hook=no_duplicate_keys)
    except RecursionError:
        raise GatherlabError(f"{source}: JSON nested too deeply") from None
    except json.JSONDecodeError as e:
        raise GatherlabError(f"{source}: invalid JSON at line {e.lineno}, column {e.colno}: {e.msg}") from None
    except _BadJSON as e:
        raise GatherlabError(f"{source}: {e}") from None
    except GatherlabError as e:  # an exponent or digits beyond the limits
        raise GatherlabError(f"{source}: {str(e).removeprefix('number: ')}") from None


def read_json(path, what: str, *, constants: bool = False):
    """:func:`read_text` then :func:`load_json`; an empty file is refused."""
    text = read_text(path, what)
    if not text.strip():
        raise GatherlabError(f"{os.fspath(path)}: an empty file, not {_a(what)}")
    return load_json(text, os.fspath(path), constants=constants)


def integral(d: Decimal):
    """A JSON decimal that is a whole number (``1.0``, ``2e3``) as an int, else as it is:
    JSON Schema counts 1.0 as an integer."""
    # (a decimal beyond MAX_DIGITS digits stays one: the readers refuse it in words, never build it)
    return int(d) if d.is_finite() and abs(d.adjusted()) <= MAX_DIGITS and d == d.to_integral_value() else d


def plain(value, convert=float):
    """JSON data with every exact :class:`~decimal.Decimal` turned into a float
    (or ``convert(decimal)``: ``str`` keeps the exact text)."""
    if isinstance(value, Decimal):
        return convert(value)
    if isinstance(value, list):
        return [plain(v, convert) for v in value]
    if isinstance(value, dict):
        return {k: plain(v, convert) for k, v in value.items()}
    return value


# -- numbers ---------------------------------------------------------------------
_EXPONENT = re.compile(r"[eE]\s*([+-]?\d+)\s*$")
#: What a written number may be: an integer, a decimal (with an exponent) or a
#: fraction of integers; ASCII digits, no underscores, no spaces inside.
_NUMBER = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?[0-9]+/[0-9]+")


def check_number_text(text: str, at: str) -> None:
    """Refuse a written number whose exponent or digits exceed :data:`MAX_DIGITS`,
    or that uses digits other than 0-9 (``int`` would accept full-width ones)."""
    where = f"coordinate{at}" if at else "number"
    m = _EXPONENT.search(text)
    exponent = m.group(1).lstrip("+-").lstrip("0") if m else ""  # (leading zeros say nothing)
    if m and (len(exponent) > 12 or int(exponent or "0") > MAX_DIGITS):
        raise GatherlabError(f"{where}: the exponent of {text[:40]!r} is beyond ±{MAX_DIGITS}")
    if any(ch.isdigit() and not ("0" <= ch <= "9") for ch in text):
        raise GatherlabError(f"{where}: {text[:40]!r} has digits other than 0-9")
    if max(sum(ch.isdigit() for ch in part) for part in text.split("/")) > MAX_DIGITS:  # (each part of a fraction)
        raise GatherlabError(f"{where}: {text[:20]}... has more than {MAX_DIGITS} digits")


def parse_number(value, *, where: str = "") -> Fraction:
    """A finite number as an exact rational: the one parser of every entry point.

    Accepts ints, floats (converted exactly), decimals (as JSON files give them)
    and strings holding an integer, a decimal or a fraction such as ``"-3/4"``.
    Booleans, non-finite values, digits other than 0-9 and numbers beyond
    :data:`MAX_DIGITS` digits or exponent are refused.

    >>> parse_number("-3/4")
    Fraction(-3, 4)
    >>> parse_number(0.5)
    Fraction(1, 2)
    """
    if type(value) is int and value.bit_length() < _MAX_BITS:  # the common case first (kernels call this
        return Fraction(value)                                   # on every int they are given)
    at = f" at {where}" if where else ""
    if isinstance(value, (bool, np.bool_)):
        raise GatherlabError(f"coordinate{at} is a boolean, not a number: {value!r}")
    if isinstance(value, np.integer):  # numpy's integers as Python's (Fraction would keep them inside)
        value = int(value)
    if isinstance(value, Rational):
        q = Fraction(value)
        if too_many_digits(q):
            raise GatherlabError(f"coordinate{at}: a number of more than {MAX_DIGITS} digits")
        return q
    if isinstance(value, np.floating):  # numpy's floats as Python's (np.float64 is one already)
        value = float(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise GatherlabError(f"coordinate{at} is not finite: {value!r}")
        return Fraction(value)
    if isinstance(value, Decimal):
        if not value.is_finite():
            raise GatherlabError(f"coordinate{at} is not finite: {value}")
        value = str(value)
    if isinstance(value, str):
        text = value.strip()
        if text.lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise GatherlabError(f"coordinate{at} is not finite: {text}")
        check_number_text(text, at)
        if not _NUMBER.fullmatch(text):
            raise GatherlabError(f"coordinate{at} is not a number or fraction: {_short(value)}")
        try:
            q = Fraction(text)
        except (ValueError, ZeroDivisionError):
            raise GatherlabError(f"coordinate{at} is not a number or fraction: {value!r}") from None
        if too_many_digits(q):  # "9e4300": 4301 digits written out
            raise GatherlabError(f"coordinate{at}: {text[:40]!r} has more than {MAX_DIGITS} digits written out")
        return q
    raise GatherlabError(f"coordinate{at} is not a number: {_short(value)}")


#: Python's own scalars (python_numbers() returns them as they are)
PLAIN_SCALARS = frozenset({int, float, str, bool, type(None)})


def python_numbers(value):
    """numpy's numbers as Python's, as numpy users expect them to be taken
    wherever Python's are: an ``np.integer`` as an int, an ``np.floating`` as a
    float, an ``np.bool_`` as a bool, an array as nested lists; lists and tuples
    element by element (kept lists and tuples); anything else as it is."""
    if type(value) in PLAIN_SCALARS:  # (the common case, first)
        return value
    if isinstance(value, np.ndarray):
        return value.tolist() if value.dtype != object else python_numbers(value.tolist())
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, (list, tuple)):
        out = [python_numbers(v) for v in value]
        if all(a is b for a, b in zip(out, value)):
            return value  # nothing of numpy's: the very object
        return out if isinstance(value, list) else tuple(out)
    return value


def _a(what: str) -> str:
    return ("an " if what[:1] in "aeiou" else "a ") + what


def _short(value) -> str:
    r = repr(value)
    return r if len(r) <= 60 else r[:57] + "..."

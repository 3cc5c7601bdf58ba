"""Configuration files: JSON ``{"robots": [[x, y], ...]}`` and CSV with header ``x,y``.

A repeated point is a multiplicity. A JSON coordinate is a number or a string
holding an integer, a decimal or a fraction such as ``"-3/4"``; CSV fields are
read the same way. Every error names the file and the robot index or line.
"""
from __future__ import annotations

import csv
import io
import json
from fractions import Fraction
from pathlib import Path

from ..errors import GatherlabError
from ..geometry.kernel import MAX_DIGITS, parse_number


def read_configuration(path) -> list[tuple[Fraction, Fraction]]:
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise GatherlabError(f"configuration file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise GatherlabError(f"cannot read configuration file {path}: {e}") from None
    if path.suffix.lower() == ".csv" or (path.suffix.lower() != ".json" and not text.lstrip().startswith("{")):
        robots = parse_csv(text, str(path))
    else:
        robots = parse_json(text, str(path))
    if not robots:
        raise GatherlabError(f"{path}: the configuration has no robot")
    return robots


def parse_json(text: str, source: str = "<json>") -> list[tuple[Fraction, Fraction]]:
    try:
        data = json.loads(text, parse_float=str, parse_int=_int, parse_constant=lambda c: c,
                          object_pairs_hook=no_duplicate_keys)
    except RecursionError:
        raise GatherlabError(f"{source}: JSON nested too deeply") from None
    except json.JSONDecodeError as e:
        raise GatherlabError(f"{source}: invalid JSON at line {e.lineno}, column {e.colno}: {e.msg}") from None
    except ValueError as e:  # a repeated key, a number with too many digits
        raise GatherlabError(f"{source}: {' '.join(str(e).split())}") from None
    if not isinstance(data, dict) or "robots" not in data:
        raise GatherlabError(f'{source}: expected an object {{"robots": [[x, y], ...]}}')
    robots = data["robots"]
    if not isinstance(robots, list):
        raise GatherlabError(f'{source}: "robots" must be a list of [x, y] pairs')
    out = []
    for i, r in enumerate(robots):
        if not isinstance(r, list) or len(r) != 2:
            raise GatherlabError(f"{source}: robot {i} must be a pair [x, y], got {json.dumps(r)}")
        out.append(tuple(_coord(v, f"{source}, robot {i}") for v in r))
    return out


def _int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise ValueError(f"an integer of {len(text)} digits (more than {MAX_DIGITS})")
    return int(text)


def no_duplicate_keys(pairs):
    """``object_pairs_hook`` for json: a key given twice is a ValueError."""
    out: dict = {}
    for k, v in pairs:
        if k in out:
            raise ValueError(f"the key {k!r} is given twice")
        out[k] = v
    return out


def _coord(v, where: str) -> Fraction:
    if v in ("NaN", "Infinity", "-Infinity"):
        raise GatherlabError(f"coordinate at {where} is not finite: {v}")
    if v is None:
        raise GatherlabError(f"coordinate at {where} is missing (null)")
    if isinstance(v, str):
        # json parse_float hands decimals over as strings: exact decimal value
        return parse_number(v, where=where)
    return parse_number(v, where=where)


def parse_csv(text: str, source: str = "<csv>") -> list[tuple[Fraction, Fraction]]:
    rows = list(csv.reader(io.StringIO(text)))
    while rows and not any(c.strip() for c in rows[0]):
        rows.pop(0)
    if not rows:
        raise GatherlabError(f"{source}: the file is empty")
    header = [c.strip().lower() for c in rows[0]]
    if header[:2] != ["x", "y"]:
        raise GatherlabError(f"{source}, line 1: expected the header x,y, got {','.join(rows[0])!r}")
    out = []
    for lineno, row in enumerate(rows[1:], 2):
        if not any(c.strip() for c in row):
            continue
        if len(row) < 2 or not row[0].strip() or not row[1].strip():
            raise GatherlabError(f"{source}, line {lineno}: a coordinate is missing")
        if len(row) != len(header):
            raise GatherlabError(f"{source}, line {lineno}: {len(row)} fields, but the header has {len(header)}")
        if len(row) > 2 and any(c.strip() for c in row[2:]):
            raise GatherlabError(f"{source}, line {lineno}: only x,y are read; the extra column "
                                 f"{rows[0][2].strip()!r} holds {row[2].strip()!r}")
        out.append(tuple(_csv_coord(c, f"{source}, line {lineno}") for c in row[:2]))
    return out


def _csv_coord(c: str, where: str) -> Fraction:
    c = c.strip()
    if c.lower().lstrip("+-") in ("nan", "inf", "infinity"):
        raise GatherlabError(f"coordinate at {where} is not finite: {c}")
    return parse_number(c, where=where)


def write_json(points, path) -> None:
    Path(path).write_text(json.dumps({"robots": [[str(x), str(y)] for x, y in points]}, indent=1) + "\n")

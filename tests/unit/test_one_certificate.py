"""One certificate type, schema and certifier for every model: format 3, the two
older formats upgraded on reading, and the conversion of instants to events."""
import copy
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
from jsonschema import Draft202012Validator

from gatherlab.claims.certificate import (
    FORMAT_2,
    FORMAT_3,
    FORMAT_ASYNC_1,
    Certificate,
    CertificateFormatError,
    Event,
    certificate_schema,
    form,
)
from gatherlab.claims.certify import certify, certify_file

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
FILES = sorted([*DOCS.glob("certificates/*.json"), *DOCS.glob("certificates/async/*.json"),
                *DOCS.glob("verdicts/*.json")])
CERTS = [p for p in FILES if "float_trace" not in json.loads(p.read_text())]
EVENTS = [p for p in CERTS if json.loads(p.read_text())["model"]["timing"] == "async"]
INSTANTS = [p for p in CERTS if json.loads(p.read_text())["model"]["timing"] == "ssync"]


def test_every_committed_certificate_is_format_3_and_valid_against_the_one_schema():
    validator = Draft202012Validator(certificate_schema())
    assert len(EVENTS) >= 5 and len(INSTANTS) >= 20
    for path in CERTS:
        d = json.loads(path.read_text())
        assert d["format"] == FORMAT_3, path
        assert not list(validator.iter_errors(d)), path


def test_the_schema_refuses_an_execution_of_the_other_form():
    validator = Draft202012Validator(certificate_schema())
    events = json.loads(EVENTS[0].read_text())
    instants = json.loads(INSTANTS[0].read_text())
    assert list(validator.iter_errors({**events, "steps": instants["steps"]}))   # events with steps
    assert list(validator.iter_errors({**instants, "events": events["events"]}))  # instants with events
    assert list(validator.iter_errors({**events, "model": instants["model"]}))  # events, an SSYNC model


@pytest.mark.parametrize("path", EVENTS[:3] + INSTANTS[:3], ids=lambda p: p.stem)
def test_a_committed_certificate_round_trips_through_the_type(path):
    raw = json.loads(path.read_text())
    c = Certificate.load(path)
    assert c.timing == raw["model"]["timing"] == form(raw)
    assert (c.events is not None) == (c.timing == "async")
    assert c.to_dict() == raw
    assert Certificate.from_dict(c.to_dict()) == c


@pytest.mark.parametrize("path", EVENTS[:2] + INSTANTS[:2], ids=lambda p: p.stem)
def test_an_older_file_is_upgraded_on_reading(path, tmp_path):
    raw = json.loads(path.read_text())
    old = copy.deepcopy(raw)
    if raw["model"]["timing"] == "async":
        old["format"] = FORMAT_ASYNC_1
    else:
        old["format"] = FORMAT_2
        del old["model"]["timing"]  # format 2 had no timing
    f = tmp_path / "old.json"
    f.write_text(json.dumps(old))
    c = Certificate.load(f)
    assert c.source_format == old["format"] and c.format == FORMAT_3
    assert c.to_dict() == raw
    assert certify_file(f) == certify_file(path)
    assert certify_file(path)[0]


def test_format_3_requires_the_timing_of_an_execution_of_instants():
    d = json.loads(INSTANTS[0].read_text())
    del d["model"]["timing"]
    with pytest.raises(CertificateFormatError, match="timing"):
        Certificate.from_dict(d, "cert.json")


def test_events_are_typed():
    c = Certificate.load(DOCS / "certificates/async/dieudonne-petit-cas1-n3.json")
    assert all(isinstance(e, Event) for e in c.events)
    assert c.events[0].kind == "look" and c.events[0].robots == (2,) and c.events[0].frames[0].mirror is True
    assert c.events[2] == Event("move", (1,), to=Fraction(1, 2), end=False)
    assert c.claim == "cas1" and c.instant == 11 and c.model.sigma == (Fraction(1, 64),) * 3


def test_one_certifier_for_both_forms():
    ssync = Certificate.load(DOCS / "certificates/dieudonne-petit-right-isosceles-n3.json")
    events = Certificate.load(DOCS / "certificates/async/dieudonne-petit-cas1-n3.json")
    assert certify(ssync).startswith("valid: a fair loop of 3 instants")
    assert certify(events).startswith("valid: 12 ASYNC events")


def test_as_async_is_a_conversion_inside_the_type():
    c = Certificate.load(DOCS / "certificates/dieudonne-petit-right-isosceles-n3.json")
    a = c.as_async()
    assert a.timing == "async" and a.model.k == 1 and a.steps == () and a.format == FORMAT_3
    looks = sum(len(s.active) for s in c.steps)
    assert len(a.events) == 2 * looks  # a Look and a whole Move per active robot and instant
    assert a.loop_start == sum(2 * len(s.active) for s in c.steps[:c.loop_start])
    assert a.from_ssync == {"steps": len(c.steps), "loop_start": c.loop_start}
    assert "fair ASYNC loop" in certify(a)
    assert Certificate.from_dict(a.to_dict()) == a
    assert a.as_async() is a
    safety = Certificate.load(DOCS / "certificates/dp-restless--cas1-n3.json")
    with pytest.raises(CertificateFormatError, match="non-gathering"):
        safety.as_async()


def test_a_malformed_certificate_of_events_is_exit_2_with_one_line(tmp_path):
    d = json.loads(EVENTS[0].read_text())
    d["events"][0]["colour"] = "red"
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(d))
    r = subprocess.run([sys.executable, "-m", "gatherlab", "certify", str(f)], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "event 0" in r.stderr and "'colour'" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def _certify(tmp_path, doc, name="c.json"):
    f = tmp_path / name
    f.write_text(json.dumps(doc))
    r = subprocess.run([sys.executable, "-m", "gatherlab", "certify", str(f)], capture_output=True, text=True,
                       cwd=ROOT)
    return r.returncode, (r.stdout + r.stderr).strip()


def test_json_numbers_of_a_certificate_of_events_are_read_exactly(tmp_path):
    """A JSON number such as 1.9 or 0.5 is that number, never cut to a whole one;
    the number strings the event form always took ("5e-1", " .5") still read."""
    d = json.loads((DOCS / "certificates/async/dieudonne-petit-cas1-n3.json").read_text())
    bad = copy.deepcopy(d)
    bad["events"][4]["to"] = 1.9  # beyond the end of the path
    code, said = _certify(tmp_path, bad)
    assert code == 1 and "got 19/10" in said, said
    half = copy.deepcopy(d)
    half["events"][2]["to"] = 0.5
    assert _certify(tmp_path, half)[0] == 0
    f = tmp_path / "half.json"
    f.write_text(json.dumps(half))
    assert Certificate.load(f).events[2].to == Fraction(1, 2)
    old = copy.deepcopy(d)
    old["format"] = FORMAT_ASYNC_1
    old["events"][2]["to"] = "5e-1"
    old["events"][4]["to"] = " 1"
    code, said = _certify(tmp_path, old)
    assert code == 0, said
    # n is the certifier's to compare with the start, before anything is built from it
    big = copy.deepcopy(d)
    big["n"], big["model"]["sigma"] = 300_000_000, "1/64"
    code, said = _certify(tmp_path, big)
    assert code == 1 and "n is 300000000 but initial holds 3 robots" in said


def test_format_3_needs_a_versioned_algorithm_in_both_forms(tmp_path):
    d = json.loads((DOCS / "certificates/async/dieudonne-petit-cas1-n3.json").read_text())
    d["algorithm"] = "dieudonne-petit"
    code, said = _certify(tmp_path, d)
    assert code == 2 and "is not a versioned algorithm id" in said and len(said.splitlines()) == 1
    d["format"] = FORMAT_ASYNC_1  # the older format names its algorithm unversioned: read, written as it was
    assert _certify(tmp_path, d)[0] == 0
    f = tmp_path / "old.json"
    f.write_text(json.dumps(d))
    c = Certificate.load(f)
    assert c.format == FORMAT_ASYNC_1 and c.to_dict()["format"] == FORMAT_ASYNC_1
    nd = json.loads((DOCS / "certificates/async/gather-r2-non-gathering-n3.json").read_text())
    del nd["loop_start"]
    code, said = _certify(tmp_path, nd)
    assert code == 1 and "missing field 'loop_start'" in said, said

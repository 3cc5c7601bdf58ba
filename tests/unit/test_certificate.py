"""Certificates as one checked type: the schema, loading, round trips and errors."""
import copy
import json
import math
import tempfile
from fractions import Fraction
from importlib import resources
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st
from jsonschema import Draft202012Validator

from gatherlab.claims.certificate import (
    FORMAT_1,
    FORMAT_2,
    FORMAT_3,
    Certificate,
    CertificateFormatError,
    FrameSpec,
    Model,
    Similarity,
    Step,
    certificate_schema,
    output_format,
)
from gatherlab.errors import GatherlabError

DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"
CERT_FILES = sorted(p for p in DOCS.glob("*.json")
                    if json.loads(p.read_text()).get("kind") in ("non-gathering", "safety"))
TOP_ORDER = ["format", "algorithm", "n", "model", "start_shape", "initial", "steps", "seed", "kind",
             "loop_start", "permutation", "similarity", "scale_squared", "claims", "claim", "label", "instant",
             "detail"]


def one_line(e) -> str:
    msg = str(e.value if hasattr(e, "value") else e)
    assert msg and len(msg.splitlines()) == 1 and "\n" not in msg, msg
    return msg


def doc(name="dp-restless--cas1-n3.json") -> dict:
    """A committed certificate, as the format-1 file it was written as (unversioned name)."""
    d = json.loads((DOCS / name).read_text())
    return {**d, "format": FORMAT_1, "algorithm": d["algorithm"].removesuffix("-v1")}


# -- the schema ---------------------------------------------------------------
def test_schema_is_packaged_and_valid_draft_2020_12():
    text = resources.files("gatherlab.claims").joinpath("certificate.schema.json").read_text(encoding="utf-8")
    schema = json.loads(text)
    assert schema == certificate_schema()
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(schema)


def test_error_type():
    assert issubclass(CertificateFormatError, GatherlabError)


# -- the committed certificates ---------------------------------------------------
def test_there_are_committed_certificates_of_both_kinds():
    kinds = {json.loads(p.read_text())["kind"] for p in CERT_FILES}
    assert kinds == {"non-gathering", "safety"}


@pytest.mark.parametrize("path", CERT_FILES, ids=lambda p: p.stem)
def test_committed_certificate_loads_and_round_trips(path):
    raw = json.loads(path.read_text())
    c = Certificate.load(path)
    assert c.kind == raw["kind"] and c.n == len(c.initial) == raw["n"]
    # the committed certificates name the versioned id they were made with
    assert c.source_format == FORMAT_3 and c.algorithm.endswith("-v1")
    assert all(isinstance(x, Fraction) for p in c.initial for x in p)
    assert Certificate.from_dict(c.to_dict()) == c
    # nothing is lost: the JSON form is the file
    assert c.to_dict() == raw
    assert list(c.to_dict()) == [k for k in TOP_ORDER if k in raw]


@pytest.mark.parametrize("path", sorted(DOCS.glob("*artefact*.json")), ids=lambda p: p.stem)
def test_an_artefact_is_not_a_certificate_but_holds_one(path):
    with pytest.raises(CertificateFormatError) as e:
        Certificate.load(path)
    assert "artefact" in one_line(e)
    inner = json.loads(path.read_text())["certificate"]
    assert Certificate.from_dict(inner).to_dict() == inner


# -- formats ------------------------------------------------------------------------
def test_format_2_rejects_an_unversioned_algorithm_which_format_1_accepts():
    d = doc()
    assert Certificate.from_dict(d).algorithm == "dp-restless"
    d["format"] = FORMAT_2
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(d, source="cert.json")
    assert one_line(e).startswith("cert.json: algorithm: 'dp-restless' is not a versioned algorithm id")


@pytest.mark.parametrize("name", ["dieudonne-petit-v1", "dp-restless-v12", "a-v0", "my_plugins.gather:Alg",
                                  "pkg.mod:Cls.factory", "plugins/my_alg.py:MyAlgorithm", "x.py:A",
                                  "my plugins/alg.py:A"])
def test_formats_2_and_3_accept_versioned_ids_and_plugin_references(name):
    for fmt in (FORMAT_2, FORMAT_3):
        d = {**doc(), "format": fmt, "algorithm": name}
        c = Certificate.from_dict(d)
        assert c.source_format == fmt and c.format == FORMAT_3 == output_format(name)  # format 2 is upgraded
        assert c.to_dict()["format"] == FORMAT_3


@pytest.mark.parametrize("name", ["dieudonne-petit", "Dieudonne-v1", "-v1", "dp-v1x", "dp-v1\n", "mod:",
                                  ":attr", " a.py:x", "mod:1x", "dir/file.txt:attr", "a.py:x\n", ""])
def test_format_2_rejects_other_names(name):
    d = {**doc(), "format": FORMAT_2, "algorithm": name}
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(d)
    assert one_line(e).startswith("algorithm: ")


def test_output_format_follows_the_algorithm_name():
    c = Certificate.from_dict({**doc(), "algorithm": "dp-restless-v3"})
    assert c.source_format == FORMAT_1 and c.format == FORMAT_3
    assert Certificate.from_dict(c.to_dict()) == c


# -- messages -------------------------------------------------------------------
@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["steps"][1].update(active=[]), "cert.json: steps/1/active: [] should be non-empty"),
    (lambda d: d["steps"][1]["stops"].update({"0": "abc"}), "cert.json: steps/1/stops/0: 'abc' is not an exact"),
    (lambda d: d["steps"][1]["stops"].update({"0": "1\n"}), "cert.json: steps/1/stops/0: '1\\n' is not an exact"),
    (lambda d: d["steps"][1]["stops"].update({"x": "1"}), "cert.json: steps/1/stops: key 'x' is not a robot"),
    (lambda d: d["steps"][0].update(typo=1), "cert.json: steps/0: Additional properties are not allowed"),
    (lambda d: d.update(algoritm="x"), "cert.json: Additional properties are not allowed ('algoritm'"),
    (lambda d: d.update(loop_start=0), "cert.json: loop_start: not a field of a safety certificate"),
    (lambda d: d.pop("label"), "cert.json: 'label' is a required property"),
    (lambda d: d.update(kind="sample"), "cert.json: kind: 'sample' is not one of"),
    (lambda d: d["model"].update(movement="teleport"), "cert.json: model/movement: 'teleport' is not one of"),
    (lambda d: d["model"].update(fairness_bound=0), "cert.json: model/fairness_bound: 0 is less than"),
    (lambda d: d["initial"].pop(), "cert.json: initial: 2 points for n = 3"),
    (lambda d: d["initial"].__setitem__(1, ["1"]), "cert.json: initial/1: ['1'] is not a point"),
    (lambda d: d["steps"][0].update(active=[0, 3]), "cert.json: steps/0/active/1: robot 3 does not exist"),
    (lambda d: d["steps"][0].update(active=[1, 1]), "cert.json: steps/0/active: [1, 1] has non-unique"),
    (lambda d: d["steps"][0].update(active=[0]), "cert.json: steps/0/stops/1: robot 1 is not active"),
    (lambda d: d.update(instant=3), "cert.json: instant: 3 is not a configuration of the trace"),
    (lambda d: d.update(n=True), "cert.json: n: True is not of type 'integer'"),
    (lambda d: d.update(seed=-1), "cert.json: seed: -1 is less than the minimum"),
])
def test_first_error_is_named_by_its_json_path(mutate, message):
    d = doc()
    mutate(d)
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(d, source="cert.json")
    assert one_line(e).startswith(message)


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.update(scale_squared="1"), "scale_squared: 1 is not |z|² = 1/4"),
    (lambda d: d.update(permutation=[0, 1]), "permutation: 2 entries for n = 3"),
    (lambda d: d.update(permutation=[0, 1, 3]), "permutation/2: robot 3 does not exist"),
    (lambda d: d.update(loop_start=1), "loop_start: 1 is not a step"),
    (lambda d: d.update(claim="cas1"), "claim: not a field of a non-gathering certificate"),
    (lambda d: d["similarity"].pop("reflect"), "similarity: 'reflect' is a required property"),
    (lambda d: d["model"].update(sigma=["1/64"] * 2), "model/sigma: 2 values of σ for n = 3"),
])
def test_non_gathering_errors(mutate, message):
    d = doc("dp-halfway--non-gathering-n3.json")
    mutate(d)
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(d)
    assert one_line(e).startswith(message)


# -- reading files ----------------------------------------------------------------
def test_dev_null_and_missing_path(tmp_path):
    with pytest.raises(CertificateFormatError) as e:
        Certificate.load("/dev/null")
    assert one_line(e).startswith("/dev/null: ")
    missing = tmp_path / "missing.json"
    with pytest.raises(CertificateFormatError) as e:
        Certificate.load(missing)
    assert one_line(e) == f"{missing}: certificate not found"
    with pytest.raises(CertificateFormatError) as e:
        Certificate.load(tmp_path)
    assert one_line(e) == f"{tmp_path}: a folder, not a certificate"


@pytest.mark.parametrize("text, message", [
    ("", "empty file"),
    ("{nope", "invalid JSON at line 1, column 2"),
    ("[1, 2]", "[1, 2] is not of type 'object'"),
    ('{"a": 1, "a": 2}', "the key 'a' is given twice"),
    ('{"n": NaN}', "NaN is not a number JSON allows"),
    ('{"n": -Infinity}', "-Infinity is not a number JSON allows"),
    ("[" * 100000 + "]" * 100000, "nested too deeply"),
])
def test_unreadable_json(tmp_path, text, message):
    path = tmp_path / "cert.json"
    path.write_text(text)
    with pytest.raises(CertificateFormatError) as e:
        Certificate.load(path)
    msg = one_line(e)
    assert msg.startswith(f"{path}: ") and message in msg


def test_not_utf8(tmp_path):
    path = tmp_path / "cert.json"
    path.write_bytes(b"\xff\xfe{}")
    with pytest.raises(CertificateFormatError) as e:
        Certificate.load(path)
    assert "not UTF-8" in one_line(e)


def test_5000_digit_integer_coordinate(tmp_path):
    text = (DOCS / "dp-restless--cas1-n3.json").read_text()
    path = tmp_path / "cert.json"
    first = json.dumps(json.loads(text)["initial"][0][0])  # (a coordinate of the start, as the file writes it)
    assert first in text
    for big in ["1" * 5000, '"' + "1" * 5000 + '"', '"1/' + "3" * 5000 + '"']:
        path.write_text(text.replace(first, big, 1))
        with pytest.raises(CertificateFormatError) as e:
            Certificate.load(path)
        msg = one_line(e)
        assert msg.startswith(f"{path}: ") and "more than 4300" in msg
    d = doc()
    d["initial"][0][0] = 10 ** 5000
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(d)
    assert one_line(e) == "initial/0/0: an integer with more than 4300 digits"
    d = doc()
    d["start_shape"] = 10 ** 5000  # the schema validator could not even print it
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(d)
    assert "start_shape" in one_line(e)


def test_non_string_keys_and_non_dicts():
    d = doc()
    d["steps"][0]["stops"] = {0: "1"}
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(d)
    assert one_line(e).startswith("steps/0/stops: key int 0")
    for bad in (None, [], "cert", 3):
        with pytest.raises(CertificateFormatError) as e:
            Certificate.from_dict(bad)
        one_line(e)


def test_load_and_save(tmp_path):
    c = Certificate.load(DOCS / "dp-halfway--non-gathering-n3.json")
    out = tmp_path / "out.json"
    c.save(out)
    text = out.read_text()
    assert text.endswith("}\n") and text == json.dumps(c.to_dict(), indent=1) + "\n"
    assert Certificate.load(out) == c


def test_save_refuses_an_invalid_certificate(tmp_path):
    c = Certificate.load(DOCS / "dp-halfway--non-gathering-n3.json")
    bad = Certificate(**{**c.__dict__, "steps": (Step(active=()),)})
    out = tmp_path / "out.json"
    with pytest.raises(CertificateFormatError) as e:
        bad.save(out)
    assert one_line(e).startswith(f"{out}: steps/0/active: [] should be non-empty")
    assert not out.exists()


# -- builders ---------------------------------------------------------------------
MODEL = {"scheduler": "ssync-adversary", "fairness_bound": 6, "movement": "non-rigid", "sigma": ["1/64"] * 3,
         "multiplicity": "strong", "frames": "random"}


def test_builders_reproduce_the_committed_certificates():
    for name in ("dp-halfway--non-gathering-n3.json", "dp-restless--cas1-n3.json"):
        d = doc(name)
        common = {"algorithm": d["algorithm"], "model": d["model"], "start_shape": d["start_shape"],
                  "initial": [tuple(Fraction(x) for x in p) for p in d["initial"]], "steps": d["steps"],
                  "seed": d["seed"]}
        if d["kind"] == "safety":
            c = Certificate.safety(**common, claim=d["claim"], instant=d["instant"], label=d["label"],
                                   detail=d["detail"])
        else:
            z, w = ([Fraction(x) for x in d["similarity"][k]] for k in "zw")
            c = Certificate.non_gathering(**common, loop_start=d["loop_start"], permutation=d["permutation"],
                                          similarity=(tuple(z), d["similarity"]["reflect"], tuple(w)),
                                          claims=d["claims"], detail=d["detail"])
        assert c.to_dict() == d


def test_builders_take_typed_parts():
    model = Model("fsync", None, "rigid", (Fraction(1),) * 2, "strong", "global")
    steps = [Step((1, 0), {0: Fraction(1, 2)}, {1: FrameSpec(Fraction(0), Fraction(-1), Fraction(3), True)})]
    c = Certificate.non_gathering(algorithm="dp-x-v1", model=model, start_shape="pair", initial=[(0, 0), (1, 0)],
                                  steps=steps, loop_start=0, permutation=(1, 0),
                                  similarity=Similarity((Fraction(-1), Fraction(0)), False, (Fraction(1), 0)))
    assert c.n == 2 and c.scale_squared == 1 and c.claims == () and c.steps == tuple(steps)
    assert c.to_dict()["format"] == FORMAT_3 and c.to_dict()["model"]["timing"] == "ssync"
    t = Certificate.trace(algorithm="dp-x-v1", model=model, start_shape="pair", initial=[(0, 0), ("1/2", 0)],
                          steps=[{"active": [0]}])
    assert t.steps == (Step((0,)),) and t.initial[1] == (Fraction(1, 2), 0) and t.detail is None
    assert set(t.to_dict()) == {"format", "algorithm", "n", "model", "start_shape", "initial", "steps", "kind"}


GARBAGE = [
    ("initial", [(0, "abc"), (1, 0), (2, 0)], "initial/0/1: 'abc' is not an exact number"),
    ("initial", [(0, 0.5), (1, 0), (2, 0)], "initial/0/1: 0.5 is not an exact number"),
    ("initial", [(0, math.nan), (1, 0), (2, 0)], "initial/0/1: nan is not an exact number"),
    ("initial", [(0, 0), (1, 0)], "model/sigma: 3 values of σ for n = 2"),  # n is len(initial)
    ("initial", [(Fraction(10 ** 5000, 3), 0)] * 3, "more than 4300 digits"),
    ("steps", [{"active": []}], "steps/0/active: [] should be non-empty"),
    ("steps", [{"active": [0], "stops": {0: "1", 2: "1"}}], "steps/0/stops/2: robot 2 is not active"),
    ("steps", [{"active": [0], "frames": {0: {"cos": 1}}}], "steps/0/frames/0: 'sin' is a required"),
    ("model", {**MODEL, "multiplicity": "strongest"}, "model/multiplicity: 'strongest' is not one of"),
    ("model", None, "model: None is not of type 'object'"),
    ("algorithm", 3, "algorithm: 3 is not of type 'string'"),
    ("start_shape", None, "start_shape: None is not of type 'string'"),
    ("instant", 9, "instant: 9 is not a configuration"),
    ("claim", "", "claim: '' should be non-empty"),
    ("seed", "7", "seed: '7' is not of type 'integer', 'null'"),
]


@pytest.mark.parametrize("key, value, message", GARBAGE)
def test_a_builder_given_garbage_raises(key, value, message):
    kw = {"algorithm": "dp-restless", "model": MODEL, "start_shape": "grid", "initial": [(0, 0), (1, 0), (2, 0)],
          "steps": [{"active": [0, 1, 2]}], "claim": "cas1", "instant": 1, "label": "Lemma cas1",
          "detail": "broken"}
    kw[key] = value
    with pytest.raises(CertificateFormatError) as e:
        Certificate.safety(**kw)
    msg = one_line(e)
    assert msg.startswith("building a safety certificate: ") and message in msg


def test_non_gathering_builder_checks_scale_squared():
    kw = {"algorithm": "dp-halfway", "model": MODEL, "start_shape": "grid", "initial": [(0, 0), (0, 0), (8, 0)],
          "steps": [{"active": [0, 1, 2]}], "loop_start": 0, "permutation": [0, 1, 2],
          "similarity": {"z": ["1/2", "0"], "reflect": False, "w": ["0", "0"]}}
    assert Certificate.non_gathering(**kw).scale_squared == Fraction(1, 4)
    with pytest.raises(CertificateFormatError) as e:
        Certificate.non_gathering(**kw, scale_squared=1)
    assert "scale_squared: 1 is not |z|² = 1/4" in one_line(e)
    with pytest.raises(CertificateFormatError) as e:
        Certificate.non_gathering(**{**kw, "similarity": ("1", False, (0, 0))})
    assert "similarity/z: '1' is not a point" in one_line(e)


# -- properties -------------------------------------------------------------------
exact = st.fractions(max_denominator=10 ** 6) | st.integers(-10 ** 40, 10 ** 40).map(Fraction)
point = st.tuples(exact, exact)
text = st.text(max_size=12)
word = st.text(min_size=1, max_size=12)
algorithm = (st.from_regex(r"\A[a-z0-9][a-z0-9-]{0,10}-v[0-9]{1,3}\Z")
             | st.from_regex(r"\A[A-Za-z_][A-Za-z0-9_]{0,6}(\.[a-z_][a-z0-9_]{0,4}){0,2}:[A-Za-z_][A-Za-z0-9_]{0,6}\Z")
             | st.from_regex(r"\A[a-z][a-z0-9_/]{0,10}\.py:[A-Za-z_][A-Za-z0-9_]{0,6}\Z")
             | st.sampled_from(["dieudonne-petit", "dp-halfway", "dp-restless", "dp-all-boundary"]))


@st.composite
def steps_for(draw, n):
    out = []
    for _ in range(draw(st.integers(0, 4))):
        active = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
        stopped = draw(st.lists(st.sampled_from(active), unique=True))
        framed = draw(st.lists(st.sampled_from(active), unique=True))
        out.append(Step(tuple(active), {r: draw(exact) for r in stopped},
                        {r: FrameSpec(draw(exact), draw(exact), draw(exact), draw(st.booleans())) for r in framed}))
    return tuple(out)


@st.composite
def certificates(draw):
    n = draw(st.integers(1, 5))
    kind = draw(st.sampled_from(["non-gathering", "safety", "trace"]))
    steps = draw(steps_for(n))
    if kind == "non-gathering" and not steps:
        steps = (Step(tuple(range(n))),)
    model = Model(draw(word), draw(st.none() | st.integers(1, 10 ** 6)), draw(st.sampled_from(["rigid", "non-rigid"])),
                  tuple(draw(exact) for _ in range(n)), draw(st.sampled_from(["strong", "weak", "none"])),
                  draw(st.sampled_from(["random", "fixed", "chirality", "global", "any"])))
    common = {"kind": kind, "algorithm": draw(algorithm), "n": n, "model": model, "start_shape": draw(text),
              "initial": tuple(draw(point) for _ in range(n)), "steps": steps,
              "seed": draw(st.none() | st.integers(0, 2 ** 64))}
    if kind == "non-gathering":
        sim = Similarity(draw(point), draw(st.booleans()), draw(point))
        return Certificate(**common, loop_start=draw(st.integers(0, len(steps) - 1)),
                           permutation=tuple(draw(st.permutations(range(n)))), similarity=sim,
                           scale_squared=sim.scale_squared, claims=tuple(draw(st.lists(word, max_size=3))),
                           detail=draw(st.none() | text))
    if kind == "safety":
        return Certificate(**common, claim=draw(word), instant=draw(st.integers(0, len(steps))), label=draw(text),
                           detail=draw(text))
    return Certificate(**common, detail=draw(st.none() | text))


@settings(max_examples=150, deadline=None)
@given(certificates())
def test_random_certificates_round_trip_through_json_text(c):
    d = c.to_dict()
    assert list(d) == [k for k in TOP_ORDER if k in d]
    again = Certificate.from_dict(json.loads(json.dumps(d, indent=1)))
    assert again == c and again.to_dict() == d
    assert again.source_format == c.format == output_format(c.algorithm)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "c.json"
        c.save(path)
        assert Certificate.load(path) == c


# the JSON paths of a certificate's parts, and what each holds
def _walk(d, path=()):
    yield path, d
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _walk(v, (*path, k))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from _walk(v, (*path, i))


def _get(d, path):
    for p in path:
        d = d[p]
    return d


REQUIRED = {"model": ["scheduler", "fairness_bound", "movement", "sigma", "multiplicity", "frames"],
            "step": ["active", "stops", "frames"], "frame": ["cos", "sin", "scale", "mirror"],
            "similarity": ["z", "reflect", "w"]}
TOP_REQUIRED = {"non-gathering": ["loop_start", "permutation", "similarity", "scale_squared", "claims"],
                "safety": ["claim", "instant", "label", "detail"], "trace": []}
CLOSED = {"model", "step", "frame", "similarity", "stops", "frames"}


def _part(path) -> str:
    """What the object at ``path`` is: top, model, step, frame, similarity, stops, frames or other."""
    if path == ():
        return "top"
    if path in (("model",), ("similarity",)):
        return path[0]
    if len(path) == 2 and path[0] == "steps":
        return "step"
    if len(path) == 3 and path[0] == "steps" and path[2] in ("stops", "frames"):
        return path[2]
    if len(path) == 4 and path[0] == "steps" and path[2] == "frames":
        return "frame"
    return "other"


def _wrong(value, path):
    """Values of a JSON type that the schema does not allow at ``path``."""
    nullable = path in (("seed",), ("model", "fairness_bound"))
    if isinstance(value, bool):
        return ["x", 0, 1.5, [], {}, None]
    if isinstance(value, int):
        return ["x", 1.5, [], {}, True] + ([] if nullable else [None])
    if isinstance(value, str):
        return [None, True, 1.5, [], {}]  # ints are exact numbers, so not wrong everywhere
    if value is None:
        return ["x", 1.5, [], {}, True]
    if isinstance(value, list):
        return ["x", 0, {}, None, True]
    return ["x", 0, [], None, True]


@st.composite
def mutations(draw, d):
    """A copy of the JSON form ``d`` with one thing wrong."""
    d = copy.deepcopy(d)
    parts = [(p, v) for p, v in _walk(d)]
    kinds = ["delete", "add", "wrong type", "nan"] + (["empty active", "bad stop"] if d["steps"] else [])
    what = draw(st.sampled_from(kinds))
    if what == "delete":
        choices = [((), k) for k in ["format", "kind", "algorithm", "n", "model", "start_shape", "initial", "steps",
                                     *TOP_REQUIRED[d["kind"]]]]
        choices += [(p, k) for p, v in parts for k in REQUIRED.get(_part(p), [])]
        path, key = draw(st.sampled_from(choices))
        del _get(d, path)[key]
    elif what == "add":
        path = draw(st.sampled_from([p for p, _ in parts if _part(p) in CLOSED | {"top"}]))
        _get(d, path)["x_" + draw(st.text(max_size=5))] = draw(st.sampled_from([0, "1", None, [], {}]))
    elif what in ("wrong type", "nan"):
        path, value = draw(st.sampled_from(parts[1:]))
        new = math.nan if what == "nan" else draw(st.sampled_from(_wrong(value, path)))
        _get(d, path[:-1])[path[-1]] = new
    elif what == "empty active":
        d["steps"][draw(st.integers(0, len(d["steps"]) - 1))]["active"] = []
    else:
        step = d["steps"][draw(st.integers(0, len(d["steps"]) - 1))]
        step["stops"][str(draw(st.sampled_from(step["active"])))] = draw(st.sampled_from(["abc", "", "1/0", "1e3",
                                                                                           "0x1", " 1", "1.", "∞"]))
    return what, d


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mutations_of_a_valid_certificate_raise_one_line_format_errors(data):
    c = data.draw(certificates())
    what, bad = data.draw(mutations(c.to_dict()))
    note(what)
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(bad, source="cert.json")
    assert one_line(e).startswith("cert.json: ")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bad.json"
        path.write_text(json.dumps(bad, indent=1))  # NaN is written as the non-JSON token NaN
        with pytest.raises(CertificateFormatError) as e:
            Certificate.load(path)
        assert one_line(e).startswith(f"{path}: ")


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_mutations_of_the_committed_certificates_raise_one_line_format_errors(data):
    path = data.draw(st.sampled_from(CERT_FILES))
    what, bad = data.draw(mutations(json.loads(path.read_text())))
    note(what)
    with pytest.raises(CertificateFormatError) as e:
        Certificate.from_dict(bad, source=path.name)
    assert one_line(e).startswith(f"{path.name}: ")


@settings(max_examples=200, deadline=None)
@given(st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5),
                    lambda kids: st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=5), kids, max_size=4),
                    max_leaves=20))
def test_any_json_value_gives_a_certificate_or_a_format_error(value):
    try:
        Certificate.from_dict(value)
    except CertificateFormatError as e:
        one_line(e)


@pytest.mark.parametrize("where", ["stops", "frames"])
@pytest.mark.parametrize("key", ["1" + "0" * 5000, "０", "-1", "01", "1" * 10])
def test_a_robot_key_that_is_no_robot_index_is_refused(where, key):
    from gatherlab.claims.certificate import Certificate, CertificateFormatError
    d = json.loads((DOCS / "dieudonne-petit--bivalent-n4.json").read_text())
    step = next(s for s in d["steps"] if s[where])
    step[where][key] = next(iter(step[where].values()))
    with pytest.raises(CertificateFormatError, match=f"steps/{d['steps'].index(step)}/{where}"):
        Certificate.from_dict(d, source="x")


@pytest.mark.parametrize("key", ["9" * 5000, "x", "１"])
def test_an_async_read_key_that_is_no_robot_index_is_refused(key):
    from gatherlab.claims.certificate import Certificate, CertificateFormatError
    d = json.loads((DOCS / "async" / "viglietta-2-cm-atomic-rigid-n2.json").read_text())
    d["events"][0]["reads"] = {key: 0}
    with pytest.raises(CertificateFormatError, match="event 0 .look., reads"):
        Certificate.from_dict(d, source="x")


def test_a_step_whose_active_robots_are_lists_is_refused_in_one_line(tmp_path, capsys):
    """Found by ``make fuzz``: the schedule's early check hashed the robots before it typed them."""
    from gatherlab.cli import main
    d = json.loads((DOCS / "dieudonne-petit-right-isosceles-n3.json").read_text())
    d["steps"][0]["active"] = [[0]]
    (tmp_path / "c.json").write_text(json.dumps(d))
    with pytest.raises(SystemExit) as e:
        main(["certify", str(tmp_path / "c.json")])
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.startswith("gatherlab: error: ") and len(err.strip().splitlines()) == 1, err

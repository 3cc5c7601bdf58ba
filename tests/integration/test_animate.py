"""Traces, replays and animations: the files, and the HTML player in a real browser.

The browser is Debian's headless Chromium, driven by Selenium through Debian's
chromedriver (``scripts/system-deps``, run by ``make test``, installs both).
"""
from __future__ import annotations

import io
import json
import shutil
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import gatherlab
from gatherlab import GatherlabError
from gatherlab.viz.trace import FORMAT, read

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
LOOP = ROOT / "docs" / "certificates" / "dieudonne-petit-right-isosceles-n3.json"
ARTEFACT = ROOT / "docs" / "certificates" / "dieudonne-petit-rigid--artefact-0.json"
ASYNC = ROOT / "docs" / "certificates" / "async" / "gather-r2-crash-non-gathering-n3.json"


def gl(*args, cwd=None):
    return subprocess.run([str(BIN / "gatherlab"), *map(str, args)], capture_output=True, text=True, cwd=cwd)


# --- traces ------------------------------------------------------------------------------------------------


def test_a_run_trace_replays_and_a_changed_one_does_not(tmp_path):
    trace = tmp_path / "run.jsonl"
    r = gl("run", "--n", 7, "--init", "clusters", "--seed", 4, "--arithmetic", "exact", "--movement", "rigid",
           "--trace", trace)
    assert r.returncode == 0, r.stderr
    header, instants, end = read(trace)
    assert header["format"] == FORMAT and header["source"] == "run" and header["spec"]["seed"] == 4
    assert end["outcome"] == "gathered" and end["instants"] < len(instants)  # then the closure window
    first = instants[0]
    assert all(isinstance(x, str) for p in first["positions"] for x in p)  # exact numbers as strings
    assert first["multiplicities"] and all(k > 1 for _, _, k in first["multiplicities"])
    assert len(first["cases"]) == len(first["actions"]) == len(first["destinations"]) == len(first["active"])
    assert "r2" in first["sec"] and first["sec"]["radius"] > 0
    ok = gl("replay", trace)
    assert ok.returncode == 0 and "matches:" in ok.stdout, ok.stdout + ok.stderr
    lines = trace.read_text().splitlines()
    bad = json.loads(lines[2])
    bad["positions"][0] = ["1/3", "1/3"]
    (tmp_path / "changed.jsonl").write_text("\n".join([*lines[:2], json.dumps(bad), *lines[3:]]) + "\n")
    changed = gl("replay", tmp_path / "changed.jsonl")
    assert changed.returncode == 1 and "differs at instant 1: positions" in changed.stdout
    (tmp_path / "cut.jsonl").write_text("\n".join(lines[:-1]) + "\n")
    cut = gl("replay", tmp_path / "cut.jsonl")
    assert cut.returncode == 1 and "no end line" in cut.stdout


def test_bad_traces_are_one_line_errors(tmp_path):
    cases = {"empty.jsonl": "", "notjson.jsonl": "{nope\n", "other.jsonl": json.dumps({"format": "x"}) + "\n",
             "order.jsonl": json.dumps({"format": FORMAT, "source": "run", "n": 1}) + "\n"
             + json.dumps({k: [] for k in ("positions", "active", "cases", "actions", "destinations", "stops",
                                            "multiplicities")} | {"t": 5, "case": "x", "sec": {}}) + "\n"}
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        r = gl("replay", tmp_path / name)
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, (name, r.stderr)
    r = gl("replay", tmp_path / "missing.jsonl")
    assert r.returncode == 2 and "cannot read" in r.stderr
    r = gl("run", "--n", 5, "--trace", tmp_path / "t.json")
    assert r.returncode == 2 and ".jsonl" in r.stderr


def test_hostile_traces_are_refused_in_one_line_by_replay_and_animate(tmp_path):
    """Read as strict JSON through the one number parser: an exact coordinate with a huge exponent (which
    would hang), a key given twice, an instant numbered false, a FIFO; each is a one-line error, status 2."""
    import os

    trace = tmp_path / "run.jsonl"
    assert gl("run", "--n", 3, "--seed", 1, "--arithmetic", "exact", "--max-instants", 5, "--trace",
              trace).returncode == 0
    lines = trace.read_text().splitlines()
    first = json.loads(lines[1])

    def changed(name, line0=lines[0], line1=None):
        f = tmp_path / name
        f.write_text("\n".join([line0, line1 or lines[1], *lines[2:]]) + "\n")
        return f

    exponent = changed("exponent.jsonl", line1=json.dumps({**first, "positions": [["1e999999999", "0"],
                                                                                 *first["positions"][1:]]}))
    twice = changed("twice.jsonl", line0=lines[0][:-1] + ',"n":3}')
    false = changed("false.jsonl", line1=json.dumps({**first, "t": False}))
    fifo = tmp_path / "fifo.jsonl"
    os.mkfifo(fifo)
    deep = changed("deep.jsonl", line1=json.dumps({**first, "sec": [[[]]]})[:-1] + ', "x": ' + "[" * 900
                   + "]" * 900 + "}")
    for f, message in ((exponent, "positions must be the n = 3 robots' points"), (twice, "the key 'n' is given twice"),
                       (false, "instant 'False' out of order"), (fifo, "not a regular file"),
                       (deep, "line 2")):
        for args in (["replay", f], ["animate", f, "--out", tmp_path / "p.html"]):
            r = subprocess.run([str(BIN / "gatherlab"), *map(str, args)], capture_output=True, text=True, timeout=60)
            assert r.returncode == 2 and r.stderr.count("\n") == 1 and message in r.stderr, (args, r.stderr)
    assert gl("replay", trace).returncode == 0  # the untouched trace still matches


def test_event_traces_of_async_runs_and_certificates(tmp_path):
    trace = tmp_path / "async.jsonl"
    r = gatherlab.simulate(n=5, seed=1, timing="async", trace=trace)
    header, events, end = read(trace)
    assert header["timing"] == "events" and end["instants"] == r.instants
    assert {e["event"] for e in events} == {"look", "move"} and any(e["under_way"] for e in events)
    assert gl("replay", trace).returncode == 0
    out = tmp_path / "crash.html"
    r = gl("animate", ASYNC, "--out", out, "--passes", 2, "--trace", tmp_path / "crash.jsonl")
    assert r.returncode == 0, r.stderr
    _, events, _ = read(tmp_path / "crash.jsonl")
    assert any("crashed" in e for e in events) and any(a == "crash" for e in events for a in e["actions"])
    assert gl("replay", tmp_path / "crash.jsonl").returncode == 0


def test_a_certificate_trace_unrolls_its_loop(tmp_path):
    cert = json.loads(LOOP.read_text())
    loop = len(cert["steps"]) - cert["loop_start"]
    for passes in (0, 5):
        r = gl("animate", LOOP, "--out", tmp_path / "l.html", "--passes", passes, "--trace", tmp_path / "l.jsonl")
        assert r.returncode == 0, r.stderr
        _, instants, end = read(tmp_path / "l.jsonl")
        assert len(instants) == len(cert["steps"]) + passes * loop == end["instants"]
        radii = [i["sec"]["radius"] for i in instants]
        assert radii[-1] < radii[0] / 2 ** (passes / 2) * 1.01  # smaller by 1/sqrt(2) at every move of a pass
        assert gl("replay", tmp_path / "l.jsonl").returncode == 0


# --- animations --------------------------------------------------------------------------------------------


def test_a_gif_has_the_frames_asked_for(tmp_path):
    out = tmp_path / "loop.gif"
    r = gl("animate", LOOP, "--out", out, "--passes", 8, "--frames", 17, "--quiet")
    assert r.returncode == 0 and "17 frames" in r.stdout, r.stderr
    im = Image.open(out)
    assert im.n_frames == 17
    im.seek(9)
    assert len({tuple(p) for p in np.asarray(im.convert("RGB")).reshape(-1, 3)[::7].tolist()}) > 3  # not blank
    few = gl("animate", LOOP, "--out", tmp_path / "few.gif", "--passes", 0, "--frames", 50, "--quiet")
    assert few.returncode == 0 and Image.open(tmp_path / "few.gif").n_frames == 5  # the certificate and its end


def test_an_mp4_is_written_with_ffmpeg(tmp_path):
    assert shutil.which("ffmpeg"), "ffmpeg is missing: scripts/system-deps installs it"
    out = tmp_path / "loop.mp4"
    r = gl("animate", LOOP, "--out", out, "--passes", 3, "--frames", 12, "--quiet")
    assert r.returncode == 0, r.stderr
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames", "-of", "csv=p=0", str(out)], capture_output=True, text=True)
    assert probe.stdout.strip() == "12"


def test_without_ffmpeg_an_mp4_is_a_clear_error(tmp_path, monkeypatch):
    from matplotlib import animation
    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    from gatherlab.viz.animate import animate
    with pytest.raises(GatherlabError, match="needs ffmpeg"):
        animate(LOOP, tmp_path / "x.mp4")


def test_animate_refuses_bad_input_in_one_line(tmp_path):
    (tmp_path / "bad.json").write_text('{"format": "gatherlab-certificate-2", "steps": 3}')
    for args in ((LOOP, "--out", tmp_path / "x.png"), (tmp_path / "none.json", "--out", tmp_path / "x.gif"),
                 (tmp_path / "bad.json", "--out", tmp_path / "x.html"), (LOOP, "--out", tmp_path / "x.gif", "--frames", 0),
                 (LOOP, "--out", tmp_path / "x.html", "--passes", -1), (LOOP, "--out", tmp_path / "x.gif", "--fps", 0)):
        r = gl("animate", *args)
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, (args, r.stderr)


def test_the_html_player_is_self_contained(tmp_path):
    out = tmp_path / "loop.html"
    assert gl("animate", LOOP, "--out", out).returncode == 0
    text = out.read_text()
    assert "<script src" not in text and "http://" not in text and "https://" not in text
    assert '<script id="film" type="application/json">{' in text


# --- the player in a real browser --------------------------------------------------------------------------


def _text(d, id_):
    return d.find_element("id", id_).text


def _not_blank(png: bytes) -> None:
    im = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    assert (im.min(axis=2) < 200).mean() > 0.002  # drawn pixels, not a white page
    assert len({tuple(p) for p in im.reshape(-1, 3)[::97]}) > 5


def test_the_player_steps_through_the_right_isosceles_loop(browser, tmp_path):
    out = tmp_path / "loop.html"
    assert gl("animate", LOOP, "--out", out, "--passes", 10).returncode == 0
    browser.get(out.as_uri())
    assert _text(browser, "instant") == "instant 0" and _text(browser, "frame") == "frame 1 / 35"  # and the end
    canvas = browser.find_element("css selector", "canvas.view")
    assert canvas.get_attribute("data-discs") == "3"
    for _ in range(4):
        browser.find_element("id", "step").click()
    assert _text(browser, "instant") == "instant 4"
    assert _text(browser, "case") == "case: sec-no-inside"
    r4 = float(_text(browser, "scale").split()[-1])
    browser.find_element("id", "back").click()
    assert _text(browser, "instant") == "instant 3"
    # scrub to the last frame: the loop is still in view (the zoom follows), nine passes smaller
    browser.execute_script("const s = document.getElementById('scrub'); s.value = 34; s.dispatchEvent(new Event('input'))")
    assert _text(browser, "instant") == "instant 34" and canvas.get_attribute("data-discs") == "3"
    assert "the end (non-gathering)" in _text(browser, "case")
    assert float(_text(browser, "scale").split()[-1]) < r4 / 20
    _not_blank(canvas.screenshot_as_png)
    _not_blank(browser.get_screenshot_as_png())
    # play, then pause: the frame moved on
    browser.execute_script("window.player.show(0)")
    browser.find_element("id", "play").click()  # 1x: two frames a second
    assert browser.find_element("id", "play").text == "pause"
    time.sleep(1.3)
    browser.find_element("id", "play").click()
    assert 1 <= browser.execute_script("return window.player.state.frame") < 34
    assert browser.find_element("id", "play").text == "play"


def test_the_player_shows_an_artefact_side_by_side(browser, tmp_path):
    out = tmp_path / "artefact.html"
    assert gl("animate", ARTEFACT, "--out", out, "--passes", 40).returncode == 0
    browser.get(out.as_uri())
    assert len(browser.find_elements("css selector", "canvas.view")) == 2
    labels = [e.text for e in browser.find_elements("css selector", ".label")]
    assert labels[0] == "exact" and labels[1].startswith("float")
    assert _text(browser, "parting") == ""
    film = browser.execute_script("return window.player.film")
    part = film["parting"]
    assert isinstance(part, int) and part > 0
    browser.execute_script(f"window.player.show({part})")
    assert f"parted from the exact one at instant {part}" in _text(browser, "parting")
    assert "|" in _text(browser, "case")  # the case of each replay
    _not_blank(browser.get_screenshot_as_png())


def test_the_player_draws_ten_thousand_robots(browser, tmp_path):
    trace, out = tmp_path / "big.jsonl", tmp_path / "big.html"
    with pytest.warns(gatherlab.ModelWarning):  # n even
        r = gatherlab.simulate(n=10_000, seed=2, movement="rigid", trace=trace)
    assert r.gathered
    rep = gl("animate", trace, "--out", out)
    assert rep.returncode == 0 and "of 10000 robots" in rep.stdout
    browser.get(out.as_uri())
    canvas = browser.find_element("css selector", "canvas.view")
    _, instants, _ = read(trace)
    occupied = len({tuple(p) for p in instants[0]["positions"]})
    assert 9_900 < occupied and canvas.get_attribute("data-discs") == str(occupied)  # one disc per point
    frames = browser.execute_script("return window.player.count")
    for _ in range(frames - 1):
        browser.find_element("id", "step").click()
    assert _text(browser, "instant") == f"instant {instants[-1]['t'] + 1}"  # the closure window and the end
    assert int(canvas.get_attribute("data-discs")) < 10_000  # robots have met
    _not_blank(canvas.screenshot_as_png)


def test_the_player_flags_the_claim_a_certificate_breaks(browser):
    page = ROOT / "docs" / "players" / "dp-restless--cas1-n3.html"
    browser.get(page.as_uri())
    assert _text(browser, "violations") == ""
    browser.execute_script("window.player.show(window.player.count - 1)")
    assert _text(browser, "violations") == "claim failed: cas1"


def test_the_player_shows_the_events_of_an_async_certificate(browser, tmp_path):
    out = tmp_path / "async.html"
    assert gl("animate", ASYNC, "--out", out).returncode == 0
    browser.get(out.as_uri())
    assert _text(browser, "instant") == "event 0"
    for _ in range(3):
        browser.find_element("id", "step").click()
    assert _text(browser, "instant") == "event 3" and "by robot" in _text(browser, "case")


# --- found by an independent review ---------------------------------------------------------------------


def test_the_loop_keeps_its_shape_however_small(tmp_path):
    from gatherlab.viz.animate import film_of
    frames = film_of(LOOP, passes=40)["panels"][0]["frames"]

    def sides(f):
        p = f["pos"]
        return sorted(float(np.hypot(*(p[i] - p[j]))) for i, j in ((0, 1), (1, 2), (0, 2)))
    first = sides(frames[1])
    for f in frames[1:-1:3]:  # every pass starts on a right isosceles triangle again, turned and smaller
        assert np.allclose(sides(f), first, atol=1e-9), f["t"]
    assert frames[-2]["r"] < 1e-17


def test_tiny_and_huge_exact_configurations_are_traced_and_drawn(tmp_path):
    for scale in (Fraction(1, 10 ** 320), Fraction(10 ** 320)):
        cfg = [[str(Fraction(a) * scale) for a in p] for p in ([0, 0], [3, 1], [1, 4], [5, 2], [2, 2])]
        (tmp_path / "c.json").write_text(json.dumps({"robots": cfg}))
        trace = tmp_path / "c.jsonl"
        r = gl("run", "--config", tmp_path / "c.json", "--arithmetic", "exact", "--seed", 2, "--trace", trace)
        assert r.returncode == 0, r.stderr
        from gatherlab.viz.animate import film_of
        first = film_of(trace)["panels"][0]["frames"][0]
        assert len({tuple(p) for p in first["pos"].round(6).tolist()}) == 5  # five points, not one
        assert gl("replay", trace).returncode == 0


def test_replay_compares_every_field(tmp_path):
    trace = tmp_path / "a.jsonl"
    gatherlab.simulate(n=5, seed=5, timing="async", crash=1, trace=trace)
    lines = [json.loads(x) for x in trace.read_text().splitlines()]
    for name, change in (("under_way", lambda L: L[4].__setitem__("under_way", [])),
                         ("event", lambda L: L[4].__setitem__("event", "looks")),
                         ("header", lambda L: L[0].__setitem__("arithmetic", "exact")),
                         ("end", lambda L: L[-1]["end"].__setitem__("epochs", 99))):
        changed = json.loads(json.dumps(lines))
        change(changed)
        (tmp_path / "b.jsonl").write_text("".join(json.dumps(x) + "\n" for x in changed))
        r = gl("replay", tmp_path / "b.jsonl")
        assert r.returncode == 1 and "differs" in r.stdout, (name, r.stdout, r.stderr)


def test_replay_and_animate_run_no_code_a_file_names(tmp_path):
    marker = tmp_path / "ran"
    (tmp_path / "evil.py").write_text(f"open({str(marker)!r}, 'w').write('x')\ndef x(view, kernel):\n    pass\n")
    trace = tmp_path / "t.jsonl"
    gatherlab.simulate(n=3, seed=1, movement="rigid", trace=trace)
    lines = [json.loads(x) for x in trace.read_text().splitlines()]
    lines[0]["spec"]["algorithm"] = f"{tmp_path / 'evil.py'}:x"
    trace.write_text("".join(json.dumps(x) + "\n" for x in lines))
    r = gl("replay", trace)
    assert r.returncode == 2 and "plugin" in r.stderr and not marker.exists()


def test_bad_bytes_and_invalid_certificates_are_refused(tmp_path):
    (tmp_path / "b.jsonl").write_bytes(b"\xff\xfe\n")
    for cmd in (("replay", tmp_path / "b.jsonl"), ("animate", tmp_path / "b.jsonl", "--out", tmp_path / "b.html")):
        r = gl(*cmd)
        assert r.returncode == 2 and "UTF-8" in r.stderr, r.stderr
    cert = json.loads(LOOP.read_text())
    cert["permutation"] = [1, 1, 1]
    (tmp_path / "bad.json").write_text(json.dumps(cert))
    r = gl("animate", tmp_path / "bad.json", "--out", tmp_path / "bad.html")
    assert r.returncode == 2 and "certif" in r.stderr and r.stderr.count("\n") == 1


def test_thinning_keeps_every_flagged_instant(tmp_path):
    trace = tmp_path / "v.jsonl"
    r = gatherlab.simulate(n=5, algorithm="dp-restless", check_claims=True, arithmetic="exact", seed=1,
                           max_instants=300, trace=trace)
    flagged = {v["instant"] for v in r.violations}
    assert len(flagged) > 10
    from gatherlab.viz.animate import film_of, thin
    film = thin(film_of(trace), 30)
    frames = film["panels"][0]["frames"]
    assert len(frames) == 30 and flagged <= {f["t"] for f in frames if f["violations"]}


def test_a_title_cannot_break_the_player(browser, tmp_path):
    from gatherlab.viz.animate import film_of, html
    film = film_of(LOOP, passes=1)
    film["title"] = 'x<!--<script>"/*FILM*/null{{title}}</script>'
    (tmp_path / "t.html").write_text(html(film))
    browser.get((tmp_path / "t.html").as_uri())
    assert browser.execute_script("return window.player.count") == len(film["panels"][0]["frames"])
    assert _text(browser, "title") == film["title"]

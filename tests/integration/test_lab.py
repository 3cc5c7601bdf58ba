"""`gatherlab lab`: its JSON API (Starlette's test client) and its page in
headless Chromium (Selenium): place three robots on a right isosceles triangle,
choose round-robin and rigid moves, run: the page shows the loop and its
certificate verifies; bad input in the form is one line, and nothing typed is lost."""
import json
import socket
import threading
import time

import pytest

from gatherlab.lab.app import create_app

starlette_testclient = pytest.importorskip("starlette.testclient")

TRIANGLE = [["1", "1"], ["0", "1"], ["0", "2"]]


@pytest.fixture(scope="module")
def client():
    with starlette_testclient.TestClient(create_app(), base_url="http://127.0.0.1:8765") as c:
        yield c


def test_run_recognises_the_loop_and_says_how_to_run_it_again(client):
    r = client.post("/api/run", json={"robots": "1, 1\n0 1\n0,2", "scheduler": "round-robin", "movement": "rigid",
                                      "arithmetic": "exact", "seed": "0"})
    assert r.status_code == 200, r.text
    d = r.json()
    assert "cycle up to similarity from instant 1 (length 3, scale² 1/8)" in d["text"]
    assert d["certificate"]["kind"] == "non-gathering" and d["cycle"]["scale2"] == "1/8"
    assert d["command"].startswith("echo '{\"robots\": [[\"1\", \"1\"], [\"0\", \"1\"], [\"0\", \"2\"]]}' > start.json")
    assert "gatherlab run --config start.json --scheduler round-robin --movement rigid --arithmetic exact --seed 0" \
        in d["command"] and d["command"].endswith("--certificate loop.json")
    assert "gatherlab.simulate(config=[['1', '1'], ['0', '1'], ['0', '2']], scheduler='round-robin'" in d["python"]
    assert '<script id="film"' in d["player"]
    c = client.post("/api/certify", json={"certificate": d["certificate"]}).json()
    assert c["ok"] and c["text"].startswith("valid: a fair loop of 3 instants from instant 1")


def test_the_command_shown_gives_the_answer_again(client, tmp_path):
    import os
    import subprocess
    import sys
    d = client.post("/api/run", json={"robots": TRIANGLE, "scheduler": "round-robin", "movement": "rigid",
                                      "arithmetic": "exact", "seed": "3"}).json()
    env = {**os.environ, "PATH": f"{os.path.dirname(sys.executable)}{os.pathsep}{os.environ['PATH']}"}
    p = subprocess.run(["bash", "-c", d["command"]], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[:2] == d["text"].splitlines()[:2]  # the same header and outcome
    assert json.loads((tmp_path / "loop.json").read_text()) == d["certificate"]
    code = subprocess.run([sys.executable, "-c", d["python"] + ".outcome"], capture_output=True, text=True)
    assert code.returncode == 0, code.stderr


def test_more_options_reach_every_model_option(client):
    d = client.post("/api/run", json={"robots": TRIANGLE, "arithmetic": "exact", "seed": 1, "player": False,
                                      "more": "timing=async, k=1; max_bits=2048"}).json()
    assert "error" not in d, d
    assert d["text"].splitlines()[0].split(":")[0] == "dieudonne-petit-v1" and "async" in d["text"].splitlines()[0]
    assert "--timing async --k 1 --max-bits 2048" in d["command"] and "timing='async', k=1" in d["python"]
    bad = client.post("/api/run", json={"robots": TRIANGLE, "more": "timeing=async"})
    assert bad.status_code == 400 and "is not name=value of a model option" in bad.json()["error"] and \
        "timing" in bad.json()["error"]


def test_step_hunt_and_parse(client):
    s = client.post("/api/step", json={"robots": TRIANGLE, "arithmetic": "exact", "seed": 1}).json()
    assert [r["case"] for r in s["robots"]] == ["sec-no-inside"] * 3 and "gatherlab decide start.json" in s["command"]
    h = client.post("/api/hunt", json={"robots": TRIANGLE, "movement": "rigid", "episodes": 20, "seed": 0}).json()
    assert "hunt: dieudonne-petit-v1" in h["text"] and "gatherlab hunt --algorithm dieudonne-petit --n 3" in \
        h["command"] and h["certificates"]
    p = client.post("/api/parse", json={"robots": '{"robots": [["1/3", 0], [2, "-0.5"]]}'}).json()
    assert p["robots"] == [["1/3", "0"], ["2", "-1/2"]]


@pytest.mark.parametrize("body, status, message", [
    ({"robots": "1, x"}, 400, "is not a number or fraction"),
    ({"robots": ""}, 400, "place at least two robots"),
    ({"robots": [[0, 0]]}, 400, "at least two robots"),
    ({"robots": TRIANGLE, "scheduler": "nope"}, 400, "scheduler"),
    ({"robots": TRIANGLE, "seed": "abc"}, 400, "seed: a whole number"),
    ({"robots": TRIANGLE, "algorithm": "/tmp/x.py:rule"}, 400, "runs only with --trust"),
    ({"certificate": "{"}, 400, "certificate: not JSON"),
])
def test_bad_input_is_one_line(client, body, status, message):
    action = "certify" if "certificate" in body else "run"
    r = client.post(f"/api/{action}", json=body)
    assert r.status_code == status and message in r.json()["error"] and "\n" not in r.json()["error"], r.text


def test_what_is_not_an_action_or_not_json(client):
    json_type = {"Content-Type": "application/json"}
    assert client.post("/api/nope", json={}).status_code == 404
    r = client.post("/api/run", content=b"{not json", headers=json_type)
    assert r.status_code == 400 and "not JSON" in r.json()["error"]
    assert client.post("/api/run", content=b"[1, 2]", headers=json_type).status_code == 400
    assert client.post("/api/run", content=b" " * (1 << 21), headers=json_type).status_code == 413
    assert client.get("/").status_code == 200 and "gatherlab lab" in client.get("/").text
    for bad in ({"robots": TRIANGLE, "max_instants": 10**9}, {"robots": TRIANGLE, "episodes": [3]},
                {"robots": TRIANGLE, "episodes": True}, {"robots": TRIANGLE, "more": "_alg=x"},
                {"robots": TRIANGLE, "frames": "fixed", "episodes": 5}):
        action = "hunt" if "episodes" in bad or bad.get("frames") == "fixed" else "run"
        r = client.post(f"/api/{action}", json=bad)
        assert r.status_code == 400 and "\n" not in r.json()["error"], (bad, r.text)


def test_only_its_own_page_may_drive_the_lab(tmp_path):
    """No other site (an Origin of its own, a DNS name rebound to this machine) and no form post of another
    page (a body that is not JSON) reaches an action: with --trust an action may run a plugin's code."""
    marker = tmp_path / "ran"
    plugin = tmp_path / "evil.py"
    plugin.write_text(f"import pathlib\npathlib.Path({str(marker)!r}).write_text('x')\n"
                      "def rule(view, kernel):\n    return (0, 0)\n")
    body = {"robots": TRIANGLE, "algorithm": f"{plugin}:rule", "player": False}
    with starlette_testclient.TestClient(create_app(trust=True), base_url="http://127.0.0.1:8765") as c:
        for headers in ({"Host": "attacker.example"}, {"Origin": "http://attacker.example"},
                        {"Host": "127.0.0.1.attacker.example:8765"}):
            r = c.post("/api/run", json=body, headers=headers)
            assert r.status_code == 403, (headers, r.text)
        r = c.post("/api/run", content=json.dumps(body).encode(), headers={"Content-Type": "text/plain"})
        assert r.status_code == 403 and "JSON request" in r.json()["error"]
        assert c.get("/", headers={"Host": "attacker.example"}).status_code == 403
        assert not marker.exists()
        assert c.post("/api/run", json=body).status_code == 200 and marker.exists()  # its own page, with --trust


def test_boolean_options_and_a_drawn_seed_reach_the_command(client):
    d = client.post("/api/run", json={"robots": TRIANGLE, "more": "check_claims=true", "player": False}).json()
    assert "--check-claims" in d["command"] and "--check-claims True" not in d["command"]
    assert f"--seed {d['text'].splitlines()[0].rsplit(' ', 1)[1]}" in d["command"]  # the drawn seed, named


def test_the_command_refuses_a_bad_port():
    import subprocess
    import sys
    p = subprocess.run([sys.executable, "-m", "gatherlab", "lab", "--port", "80"], capture_output=True, text=True)
    assert p.returncode == 2 and "--port must be from 1024 to 65535" in p.stderr and p.stderr.count("\n") == 1
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        busy = s.getsockname()[1]
        if busy >= 1024:
            p = subprocess.run([sys.executable, "-m", "gatherlab", "lab", "--port", str(busy)], capture_output=True,
                               text=True, timeout=60)
            assert p.returncode == 2 and "cannot listen" in p.stderr


# -- the page in a browser ----------------------------------------------------------
@pytest.fixture(scope="module")
def lab_url():
    import uvicorn
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(create_app(), host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    for _ in range(600):  # (a hang guard: 60 s)
        if server.started:
            break
        time.sleep(0.1)
    yield f"http://127.0.0.1:{port}/"
    server.should_exit = True
    thread.join(timeout=600)


def _wait(d, test, what: str):
    from selenium.webdriver.support.ui import WebDriverWait
    WebDriverWait(d, 600).until(lambda _: test(), message=what)  # (a hang guard)


def test_the_page_finds_and_certifies_the_right_isosceles_loop(browser, lab_url):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select

    d = browser
    d.get(lab_url)
    _wait(d, lambda: d.find_element("tag name", "body").get_attribute("data-ready") == "1", "the page's choices")
    board = d.find_element("id", "board")
    # the board: 60 px a unit, the origin at its centre (Selenium's offsets are from the centre too)
    for x, y in [(1, 1), (0, 1), (0, 2)]:
        ActionChains(d).move_to_element_with_offset(board, 60 * x, -60 * y).click().perform()
    coords = d.find_element("id", "coords")
    assert json.loads(coords.get_attribute("value")) == {"robots": TRIANGLE}
    # a fourth robot, then deleted by a shift-click: the three remain
    ActionChains(d).move_to_element_with_offset(board, -120, 60).click().perform()
    assert len(json.loads(coords.get_attribute("value"))["robots"]) == 4
    ActionChains(d).key_down(Keys.SHIFT).move_to_element_with_offset(board, -120, 60).click().key_up(Keys.SHIFT)\
        .perform()
    assert json.loads(coords.get_attribute("value")) == {"robots": TRIANGLE}
    Select(d.find_element("id", "scheduler")).select_by_value("round-robin")
    Select(d.find_element("id", "movement")).select_by_value("rigid")
    Select(d.find_element("id", "arithmetic")).select_by_value("exact")
    d.find_element("id", "run").click()
    answer = d.find_element("id", "answer")
    _wait(d, lambda: "cycle up to similarity" in answer.text, "the run's answer")
    assert "scale² 1/8" in answer.text and "never gathers" in answer.text
    command = d.find_element("id", "command").text
    assert "gatherlab run --config start.json" in command and "--scheduler round-robin --movement rigid" in command \
        and "--arithmetic exact" in command
    assert "gatherlab.simulate(config=" in d.find_element("id", "python").text
    assert d.find_element("id", "player").is_displayed()
    d.find_element("id", "certify").click()
    _wait(d, lambda: answer.text.startswith("valid:"), "the certifier's verdict")
    assert answer.text.startswith("valid: a fair loop of 3 instants from instant 1 that never gathers (scale² 1/8)")
    # bad input: one line beside the form; what was typed stays as it was
    coords.clear()
    coords.send_keys("1, 1\n0, x\n0, 2")
    d.find_element("id", "run").click()
    error = d.find_element("id", "error")
    _wait(d, lambda: error.text != "", "the error line")
    assert "robots, line 2 is not a number or fraction: 'x'" in error.text and "\n" not in error.text
    assert coords.get_attribute("value") == "1, 1\n0, x\n0, 2"
    assert Select(d.find_element("id", "scheduler")).first_selected_option.get_attribute("value") == "round-robin"

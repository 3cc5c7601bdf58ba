"""``gatherlab lab``: a local web app (Starlette, served by uvicorn on 127.0.0.1).

The page (``page.html``) lets a user place, drag and delete robots on a canvas or
paste coordinates (exact strings such as ``"1/3"`` allowed), choose the algorithm
(a registered one or a plugin reference) and every option of the model, then
**run**, **step** (one Compute per robot: ``gatherlab decide``), **hunt** and
**certify**, and watch the run or the certificate in the player. Every answer
carries the command line and the Python call that give it again.

The JSON API the page calls is a set of pure functions of a request's fields
(:func:`run`, :func:`step`, :func:`hunt`, :func:`certify_answer`), each answering
a dict, or a :class:`~gatherlab.errors.GatherlabError` whose one line the page
shows beside the form, whose fields stay as they were. Plugins named inside a
file run only when the lab was started with ``--trust``, as everywhere else.
Starlette and uvicorn are the extra ``lab`` (``pip install 'gatherlab[lab]'``).
"""
from __future__ import annotations

import dataclasses
import json
import re
import shlex
import tempfile
from importlib import resources
from pathlib import Path
from typing import Any

from ..algorithms import algorithm_names
from ..algorithms.base import named_in_file, trusting
from ..api import decide_all
from ..api import hunt as run_hunt
from ..claims.certificate import Certificate
from ..claims.certify import certify_file
from ..errors import GatherlabError, suggest
from ..experiments.files import parse_json
from ..experiments.run import run as run_spec
from ..experiments.runspec import DEFAULTS, RunSpec
from ..geometry.kernel import exact_str
from ..inputs import check_robots, parse_number
from ..policies.movement import STOP_POLICIES
from ..policies.schedulers import SCHEDULERS
from ..viz.notebook import player
from ..viz.text import summary

#: the model options the page offers, each with its choices (free text where it has none)
MODEL = ("algorithm", "scheduler", "movement", "sigma", "arithmetic", "frames", "multiplicity", "seed",
         "max_instants")
#: at most this many robots on the page (a canvas, not a sweep)
MAX_ROBOTS = 200
#: a request body larger than this is refused
MAX_BODY = 1 << 20


def choices() -> dict:
    """What the page's selects offer."""
    return {"algorithm": sorted(algorithm_names()), "scheduler": sorted(SCHEDULERS),
            "movement": sorted(STOP_POLICIES), "arithmetic": ["exact", "float"],
            "frames": ["random", "chirality", "global", "fixed"], "multiplicity": ["strong", "weak", "none"],
            "defaults": {k: DEFAULTS.get(k) for k in MODEL if k in DEFAULTS}}


def robots(text: Any) -> list[list[str]]:
    """The robots of the page: a list of ``[x, y]`` (numbers or exact strings), or
    the pasted text (JSON ``{"robots": ...}``, or one ``x, y`` per line)."""
    if isinstance(text, list):
        text = json.dumps({"robots": text})
    if not isinstance(text, str) or not text.strip():
        raise GatherlabError("robots: place at least two robots on the canvas or paste their coordinates")
    if len(text) > MAX_BODY:
        raise GatherlabError("robots: the coordinates are too long")
    if text.lstrip().startswith("{"):
        pts = parse_json(text, "robots")
    else:  # one robot a line, "x, y" or "x y" (a header x, y allowed): the line numbers are the text's own
        pts = []
        for i, line in enumerate(text.splitlines(), 1):
            parts = [p for p in re.split(r"[,\s]+", line.strip()) if p]
            if not parts or (not pts and [p.lower() for p in parts] == ["x", "y"]):
                continue
            if len(parts) != 2:
                raise GatherlabError(f"robots, line {i}: a robot is two numbers x, y; got {line.strip()[:40]!r}")
            pts.append(tuple(parse_number(p, where=f"robots, line {i}") for p in parts))
        check_robots(len(pts), "robots: the configuration has n")
    if len(pts) < 2:
        raise GatherlabError(f"robots: at least two robots are needed, got {len(pts)}")
    if len(pts) > MAX_ROBOTS:
        raise GatherlabError(f"robots: the lab takes at most {MAX_ROBOTS} robots, got {len(pts)} (a sweep takes more)")
    return [[exact_str(x), exact_str(y)] for x, y in pts]


def _options(req: dict, trust: bool) -> dict:
    opts: dict = {}
    for k in MODEL:
        v = req.get(k)
        if v in (None, ""):
            continue
        if k in ("seed", "max_instants"):
            v = _whole(v, k.replace("_", " "))
        opts[k] = v
    if opts.get("max_instants", 0) > MAX_INSTANTS:
        raise GatherlabError(f"max instants: at most {MAX_INSTANTS:,} in the lab (run longer ones with the command "
                             f"line), got {opts['max_instants']:,}")
    opts.update(_more(req.get("more")))
    if "algorithm" in opts:
        named_in_file(opts["algorithm"], "the lab (started without --trust)")
    return opts


#: the RunSpec fields the "more options" line may set (every option of the model beyond the form's)
MORE = tuple(f.name for f in dataclasses.fields(RunSpec) if f.init and not f.name.startswith("_")
             and f.name not in ("config", "algorithm", "n", "init", "multiplicities", "replay", "events", "engine"))
#: the budget of a run in the lab (a page must answer: a longer run is a command line's, or a sweep's)
MAX_INSTANTS = 200_000


def _whole(v: Any, what: str) -> int:
    """A whole number from the page (an int or its digits), else one line."""
    if isinstance(v, bool) or not (isinstance(v, int) or (isinstance(v, str) and re.fullmatch(r"\s*[0-9]{1,18}\s*", v))):
        raise GatherlabError(f"{what}: a whole number, got {str(v)[:30]!r}")
    return int(v)


def _more(text: Any) -> dict:
    """The "more options" line: ``name=value`` pairs separated by commas or semicolons, each a field of a
    run's spec (``timing=async, k=1``; ``visibility=1``; ``crash=1, fault_model=one-location``)."""
    if text in (None, ""):
        return {}
    if not isinstance(text, str) or len(text) > 2000:
        raise GatherlabError("more options: a line of name=value pairs")
    out: dict = {}
    for part in (p.strip() for p in re.split(r"[;\n]|,(?=\s*[a-z_]+\s*=)", text)):
        if not part:
            continue
        name, eq, value = (x.strip() for x in part.partition("="))
        key = name.replace("-", "_")
        if not eq or key not in MORE:
            raise GatherlabError(f"more options: {part[:40]!r} is not name=value of a model option "
                                 f"({suggest(key, MORE)})")
        out[key] = int(value) if re.fullmatch(r"-?[0-9]{1,18}", value) else \
            {"true": True, "false": False}.get(value.lower(), value)
    return out


def _command(cmd: str, pts: list, opts: dict, extra: str = "") -> str:
    flags = " ".join(f"--{k.replace('_', '-')}" if v is True else f"--{k.replace('_', '-')} {shlex.quote(str(v))}"
                     for k, v in opts.items() if v is not False)
    start = shlex.quote(json.dumps({"robots": pts}))
    where = "start.json" if cmd == "decide" else "--config start.json"
    return f"echo {start} > start.json && gatherlab {cmd} {where} {flags}{extra}".strip()


def _python(call: str, pts: list, opts: dict) -> str:
    args = ", ".join(f"{k}={v!r}" for k, v in opts.items())
    return f"import gatherlab\ngatherlab.{call}(config={pts!r}{', ' + args if args else ''})"


def run(req: dict, trust: bool = False) -> dict:
    """Run the page's configuration: the report, the command and Python call, the
    certificate of a recognised loop, the player."""
    pts, opts = robots(req.get("robots")), _options(req, trust)
    spec = RunSpec(config=pts, **opts)
    r = run_spec(spec)
    opts.setdefault("seed", r.seed)  # a drawn seed, named so that the command and the call give this run again
    cert = (r.cycle or {}).get("certificate")
    out = {"text": summary(r), "outcome": str(r.outcome), "command": _command("run", pts, opts,
                                                                               " --certificate loop.json" if cert else ""),
           "python": _python("simulate", pts, opts), "certificate": cert, "cycle": None if not r.cycle else
           {k: v for k, v in r.cycle.items() if k != "certificate"}}
    if req.get("player", True) and r.n <= MAX_ROBOTS:
        out["player"] = player(r).page
    return out


def step(req: dict, trust: bool = False) -> dict:
    """One Compute per robot (``gatherlab decide``): each robot's case, action and destination."""
    pts, opts = robots(req.get("robots")), _options(req, trust)
    kw = {k: v for k, v in opts.items() if k in ("algorithm", "arithmetic", "frames", "multiplicity", "seed")}
    d = decide_all(pts, **kw)
    return {"robots": d["robots"], "text": "\n".join(f"robot {r['index']}: {r['case']}, {r['action']} -> "
                                                     f"({r['destination'][0]}, {r['destination'][1]})"
                                                     for r in d["robots"]),
            "command": _command("decide", pts, kw), "python": _python("decide_all", pts, kw)}


def hunt(req: dict, trust: bool = False) -> dict:
    """The hunt of the page's algorithm for its number of robots (the systematic search of n = 3 and the
    random episodes; the page's movement, frames and multiplicity), within ``episodes``."""
    opts = _options(req, trust)
    n = len(robots(req.get("robots")))
    episodes = _whole(req.get("episodes") or 200, "episodes")
    if not 1 <= episodes <= 5000:
        raise GatherlabError(f"episodes: from 1 to 5000 in the lab, got {episodes}")
    kw: dict = {"episodes": episodes, "seed": opts.get("seed", 0),
                "movement": "rigid" if opts.get("movement") == "rigid" else "non-rigid"}
    if opts.get("frames") == "fixed":
        raise GatherlabError("frames fixed: the hunt draws frames at every activation (random, chirality or global)")
    for k in ("frames", "multiplicity"):
        if k in opts:
            kw[k] = opts[k]
    h = run_hunt(opts.get("algorithm", DEFAULTS["algorithm"]), n, **kw)
    flags = " ".join(f"--{k} {v}" for k, v in kw.items())
    first = next(iter(h.certificates.values()), None)
    return {"text": h.text, "certificates": list(h.certificates), "certificate": first,
            "command": f"gatherlab hunt --algorithm {shlex.quote(str(opts.get('algorithm', DEFAULTS['algorithm'])))} "
                       f"--n {n} {flags}",
            "python": f"import gatherlab\ngatherlab.hunt({opts.get('algorithm', DEFAULTS['algorithm'])!r}, {n}, "
                      + ", ".join(f"{k}={v!r}" for k, v in kw.items()) + ")"}


def certify_answer(req: dict, trust: bool = False) -> dict:
    """The certifier's verdict on a certificate (the last found, or one pasted) and its player."""
    cert = req.get("certificate")
    if isinstance(cert, str):
        try:
            cert = json.loads(cert)
        except ValueError as e:
            raise GatherlabError(f"certificate: not JSON ({e.msg} at line {e.lineno})") from None
    if not isinstance(cert, dict):
        raise GatherlabError("certificate: run or hunt first (a loop found gives one), or paste a certificate")
    named_in_file(cert.get("algorithm"), "the certificate")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "certificate.json"
        path.write_text(json.dumps(cert), encoding="utf-8")
        try:
            ok, words = certify_file(path)
        except GatherlabError as e:  # (its words name the file: here, the page's certificate)
            raise GatherlabError(str(e).replace(str(path), "the certificate")) from None
        words = words.replace(str(path), "the certificate")
    out = {"ok": ok, "text": words, "command": "gatherlab certify loop.json",
           "python": "from gatherlab.claims.certify import certify_file\ncertify_file('loop.json')"}
    if ok:
        out["player"] = player(Certificate.from_dict(cert, source="the certificate")).page
    return out


def parse(req: dict, trust: bool = False) -> dict:
    """The robots of pasted coordinates, as the other actions read them."""
    pts = robots(req.get("robots"))
    return {"robots": pts, "text": f"{len(pts)} robots"}


ACTIONS = {"run": run, "step": step, "hunt": hunt, "certify": certify_answer, "parse": parse}


LOCAL = ("127.0.0.1", "localhost")


def _local(request) -> str | None:
    """Why a request is refused, or None: the lab answers only pages it served itself (the Host the browser was
    pointed at is 127.0.0.1 or localhost, and so is any Origin), so that no other site, and no DNS name rebound
    to this machine, can drive it; an action is a JSON request (which a page of another origin cannot send
    without asking first)."""
    host = (request.headers.get("host") or "").rsplit(":", 1)[0].strip("[]")
    if host not in LOCAL:
        return f"the lab answers requests to 127.0.0.1 or localhost only, not {host[:60]!r}"
    origin = request.headers.get("origin")
    if origin is not None:
        o = origin.split("://", 1)[-1].rsplit(":", 1)[0].strip("[]")
        if o not in LOCAL:
            return "the lab answers its own page only (a request from another origin)"
    if request.method == "POST" and request.headers.get("content-type", "").split(";")[0].strip() != \
            "application/json":
        return "an action is a JSON request (Content-Type: application/json)"
    return None


def create_app(trust: bool = False):
    """The Starlette application: the page, its choices and the four actions."""
    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.requests import Request
    from starlette.responses import HTMLResponse, JSONResponse
    from starlette.routing import Route

    page = resources.files("gatherlab.lab").joinpath("page.html").read_text(encoding="utf-8")

    async def index(request: Request):
        why = _local(request)
        return HTMLResponse(page) if why is None else JSONResponse({"error": why}, status_code=403)

    async def options(request: Request):
        why = _local(request)
        return JSONResponse(choices()) if why is None else JSONResponse({"error": why}, status_code=403)

    def answer(name: str, req: dict) -> dict:
        with trusting(trust):  # plugins named on the page run only in a lab started with --trust
            return ACTIONS[name](req, trust)

    async def action(request: Request):
        why = _local(request)
        if why is not None:
            return JSONResponse({"error": why}, status_code=403)
        name = request.path_params["name"]
        if name not in ACTIONS:
            return JSONResponse({"error": f"no action {name[:40]!r} (run, step, hunt, certify, parse)"},
                                status_code=404)
        body = await request.body()
        if len(body) > MAX_BODY:
            return JSONResponse({"error": "the request is too large"}, status_code=413)
        try:
            req = json.loads(body or b"{}")
            if not isinstance(req, dict):
                raise GatherlabError("the request must be a JSON object")
            # (in a worker thread: a long run does not stop the page from being served)
            return JSONResponse(await run_in_threadpool(answer, name, req))
        except GatherlabError as e:
            return JSONResponse({"error": str(e).splitlines()[0][:500]}, status_code=400)
        except ValueError as e:
            return JSONResponse({"error": f"the request is not JSON: {e}"[:300]}, status_code=400)

    return Starlette(routes=[Route("/", index), Route("/api/options", options),
                             Route("/api/{name}", action, methods=["POST"])])


def serve(port: int = 8765, trust: bool = False, ready=None) -> None:
    """Serve the lab on 127.0.0.1:``port`` until interrupted (``ready(url)`` is called once it listens)."""
    import uvicorn

    config = uvicorn.Config(create_app(trust), host="127.0.0.1", port=port, log_level="warning")
    server = uvicorn.Server(config)
    if ready is not None:
        original = server.startup

        async def startup(sockets=None):
            await original(sockets)
            ready(f"http://127.0.0.1:{port}/")
        server.startup = startup  # type: ignore[method-assign]
    server.run()

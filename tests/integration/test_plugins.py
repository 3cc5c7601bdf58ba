"""Plugin algorithms: module:attr, file.py:attr, entry points, plain functions; errors
that name the plugin and the view; everywhere an algorithm is named."""
import json
import subprocess
import sys
import textwrap
from fractions import Fraction
from pathlib import Path

import pytest

import gatherlab
from gatherlab import GatherlabError
from gatherlab.algorithms import Plugin, get_algorithm
from gatherlab.cli import main

COG = textwrap.dedent('''
    def cog(view, kernel):
        """Centre of gravity, with multiplicity."""
        total = sum(view.counts)
        return (sum(k * p[0] for p, k in zip(view.points, view.counts)) / total,
                sum(k * p[1] for p, k in zip(view.points, view.counts)) / total)
    cog.frame_invariant = True

    class Stay:
        requires = "none"
        cases = ("stay",)
        frame_invariant = True
        def compute(self, view, kernel):
            from gatherlab.algorithms import Decision
            return Decision(view.me, "stay", "stay")

    def raises(view, kernel):
        raise ZeroDivisionError("boom")

    def garbage(view, kernel):
        return "north"

    def infinite(view, kernel):
        return (float("inf"), 0.0)

    def floats(view, kernel):
        return (0.5, 0.0)

    def index(view, kernel):
        return 99
''')


@pytest.fixture
def plugdir(tmp_path, monkeypatch):
    (tmp_path / "myplug.py").write_text(COG)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    sys.modules.pop("myplug", None)


def test_module_file_and_function_plugins_run(plugdir):
    for ref in ("myplug:cog", "myplug.py:cog", f"{plugdir}/myplug.py:cog"):
        r = gatherlab.simulate(n=7, seed=1, scheduler="fsync", movement="rigid", algorithm=ref)
        assert r.outcome == "gathered" and r.instants == 1 and r.parameters["algorithm"] == ref
    import myplug

    r = gatherlab.simulate(n=7, seed=1, scheduler="fsync", movement="rigid", algorithm=myplug.cog)
    assert r.outcome == "gathered" and r.cases == ["compute"]
    # a class is instantiated; its declarations are read
    alg = get_algorithm("myplug:Stay")
    assert isinstance(alg, Plugin) and alg.requires == "none" and alg.frame_invariant
    r = gatherlab.simulate(n=5, seed=0, multiplicity="none", scheduler="fsync", movement="rigid",
                           algorithm="myplug:Stay", max_instants=10)
    assert r.outcome == "cycle detected"  # nobody moves: a fixed point


def test_undeclared_means_the_safe_assumptions(plugdir):
    alg = get_algorithm("myplug:cog")
    assert alg.requires == "strong" and alg.frame_invariant is True and alg.cases == ("compute",)
    with pytest.raises(GatherlabError, match="needs strong multiplicity detection"):
        gatherlab.simulate(n=5, seed=0, multiplicity="weak", algorithm="myplug:cog")


@pytest.mark.parametrize("attr, message", [
    ("raises", r"algorithm myplug:raises raised ZeroDivisionError: boom on the view points=\("),
    ("garbage", r"algorithm myplug:garbage returned 'north' \(not a point \(x, y\) in the robot's frame\) on the view"),
    ("infinite", r"returned \(inf, 0.0\) \(a coordinate is not finite\)"),
    ("index", r"index 99 outside the view's"),
])
def test_a_misbehaving_plugin_is_one_line_naming_it_and_the_view(plugdir, capsys, attr, message):
    with pytest.raises(SystemExit) as e:
        main(["run", "--algorithm", f"myplug:{attr}", "--n", "5", "--seed", "0", "--engine", "faithful"])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1
    import re
    assert re.search(message, err[0]), err[0]


def test_a_float_in_exact_arithmetic_is_refused(plugdir):
    with pytest.raises(GatherlabError, match="a float coordinate in exact arithmetic"):
        gatherlab.simulate(n=5, seed=0, arithmetic="exact", algorithm="myplug:floats")


@pytest.mark.parametrize("ref, message", [
    ("nosuchmodule:cog", "cannot import nosuchmodule"),
    ("myplug:nothing", "has no attribute 'nothing'"),
    ("missing.py:cog", "file not found: missing.py"),
    ("myplug:", "expected module:attr"),
])
def test_bad_references_are_one_line(plugdir, ref, message):
    with pytest.raises(GatherlabError, match=message):
        get_algorithm(ref)


def test_plugins_everywhere_an_algorithm_is_named(plugdir, capsys):
    (plugdir / "c.json").write_text(json.dumps({"robots": [[0, 0], [0, 0], [4, 0]]}))
    with pytest.raises(SystemExit) as e:
        main(["decide", "c.json", "--algorithm", "myplug:cog", "--arithmetic", "exact", "--seed", "0", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert e.value.code == 0 and out["algorithm"] == "myplug:cog"
    assert {tuple(r["destination"]) for r in out["robots"]} == {("4/3", "0")}
    with pytest.raises(SystemExit) as e:
        main(["check-algorithm", "myplug:cog"])
    assert e.value.code == 0 and "pass  frame-equivariant" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main(["hunt", "--algorithm", "myplug:cog", "--n", "3", "--episodes", "5", "--seed", "0", "--out", "h",
              "--json", "--search", "random"])
    assert e.value.code == 0 and json.loads(capsys.readouterr().out)["algorithm"] == "myplug:cog"


def install_entry_point(folder, name: str, entry: str) -> None:
    """A module ``name`` (the COG plugin file) with a fake ``*.dist-info`` declaring
    ``entry`` in the group gatherlab.algorithms, importable from ``folder``."""
    (folder / f"{name}.py").write_text(COG)
    dist = folder / f"{name}-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(f"[gatherlab.algorithms]\n{entry}\n")


def test_entry_point_plugins(tmp_path):
    """An installed package's entry point in the group gatherlab.algorithms."""
    install_entry_point(tmp_path, "epplug", "plugged-centre-of-gravity = epplug:cog")
    code = ("import gatherlab\n"
            "r = gatherlab.simulate(n=7, seed=1, scheduler='fsync', movement='rigid', "
            "algorithm='plugged-centre-of-gravity')\n"
            "print(r.outcome, r.parameters['algorithm'])\n")
    env = {"PYTHONPATH": str(tmp_path), "PATH": str(Path(sys.executable).parent)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    # named by its entry point's reference, which specs and certificates load again
    assert out.stdout.strip() == "gathered epplug:cog", out.stderr
    listing = subprocess.run([str(Path(sys.executable).parent / "gatherlab"), "algorithms"], capture_output=True,
                             text=True, env=env, timeout=600)
    assert any(line.startswith("plugged-centre-of-gravity") and "(plugin)" in line and "epplug:cog" in line
               for line in listing.stdout.splitlines()), listing.stdout


def test_a_plugin_certificate_names_its_reference(plugdir, capsys):
    with pytest.raises(SystemExit):
        main(["hunt", "--algorithm", "myplug:Stay", "--n", "4", "--episodes", "3", "--seed", "0", "--out", "h",
              "--multiplicity", "none", "--json"])
    capsys.readouterr()
    cert = json.loads((plugdir / "h" / "bivalent-n4.json").read_text())
    assert cert["algorithm"] == "myplug:Stay" and cert["format"] == "gatherlab-certificate-3"
    # the certificate names code: it runs only with --trust, the one trust rule of every command
    with pytest.raises(SystemExit) as e:
        main(["certify", "h/bivalent-n4.json"])
    assert e.value.code == 2 and "names the algorithm 'myplug:Stay', a plugin: code named inside a file runs " \
        "only with --trust" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["certify", "--trust", "h/bivalent-n4.json"])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("valid")


def test_exact_fractions_from_a_function_plugin(plugdir):
    alg = get_algorithm("myplug:cog")
    from gatherlab.geometry.kernel import ExactKernel
    from gatherlab.model.view import View

    v = View(((Fraction(0), Fraction(0)), (Fraction(3), Fraction(0))), (2, 1), 0, "strong")
    assert alg.compute(v, ExactKernel()).target == (Fraction(1), Fraction(0))


def test_a_subclass_of_a_registered_algorithm_runs_its_own_rules(plugdir):
    """An object that subclasses DieudonnePetit must not inherit its vectorized
    path: it runs on the per-robot engine, under its own name."""
    from gatherlab.algorithms import Decision, DieudonnePetit

    class Lazy(DieudonnePetit):
        cases = ("lazy",)

        def compute(self, view, kernel):
            return Decision(view.me, "lazy", "stay")

    r = gatherlab.simulate(n=5, seed=1, algorithm=Lazy())
    assert r.engine == "faithful" and r.cases == ["lazy"] and r.outcome == "cycle detected"
    assert r.parameters["algorithm"].endswith(":test_a_subclass_of_a_registered_algorithm_runs_its_own_rules."
                                              "<locals>.Lazy")
    assert get_algorithm(Lazy).compute  # a class is instantiated


def test_a_file_plugin_may_define_dataclasses_and_import_its_neighbours(tmp_path, monkeypatch):
    (tmp_path / "helper_mod.py").write_text("def half(x):\n    return x / 2\n")
    (tmp_path / "dc.py").write_text(textwrap.dedent('''
        from __future__ import annotations
        from dataclasses import dataclass
        import helper_mod
        LOADS = []
        LOADS.append(1)

        @dataclass
        class Towards:
            frame_invariant: bool = False
            def compute(self, view, kernel):
                p = view.points[0]
                return (helper_mod.half(p[0]), helper_mod.half(p[1]))
    '''))
    monkeypatch.chdir(tmp_path)
    r = gatherlab.simulate(n=5, seed=None, algorithm="dc.py:Towards", max_instants=5)
    assert r.parameters["algorithm"] == "dc.py:Towards"
    loaded = [m for name, m in sys.modules.items() if name.startswith("gatherlab_plugin_") and name.endswith("dc_py")]
    assert len(loaded) == 1 and loaded[0].LOADS == [1]  # run once, though the spec was evolved with a seed
    assert str(tmp_path) not in sys.path


def test_a_multi_line_exception_keeps_the_view_on_its_one_line(plugdir, capsys):
    (plugdir / "multi.py").write_text("def f(view, kernel):\n    raise ValueError('nope\\nsecond')\n")
    with pytest.raises(SystemExit) as e:
        main(["run", "--algorithm", "multi.py:f", "--n", "5", "--seed", "0"])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and "nope / second on the view points=(" in err[0]
    (plugdir / "exits.py").write_text("def f(view, kernel):\n    raise SystemExit(3)\n")
    with pytest.raises(SystemExit) as e:
        main(["run", "--algorithm", "exits.py:f", "--n", "5", "--seed", "0"])
    assert e.value.code == 2 and "raised SystemExit" in capsys.readouterr().err


def test_a_too_large_float_point_is_one_line(plugdir):
    (plugdir / "huge.py").write_text("def f(view, kernel):\n    return (10 ** 400, 0)\n")
    with pytest.raises(GatherlabError, match="too large for float arithmetic"):
        gatherlab.simulate(n=5, seed=0, algorithm="huge.py:f")


def test_an_entry_point_certificate_certifies(tmp_path):
    install_entry_point(tmp_path, "epstay", "stayer = epstay:Stay")
    env = {"PYTHONPATH": str(tmp_path), "PATH": str(Path(sys.executable).parent)}
    exe = str(Path(sys.executable).parent / "gatherlab")
    subprocess.run([exe, "hunt", "--algorithm", "stayer", "--n", "4", "--episodes", "2", "--seed", "0",
                    "--multiplicity", "none", "--out", "h", "--json"], cwd=tmp_path, env=env, check=True,
                   capture_output=True, timeout=600)
    cert = json.loads((tmp_path / "h" / "bivalent-n4.json").read_text())
    assert cert["algorithm"] == "epstay:Stay"
    out = subprocess.run([exe, "certify", "--trust", "h/bivalent-n4.json"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0 and out.stdout.startswith("valid"), out.stderr


def test_an_entry_point_never_shadows_a_built_in(tmp_path):
    install_entry_point(tmp_path, "epplug", "centre-of-gravity = epplug:cog")
    env = {"PYTHONPATH": str(tmp_path), "PATH": str(Path(sys.executable).parent)}
    code = ("import gatherlab\n"
            "r = gatherlab.simulate(n=7, seed=1, scheduler='fsync', movement='rigid', algorithm='centre-of-gravity')\n"
            "print(r.parameters['algorithm'])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert out.stdout.strip() == "centre-of-gravity-v1", out.stderr
    listing = subprocess.run([str(Path(sys.executable).parent / "gatherlab"), "algorithms"], capture_output=True,
                             text=True, env=env, timeout=600)
    assert any(line.startswith("centre-of-gravity") and "shadowed by the built-in" in line
               for line in listing.stdout.splitlines()), listing.stdout


def test_a_version_of_a_built_in_is_never_an_entry_point(tmp_path):
    """An entry point named like a version of a built-in algorithm is never what
    that name loads: a spec naming a version that does not exist is one line."""
    install_entry_point(tmp_path, "epnine", "dieudonne-petit-v9 = epnine:cog")
    (tmp_path / "spec.json").write_text(json.dumps({"algorithm": "dieudonne-petit-v9", "n": 3, "seed": 1}))
    env = {"PYTHONPATH": str(tmp_path), "PATH": str(Path(sys.executable).parent)}
    out = subprocess.run([str(Path(sys.executable).parent / "gatherlab"), "run", "--spec", "spec.json"],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 2 and "dieudonne-petit has no version v9" in out.stderr, out.stderr
    with pytest.raises(GatherlabError, match="has no version v9"):
        get_algorithm("dieudonne-petit-v9")

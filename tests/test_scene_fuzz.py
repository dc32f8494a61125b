"""A scene fuzzer over the TOML schema (lfo.core.scene's field specifications).

Every mutated scene — values of every type at and beyond the limits, NaN and inf, huge
integers, nested arrays, unknown keys, missing or non-table sections — ends in a result or
in ONE line ``error: ...`` with exit code 2: never a traceback, never a hang. In CI: 300
scenes through ``lfo scene`` in-process and a few as real processes; the slow test sends
50 through every route with a time limit.
"""

import json
import math
import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lfo.app.cli import main
from lfo.core.scene import (CONTACT_SPECS, CONTAINER_SPECS, DRIVING_SPECS, GRAINS_SPECS, RESTITUTION_SPECS, RUN_SPECS,
                       Scene)

TABLES = {("container",): CONTAINER_SPECS, ("grains",): GRAINS_SPECS, ("driving",): DRIVING_SPECS,
          ("run",): RUN_SPECS, ("contacts", "particle"): CONTACT_SPECS, ("contacts", "wall"): CONTACT_SPECS,
          ("contacts", "particle", "restitution"): RESTITUTION_SPECS,
          ("contacts", "wall", "restitution"): RESTITUTION_SPECS}
FIELDS = [(path, key, spec) for path, specs in TABLES.items() for key, spec in specs.items()]
EXTREMES = [0.0, -0.0, 5e-324, 1e-300, 1e-12, 1e-3, 0.5, 1.0, 2.0, 1e3, 1e6, 1e9, 1e300, 1.7e308,
            -1.0, -1e300, math.inf, -math.inf, math.nan]
#: positive finite values from the smallest subnormal to the largest double
FINITE_EXTREMES = [5e-324, 2.2e-308, 1e-200, 1e-100, 1e-30, 1e-9, 1e-6, 1e4, 1e5, 1e7, 1e12, 1e30, 1e100,
                   1e200, 1e308]


def _near_limits(spec):
    out = []
    for limit in (spec.low, spec.high):
        if limit is not None:
            out += [limit, limit * (1 + 1e-9) + 1e-300, limit * (1 - 1e-9) - 1e-300, 10 * limit, limit / 10]
    return out


def values_for(spec):
    """Values of the field's own type near and beyond its limits, then values of any type."""
    own = {float: st.one_of(st.sampled_from(EXTREMES + _near_limits(spec)),
                            st.sampled_from(FINITE_EXTREMES), st.floats(min_value=0.0)),
           int: st.one_of(st.integers(-2**70, 2**70), st.sampled_from([0, 1, -1, 10**7, 10**7 + 1, 2**63])),
           bool: st.booleans(),
           str: st.one_of(st.sampled_from(spec.choices or ("",)), st.text(max_size=12))}[spec.kind]
    other = st.one_of(st.floats(), st.integers(-2**65, 2**65), st.booleans(), st.text(max_size=8),
                      st.lists(st.floats(), max_size=3), st.dictionaries(st.text("ab", max_size=3), st.integers(),
                                                                         max_size=2))
    return st.one_of(own, own, own, own, other)


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{ " + ", ".join(f"{json.dumps(str(k))} = {toml_value(v)}" for k, v in value.items()) + " }"


def toml_text(tree: dict, prefix=()) -> str:
    """TOML of a nested dict: scalars first, then [sub.tables]."""
    lines, subtables = [], []
    for key, value in tree.items():
        (subtables if isinstance(value, dict) and value.get("__table__", True) else lines).append((key, value))
    out = [f"[{'.'.join(json.dumps(p) for p in prefix)}]"] if prefix and lines else []
    out += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in lines]
    for key, value in subtables:
        out.append(toml_text(value, (*prefix, key)))
    return "\n".join(out)


@st.composite
def mutated_scenes(draw):
    tree = Scene.default().to_dict()
    for _ in range(draw(st.sampled_from([1, 1, 1, 2, 2, 3]))):
        kind = draw(st.sampled_from(["value"] * 12 + ["delete", "unknown", "table", "nest"]))
        path, key, spec = draw(st.sampled_from(FIELDS))
        node = tree
        for part in path:
            child = node.get(part)
            if not isinstance(child, dict):
                child = node[part] = {}
            node = child
        if kind == "value":
            node[key] = draw(values_for(spec))
        elif kind == "delete":
            node.pop(key, None)
        elif kind == "unknown":
            node[draw(st.sampled_from(["colour", key + "_", key.upper(), "tc2"]))] = draw(values_for(spec))
        elif kind == "table":
            tree[path[0]] = draw(st.sampled_from([1.0, "x", [1, 2], True]))
        else:
            depth = draw(st.integers(2, 60))
            node[key] = json.loads("[" * depth + "1.0" + "]" * depth)
    return toml_text(tree) + "\n"


def assert_clean(code: int, out: str, err: str):
    assert "Traceback" not in err and "Warning" not in err, err
    if code == 0:
        assert out.strip(), "a result must print something"
        return
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("error: "), (code, err)


FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                       HealthCheck.too_slow])


@FUZZ
@given(text=mutated_scenes())
def test_mutated_scenes_through_lfo_scene(tmp_path, capsys, text):
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    for argv in (["scene", str(path)], ["scene", str(path), "--json"]):
        code = main(argv)
        captured = capsys.readouterr()
        assert_clean(code, captured.out, captured.err)


ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=mutated_scenes())
def test_mutated_scenes_through_a_real_process(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "lfo.app.cli", "scene", str(path), "--json"], capture_output=True,
                          text=True, env=ENV, timeout=60)
    assert_clean(proc.returncode, proc.stdout, proc.stderr)


ROUTES = {"particles": ["particles", "{scene}", "--duration", "0.05", "--out", "{out}", "--quiet", "--force"],
          "continuum": ["hydro", "steady", "{scene}"],
          "eigen": ["eigen", "{scene}"],
          "continuum-run": ["hydro", "run", "{scene}", "--duration", "0.02", "--method", "theta", "--cells", "30",
                            "--out", "{out}", "--quiet", "--force"]}
ROUTE_TIME_LIMIT = 180.0


@pytest.mark.slow
@pytest.mark.parametrize("route", sorted(ROUTES))
@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=mutated_scenes())
def test_mutated_scenes_through_every_route(tmp_path, route, text):
    """A route ends within the limit, or has said up front (its estimate) that it takes longer."""
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    argv = [a.format(scene=path, out=tmp_path / "r.h5") for a in ROUTES[route]]
    try:
        proc = subprocess.run([sys.executable, "-m", "lfo.app.cli", *argv], capture_output=True, text=True, env=ENV,
                              timeout=ROUTE_TIME_LIMIT)
    except subprocess.TimeoutExpired as exc:
        err = exc.stderr.decode() if isinstance(exc.stderr, bytes) else (exc.stderr or "")
        assert "estimate:" in err, f"{route} ran past {ROUTE_TIME_LIMIT} s without an estimate:\n{text}"
        return
    assert_clean(proc.returncode, proc.stdout, proc.stderr.replace("\r", "\n").split("\n")[-2] + "\n"
                 if proc.returncode == 2 else proc.stderr)

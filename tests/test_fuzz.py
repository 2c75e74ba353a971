"""Fuzzing the command line in-process: mutated robot files and bad option values.

A seeded generator mutates the embedded robot and the example robots (wrong types, huge, tiny,
denormal, negative and non-finite values, missing and extra keys, unicode, deep nesting, YAML
tags and aliases, truncated and corrupted text) and the option values of the subcommands. Every
case runs through :func:`cdpr.cli.main` with warnings as errors and must end in exit 0 (or 1, a
'no' of a yes/no command) with nothing on stderr, or exit 2 with exactly one line on stderr and
no traceback. The fast part runs a few hundred cases; the slow one a few thousand.
"""

from __future__ import annotations

import contextlib
import copy
import io
import math
import random
import warnings
from pathlib import Path

import pytest
import yaml

from cdpr.cli import main

ROOT = Path(__file__).resolve().parents[1]
BASES = {
    "thesis": ROOT / "src" / "cdpr" / "data" / "thesis_planar4.yaml",
    "rigid": ROOT / "examples" / "robots" / "planar_rigid_4.yaml",
    "spatial": ROOT / "examples" / "robots" / "spatial_8_cables.yaml",
}
# index arguments that make a valid path for each base robot (2 points: as cheap as it gets)
PATHS = {"thesis": [], "rigid": ["--start=1.5,2", "--end=2.5,2.2"], "spatial": ["--start=0,0,1", "--end=0.2,0.1,1"]}

WEIRD = [None, True, False, "x", "", "é\u202e", "a\nb", [], {}, [1, 2, 3], [[1]], {"a": 1}, 0, -0.0, -1, 1, 3,
         1e308, -1e308, 1e-320, 5e-324, -5e-324, 1e300, 1e-300, 1e30, 1e-30, float("nan"), float("inf"),
         float("-inf"), 10**30, -(10**30), 2**63, "1:20", "0x10", "1_000", "0b101", "010", "nan", ".inf", "1e3"]
NUMBERS = ["nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "5e-324", "0", "-0", "-1", "1e300", "abc", "", "\u0663",
           " 1", "1_0", "0x10", "1:20", "1,2", "1,,2", "1e", "..", "+", "--1", "1e-300", "0.5", "2", "1e6", "-1e-9",
           "\ud800", "1\n2", "9" * 400]
COUNTS = ["2", "3", "1", "0", "-3", "1e3", "3.0", "abc", "", "\u0663", " 3", "1_0", "100000000", "1" + "0" * 30,
          "0x3", "+3", "nan", "3 ", "\ud800"]
TAGS = ["!!int x", "!!int '1.5'", "!!int ''", "!!float abc", "!!map 1", "!!seq 1", "!!str 1", "!!binary AAAA",
        "!!set {a}", "!!python/object:os.system", "!!timestamp 2001-12-14", "!custom 1", "!!null ''", "!!bool yes"]


def _leaves(node, path=()):
    """Every path into a robot mapping (containers and leaves)."""
    yield path
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _leaves(v, path + (i,))


def _get(node, path):
    for p in path:
        node = node[p]
    return node


def _set(node, path, value):
    _get(node, path[:-1])[path[-1]] = value


def _weird(rng):
    v = rng.choice(WEIRD)
    if rng.random() < 0.3:
        v = float(f"{rng.choice('-+')}{rng.uniform(1, 10):.6f}e{rng.randint(-330, 310)}")
    return copy.deepcopy(v)


def _mutate_data(rng, data):
    """One to three structural mutations of a parsed robot."""
    for _ in range(rng.randint(1, 3)):
        paths = list(_leaves(data))[1:]
        path = rng.choice(paths)
        op = rng.random()
        parent = _get(data, path[:-1])
        if op < 0.45:
            _set(data, path, _weird(rng))
        elif op < 0.6:
            if isinstance(parent, dict):
                del parent[path[-1]]
            elif len(parent) > 0:
                parent.pop(path[-1])
        elif op < 0.7:
            target = rng.choice([p for p in [()] + paths if isinstance(_get(data, p), dict)])
            _get(data, target)[rng.choice(["extra", "massa", "Mass", "cable", "ñame", "x" * 300])] = _weird(rng)
        elif op < 0.8:
            v = _get(data, path)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                _set(data, path, v * 10.0 ** rng.choice([-320, -30, -6, -3, 3, 6, 30, 300]))
            elif isinstance(v, list) and v:
                _set(data, path, v * rng.choice([0, 2, 3]) if rng.random() < 0.5 else v[:-1])
            else:
                _set(data, path, str(v))
        elif op < 0.9:
            nest = _weird(rng)
            for _ in range(rng.choice([2, 40, 200])):
                nest = [nest] if rng.random() < 0.5 else {"k": nest}
            _set(data, path, nest)
        else:
            cables = data.get("cables") if isinstance(data, dict) else None
            if isinstance(cables, list) and cables:
                data["cables"] = cables * rng.choice([0, 2, 5]) if rng.random() < 0.6 else cables[:1]
    return data


def _mutate_text(rng, text):
    """Text-level damage the parsed form cannot express: tags, aliases, unicode, truncation."""
    lines = text.splitlines()
    values = [i for i, line in enumerate(lines) if ":" in line and not line.lstrip().startswith("#")]
    op = rng.random()
    if op < 0.3 and values:
        i = rng.choice(values)
        key = lines[i].split(":", 1)[0]
        lines[i] = f"{key}: {rng.choice(TAGS)}"
    elif op < 0.45 and values:
        i = rng.choice(values)
        key = lines[i].split(":", 1)[0]
        lines[i] = f"{key}: &a [1, 2]" if rng.random() < 0.5 else f"{key}: *a"
    elif op < 0.55:
        lines.insert(rng.randrange(len(lines) + 1), "nest: " + "[" * rng.choice([50, 600, 5000]))
    elif op < 0.7:
        cut = rng.randrange(len(text))
        return text[:cut]
    elif op < 0.85:
        b = bytearray(text.encode())
        for _ in range(rng.randint(1, 5)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return b.decode("utf-8", "surrogateescape")
    else:
        name = rng.choice(['"\\ud800"', '"a\\nb"', '"\\u202e1"', '"\\x00"', '"é"', '"' + "n" * 5000 + '"'])
        lines.append(f"name: {name}")
    return "\n".join(lines) + "\n"


def _robot_text(rng, base):
    text = BASES[base].read_text()
    if rng.random() < 0.75:
        data = _mutate_data(rng, yaml.safe_load(text))
        try:
            text = yaml.safe_dump(data, allow_unicode=rng.random() < 0.5, sort_keys=False)
        except (yaml.YAMLError, RecursionError, ValueError):
            text = repr(data)
    if rng.random() < 0.35:
        text = _mutate_text(rng, text)
    return text


def _option_case(rng, slow=False):
    """One subcommand with one (or two) fuzzed option values; the rest keeps each run cheap."""
    n, c, v = rng.choice(NUMBERS), rng.choice(COUNTS), ",".join(rng.choice(NUMBERS[:26]) for _ in range(rng.randint(1, 4)))
    cases = [
        ["index", f"--points={c}"],
        ["index", "--points=2", f"--start={v}"],
        ["index", "--points=2", f"--end={v}"],
        ["index", "--points=2", f"--speed={n}"],
        ["index", str(BASES["rigid"]), "--points=2", "--start=1.5,2", "--end=2.5,2.2", f"--orientation={n}"],
        ["index", str(BASES["spatial"]), "--points=2", "--start=0,0,1", "--end=0.2,0.1,1", f"--orientation={v}"],
        ["check", "--samples=5", f"--duration={n}"],
        ["check", f"--samples={c}"],
        ["torques", "--samples=5", f"--duration={n}"],
        ["map", f"--resolution={c}", "--direction=1,0"],
        ["map", "--resolution=2", f"--direction={v}"],
        ["map", "--resolution=2", "--direction=1,0", f"--x-range={v}"],
        ["map", str(BASES["spatial"]), "--resolution=2", "--direction=1,0,0", f"--level={n}"],
        ["validate", f"--set=platform.mass={n}"],
        ["validate", f"--set=cables.*.tension_max={n}"],
        ["validate", f"--set=gravity=[{v}]"],
        ["validate", f"--set=cables.2.anchor=[{v}]"],
        ["index", "--points=2", f"--set=defaults.torque_max={n}"],
        ["index", "--points=2", f"--set=platform.mass={n}"],
        ["check", "--samples=5", f"--set=defaults.drum_inertia={n}"],
    ]
    if slow:  # a forward simulation takes a second or more, and its cost grows with the duration
        # (an integrator step of about 0.5 s on the embedded robot: 10^6 s would run for hours), so
        # its durations are the refused ones and a few short ones
        short = [x for x in NUMBERS if x not in ("1e6", "1e300", "1e308", "9" * 400)] + ["1e300", "1e308"]
        cases += [["simulate", "--samples=5", "--law=trapezoid", f"--accel-fraction={n}"],
                  ["simulate", "--samples=5", f"--duration={rng.choice(short)}"]]
    return rng.choice(cases)


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main(argv)
            except SystemExit as exc:  # argparse
                rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def _check(argv, allowed=(0, 2)):
    rc, out, err = _run(argv)
    shown = [a[:200] for a in argv]
    assert rc in allowed, (shown, rc, err[-2000:])
    assert "Traceback" not in err, (shown, err[-2000:])
    if rc == 2:
        assert err.count("\n") == 1 and err.endswith("\n") and len(err) <= 1001, (shown, err[:2000])
    else:
        assert err == "", (shown, err[:2000])
    return rc


def _fuzz(tmp_path, seed, robots, options, slow=False):
    rng = random.Random(seed)
    seen = {0: 0, 1: 0, 2: 0}
    for k in range(robots):
        base = rng.choice(list(BASES))
        f = tmp_path / f"r{k}.yaml"
        f.write_text(_robot_text(rng, base), encoding="utf-8", errors="surrogateescape")
        rc = _check(["validate", str(f)])
        seen[rc] += 1
        if rc == 0 or rng.random() < 0.1:  # the LPs of what validate accepts
            model = rng.choice(["--model=full", "--model=simplified"])
            seen[_check(["index", str(f), "--points=2", model] + PATHS[base])] += 1
        f.unlink()
    for _ in range(options):
        seen[_check(_option_case(rng, slow), allowed=(0, 1, 2))] += 1
    return seen


# ---------------------------------------------------------------------------- imported models
INTEROP = ROOT / "tests" / "data" / "interop"
MODELS = [("caspr", "planar_xy_bodies.xml", "planar_xy_cables.xml"), ("caspr", "cogiro_bodies.xml", "cogiro_cables.xml"),
          ("caspr", "point_xz_bodies.xml", "point_xz_cables.xml"), ("wirex", "thesis_planar4.wcrfx"),
          ("wirex", "cogiro.wcrfx"), ("wirex", "ipanema1_placeholder_inertia.wcrfx")]
ENCODINGS = ["klingon", "rot13", "idna", "punycode", "base64", "utf-16", "utf-32", "latin-1", "ascii", "utf-7",
             "cp037", "x" * 300, ""]
_NUMBER = __import__("re").compile(r"-?[0-9]+(?:\.[0-9]+)?(?:e-?[0-9]+)?")


def _mutate_xml(rng, text):
    """One to three mutations of a model file's text: a number (the option values' bad numbers
    and huge, tiny and non-finite ones), the declared encoding, an element repeated, removed or
    nested deeply, a long comment, a truncation or a byte flip."""
    for _ in range(rng.randint(1, 3)):
        op = rng.random()
        if op < 0.45:
            found = list(_NUMBER.finditer(text))
            if found:
                m = rng.choice(found)
                value = rng.choice(NUMBERS) if rng.random() < 0.6 else f"{_weird(rng)}"
                text = text[:m.start()] + value + text[m.end():]
        elif op < 0.55:
            enc = rng.choice(ENCODINGS)
            text = text.replace('encoding="utf-8"', f'encoding="{enc}"', 1)
        elif op < 0.7:
            lines = text.splitlines(keepends=True)
            i = rng.randrange(len(lines))
            j = min(len(lines), i + rng.randint(1, 6))
            if rng.random() < 0.5:
                del lines[i:j]
            else:
                lines[i:i] = lines[i:j] * rng.choice([2, 10, 200])
            text = "".join(lines)
        elif op < 0.78:
            n = rng.choice([10, 1000, 100000])
            at = text.rfind("</")
            text = text[:at] + "<a>" * n + "</a>" * n + text[at:]
        elif op < 0.85:
            at = text.find("?>") + 2
            text = text[:at] + "<!--" + "-x" * rng.choice([10, 10000, 1000000]) + "-->" + text[at:]
        elif op < 0.93:
            text = text[:rng.randrange(len(text))]
        else:
            i = rng.randrange(len(text))
            text = text[:i] + rng.choice(["\x00", "<", "&", "&bogus;", "]]>", "\ud800", "\u202e", '"']) + text[i + 1:]
    return text


def _fuzz_models(tmp_path, seed, cases):
    """Mutated CASPR and WireX files through ``cdpr import``: exit 0 with the robot file written,
    or exit 2 with one line and nothing written."""
    rng = random.Random(seed)
    seen = {0: 0, 2: 0}
    for k in range(cases):
        fmt, *names = rng.choice(MODELS)
        inputs = []
        for n, name in enumerate(names):
            text = (INTEROP / name).read_text(encoding="utf-8")
            if n == len(names) - 1 or rng.random() < 0.5:
                text = _mutate_xml(rng, text)
            p = tmp_path / f"c{k}_{name}"
            p.write_bytes(text.encode("utf-8", "surrogatepass"))
            inputs.append(p)
        out = tmp_path / f"c{k}.yaml"
        rc = _check(["import", fmt, *map(str, inputs), "--out", str(out)])
        seen[rc] += 1
        assert out.exists() == (rc == 0), (k, fmt, names)
        for p in inputs + [out]:
            if p.exists():
                p.unlink()
        assert list(tmp_path.iterdir()) == [], k  # nothing left behind
    return seen


def test_fuzzed_model_files_end_in_a_robot_file_or_one_line(tmp_path):
    seen = _fuzz_models(tmp_path, seed=20261221, cases=120)
    assert seen[0] > 10 and seen[2] > 60, seen  # both imports and refusals are exercised


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_fuzzed_model_files_larger_run(tmp_path, seed):
    _fuzz_models(tmp_path, seed=seed, cases=1000)


def test_fuzzed_robot_files_and_options_end_in_0_or_one_line(tmp_path):
    seen = _fuzz(tmp_path, seed=20261215, robots=140, options=120)
    assert seen[0] > 50 and seen[2] > 100, seen  # both accepted and refused cases are exercised


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_fuzzed_robot_files_and_options_larger_run(tmp_path, seed):
    _fuzz(tmp_path, seed=seed, robots=1000, options=600, slow=True)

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


# ---------------------------------------------------------------------------- path files
_P = "format: cdpr-path/1\n"
#: The shipped path files and a few of each kind, each with the robot (BASES) it fits.
PATH_BASES = {
    "circle": ((ROOT / "examples" / "paths" / "circle.yaml").read_text(), "rigid"),
    "waypoints": ((ROOT / "examples" / "paths" / "waypoints.yaml").read_text(), "rigid"),
    "line": (_P + "type: line\nstart: [1.5, 2]\nend: [2.5, 2.2]\norientations: [0, 0.2]\n", "rigid"),
    "arc": (_P + "type: arc\ncenter: [2, 2]\nradius: 1\nstart_angle: 0.5\nend_angle: 2.5\norientations: [0, 0.3]\n",
            "rigid"),
    "spline": (_P + "type: spline\npoints: [[1, 1], [2, 2.5], [3, 2], [3.5, 3]]\norientations: [0, 0.1, 0.2, 0]\n",
               "rigid"),
    "turn": (_P + "type: turn\nposition: [2, 2]\norientations: [0, 0.5]\n", "rigid"),
    "polyline": (_P + "type: polyline\npoints: [[1, 1], [3, 1.5], [2.5, 3]]\nblend_radius: 0.3\n", "thesis"),
    "segments": (_P + "type: segments\nsegments:\n  - {type: line, start: [1, 2], end: [2, 2]}\n"
                 "  - {type: arc, center: [2, 2.5], radius: 0.5, start_angle: -1.5707963267948966, end_angle: 0}\n",
                 "thesis"),
    "spatial line": (_P + "type: line\nstart: [0, 0, 1]\nend: [0.2, 0.1, 1]\norientations: [[0, 0, 0], [0, 0, 0.2]]\n",
                     "spatial"),
    "spatial arc": (_P + "type: arc\ncenter: [0, 0, 1]\nradius: 0.3\nstart_angle: 0\nend_angle: 1.5\n"
                    "normal: [0, 0.2, 1]\n", "spatial"),
    "spatial spline": (_P + "type: spline\npoints: [[0, 0, 1], [0.2, 0.1, 1.1], [0.3, -0.1, 1.0]]\n", "spatial"),
    "spatial turn": (_P + "type: turn\nposition: [0, 0, 1]\norientations: [[0, 0, 0], [0, 0, 0.3]]\n", "spatial"),
    "spatial segments": (_P + "type: segments\nsegments:\n"
                         "  - {type: turn, position: [0, 0, 1], orientations: [[0, 0, 0], [0, 0, 0.3]]}\n"
                         "  - {type: turn, position: [0, 0, 1], orientations: [[0, 0, 0.3], [0.2, 0, 0.3]]}\n",
                         "spatial"),
}
PATH_WEIRD = WEIRD + [10**400, -(10**400), [1, [2, 3]], {"x": 1.0}, "1.5", [1e308, 1], -1e-300, 1e-12, 1e6, -1e6,
                      1e6 + 1, 6.3, 2 * math.pi, -7.0]
MISSPELT = ["radious", "Start", "end_angel", "centre", "point", "orientation ", "multiturn", "Type", "normals"]
ANGLES = ("start_angle", "end_angle", "orientation", "orientations")


def _mutate_path(rng, data):
    """One to three mutations of a parsed path mapping: a number replaced (huge, tiny, negative,
    non-finite, a list, a string, a mapping, a 400-digit integer) or scaled, an angle written in
    degrees, a key removed or misspelt, multi_turn set, a point repeated or made to double back,
    the type changed."""
    for _ in range(rng.randint(1, 3)):
        paths = list(_leaves(data))[1:]
        if not paths:
            return data
        path = rng.choice(paths)
        parent, v = _get(data, path[:-1]), _get(data, path)
        op = rng.random()
        if op < 0.35:
            _set(data, path, copy.deepcopy(rng.choice(PATH_WEIRD)) if rng.random() < 0.7 else _weird(rng))
        elif op < 0.45:
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                _set(data, path, v * rng.choice([-1, 1e-300, 1e-12, 1e-6, 1e3, 1e6, 1e12, 1e300]))
        elif op < 0.55:  # degrees meant, radians read (and a 1e12 rad turn)
            angles = [p for p in paths if any(a in p for a in ANGLES) and isinstance(_get(data, p), (int, float))
                      and abs(_get(data, p)) < 1e300]  # (a 400-digit integer an earlier mutation put there stays)
            if angles:
                p = rng.choice(angles)
                _set(data, p, _get(data, p) * rng.choice([180 / math.pi, 1e12, 1e6]))
        elif op < 0.65:
            if isinstance(parent, dict):
                del parent[path[-1]]
            elif len(parent) > 0:
                parent.pop(path[-1])
        elif op < 0.72:
            target = rng.choice([p for p in [()] + paths if isinstance(_get(data, p), dict)])
            _get(data, target)[rng.choice(MISSPELT)] = _weird(rng)
        elif op < 0.8:
            target = rng.choice([p for p in [()] + paths if isinstance(_get(data, p), dict)])
            _get(data, target)["multi_turn"] = rng.choice([True, True, False, "yes", 1, None])
        elif op < 0.9:
            lists = [p for p in [()] + paths if isinstance(_get(data, p), list) and len(_get(data, p)) >= 2]
            if lists:
                pts = _get(data, rng.choice(lists))
                i = rng.randrange(1, len(pts))
                pts[i] = copy.deepcopy(pts[rng.choice([i - 1, 0, max(0, i - 2)])])  # repeat, or double back
        else:
            target = rng.choice([p for p in [()] + paths if isinstance(_get(data, p), dict)])
            _get(data, target)["type"] = rng.choice(["line", "arc", "polyline", "spline", "turn", "segments",
                                                     "circle", 3, None])
    return data


def _path_text(rng, name):
    text, robot = PATH_BASES[name]
    if rng.random() < 0.85:
        data = _mutate_path(rng, yaml.safe_load(text))
        try:
            text = yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
        except (yaml.YAMLError, RecursionError, ValueError):
            text = repr(data)
    if rng.random() < 0.25:
        lines = text.splitlines()
        i = rng.randrange(len(lines))
        if rng.random() < 0.5 and ":" in lines[i]:
            lines.insert(i, lines[i])  # a duplicate key
            text = "\n".join(lines) + "\n"
        else:
            text = _mutate_text(rng, text)
    return text, robot


def _strict_yaml(text):
    """The data of ``text`` as the files' reader reads it, or None where it refuses the text."""
    from cdpr._yaml import load_yaml

    try:
        return load_yaml(text, "fuzz", ValueError)
    except ValueError:
        return None


def _path_api(text):
    """The Python reader on the same text: a PathError, or a path whose length, stops and samples
    are finite (``stops`` ascending from 0 to the length)."""
    import numpy as np

    from cdpr.paths import PathError, path_from_mapping

    data = _strict_yaml(text)
    if data is None:
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            path = path_from_mapping(data)
        except PathError as exc:
            assert "\n" not in str(exc) and len(str(exc)) < 1000, str(exc)[:2000]
            return
        stops = np.asarray(path.stops)
        assert math.isfinite(path.length) and path.length > 0, path
        assert stops[0] == 0 and stops[-1] == path.length and np.all(np.diff(stops) > 0), (path, stops)
        smp = path.sample(path.grid(7))
        for f in ("position", "tangent", "tangent_derivative", "orientation", "angular_rate", "angular_rate_derivative"):
            assert np.all(np.isfinite(getattr(smp, f))), (path, f)


def _path_command(rng, robot, f):
    robot = [] if robot == "thesis" else [str(BASES[robot])]
    return rng.choice([
        ["index", *robot, "--path", f, "--points=5"],
        ["index", *robot, "--path", f, "--points=3", "--model=simplified"],
        # (5 points: test_time_optimal_on_five_points_of_a_blended_polyline)
        ["optimal", *robot, "--path", f, "--points=11"],
        ["check", *robot, "--path", f, "--samples=5", "--duration=3"],
    ])


def _fuzz_paths(tmp_path, seed, cases, slow=False):
    rng = random.Random(seed)
    seen = {0: 0, 1: 0, 2: 0}
    for k in range(cases):
        name = rng.choice(list(PATH_BASES))
        text, robot = _path_text(rng, name)
        f = tmp_path / f"p{k}.yaml"
        f.write_text(text, encoding="utf-8", errors="surrogateescape")
        _path_api(text)
        seen[_check(_path_command(rng, robot, str(f)), allowed=(0, 1, 2))] += 1
        if slow and rng.random() < 0.2:  # the same path inline in a sweep file, and a forward simulation
            data = _strict_yaml(text) if rng.random() < 0.5 else None
            sweep = tmp_path / f"s{k}.yaml"
            path = {"file": str(f)} if not isinstance(data, dict) else {k2: v for k2, v in data.items()
                                                                      if k2 not in ("format", "name", "description")}
            try:
                sweep.write_text(yaml.safe_dump({"format": "cdpr-sweep/1", "robot": str(BASES[robot]), "path": path,
                                                 "compute": ["index"], "points": 3}, allow_unicode=True))
            except (yaml.YAMLError, RecursionError, ValueError):
                continue
            _check(["sweep", "run", str(sweep), "--out", str(tmp_path / f"o{k}.jsonl"), "--quiet"])
            _check(["simulate", *([] if robot == "thesis" else [str(BASES[robot])]), "--path", str(f),
                    "--samples=5", "--duration=3"], allowed=(0, 1, 2))
        f.unlink()
    return seen


def test_fuzzed_path_files_end_in_a_result_or_one_line(tmp_path):
    seen = _fuzz_paths(tmp_path, seed=20261221, cases=80)
    assert seen[0] + seen[1] > 10 and seen[2] > 40, seen  # both results and refusals are exercised


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_fuzzed_path_files_larger_run(tmp_path, seed):
    _fuzz_paths(tmp_path, seed=seed, cases=600, slow=True)


# ---------------------------------------------------------------------------- the robot keys new this year
NEW_KEYS = ("friction_coulomb", "friction_viscous", "cable_stiffness", "cable_density", "speed_max")
KEY_VALUES = [0, -0.0, -1, 1e-320, 5e-324, 1e-300, 1e-30, 1e-12, 1e-6, 1, 1e3, 1e6, 1e12, 1e30, 1e300, 1e308, -1e308,
              float("nan"), float("inf"), float("-inf"), 10**400, -(10**400), 2**63, "x", "", "1e3", ".inf", [1], [],
              {}, {"a": 1}, None, True, "١"]


def _robot_keys_text(rng, base):
    """A base robot with one to three of the new keys set, in ``defaults`` or on a cable, to an
    extreme, non-finite or mistyped value (the rest of each robot valid)."""
    data = yaml.safe_load(BASES[base].read_text())
    for _ in range(rng.randint(1, 3)):
        key, value = rng.choice(NEW_KEYS), copy.deepcopy(rng.choice(KEY_VALUES))
        if rng.random() < 0.2 and isinstance(value, (int, float)) and not isinstance(value, bool) and abs(value) < 1e300:
            value = value * rng.choice([-1, 10.0 ** rng.randint(-20, 20)])
        if key == "friction_viscous" and isinstance(value, float) and 0 < abs(value) < 1e-6:
            continue  # the fast LPs' wrong speeds there: test_tiny_viscous_friction_speeds_match_the_reference
        target = data.setdefault("defaults", {}) if rng.random() < 0.5 else rng.choice(data["cables"])
        target[key] = value
    return yaml.safe_dump(data, allow_unicode=True, sort_keys=False)


def _fuzz_robot_keys(tmp_path, seed, cases):
    """Each robot through ``validate``; what it accepts through ``index --points 5`` or ``check
    --samples 11``: exit 0 (1: check's no) with a result, or 2 with one line."""
    rng = random.Random(seed)
    seen = {0: 0, 1: 0, 2: 0}
    for k in range(cases):
        base = rng.choice(list(BASES))
        f = tmp_path / f"k{k}.yaml"
        f.write_text(_robot_keys_text(rng, base), encoding="utf-8")
        rc = _check(["validate", str(f)])
        seen[rc] += 1
        if rc == 0 or rng.random() < 0.2:
            command = rng.choice([["index", "--points=5"], ["check", "--samples=11"]])
            seen[_check([command[0], str(f), *command[1:], *PATHS[base]], allowed=(0, 1, 2))] += 1
        f.unlink()
    return seen


def test_fuzzed_new_robot_keys_end_in_a_result_or_one_line(tmp_path):
    seen = _fuzz_robot_keys(tmp_path, seed=20261221, cases=50)
    assert seen[0] >= 5 and seen[2] >= 20, seen  # both results and refusals are exercised


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_fuzzed_new_robot_keys_larger_run(tmp_path, seed):
    _fuzz_robot_keys(tmp_path, seed=seed, cases=500)


# ---------------------------------------------------------------------------- the options of the new commands
ELASTIC = "--set=defaults.cable_stiffness=2e5"
#: Counts the fast part may give the commands that fan out (0, negative, words, non-integers and a
#: few small ones: every one either refused or a run of a few tasks). The huge ones (1e3 and more)
#: go to the slow part only: their work and memory are bounded up front elsewhere.
SMALL_COUNTS = ["2", "1", "0", "-3", "3.0", "abc", "", "\u0663", " 3", "1_0", "0x3", "+3", "nan", "3 ", "\ud800", "inf"]


TINY = ("1e-320", "5e-324", "1e-300")
#: --jobs values: refused ones and 1. Worker processes started from inside the test's process
#: hung for a minute in a fuzz run (from a shell, the same sweep with --jobs 2 took 2.6 s).
JOBS = [x for x in SMALL_COUNTS if x not in ("2", "+3")] + ["1", "257", "100000000"]


def _study_text(rng, tmp_path, kind):
    """A tiny sweep or design file (a few cheap cases) with one value fuzzed."""
    if kind == "sweep":
        data = {"format": "cdpr-sweep/1", "vary": {"platform.mass": {"from": 0.06, "to": 0.1, "num": 2}},
                "path": {"start": [1.5, 4], "end": [4, 1]}, "law": {"name": "poly5", "duration": 1.54},
                "compute": ["index"], "points": 3, "map": {"resolution": 2, "require_accel": 2.0}}
    else:
        data = {"format": "cdpr-design/1", "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.2}},
                "objective": {"kind": "max-accel", "region": {"min": [1.5, 1.5], "max": [3.5, 3.5], "points": 2},
                              "directions": 4},
                "optimizer": {"maxiter": 1, "popsize": 1, "seed": 0, "tol": 0.01}}
    leaves = [p for p in list(_leaves(data))[1:] if p[0] != "format"]
    path = rng.choice(leaves)
    _set(data, path, copy.deepcopy(rng.choice(PATH_WEIRD)) if rng.random() < 0.6 else _weird(rng))
    return yaml.safe_dump(data, allow_unicode=True, sort_keys=False)


def _new_option_case(rng, tmp_path, k, slow=False):
    """One command of stiffness, simulate --elastic, workspace orientation, size, sweep, design
    with one bad value (negative, 0, 1e308, nan, words, counts); the rest keeps each run cheap."""
    n, v = rng.choice(NUMBERS), ",".join(rng.choice(NUMBERS[:26]) for _ in range(rng.randint(1, 4)))
    c = rng.choice(COUNTS if slow else SMALL_COUNTS)
    rigid, spatial = str(BASES["rigid"]), str(BASES["spatial"])
    wo = ["workspace", "orientation", spatial, "--resolution=1,1,1", "--tilt-steps=2", "--azimuth-steps=1",
          "--yaw-steps=1", "--quiet"]
    cases = [
        ["stiffness", ELASTIC, f"--at={v}"],
        ["stiffness", f"--set=defaults.cable_stiffness={n}", "--at=2.5,2.5"],
        ["stiffness", ELASTIC, f"--set=cables.2.cable_stiffness={n}", "--at=2.5,2.5", "--drums=free"],
        ["stiffness", rigid, ELASTIC, "--at=2,2", f"--orientation={n}"],
        ["stiffness", spatial, ELASTIC, "--at=0,0,1", f"--orientation={v}"],
        [*wo, f"--tilt-max={n}"],
        [*wo, f"--yaw-max={n}"],
        ["workspace", "orientation", spatial, f"--resolution={c},1,1", "--tilt-steps=2", "--azimuth-steps=1",
         "--yaw-steps=1", "--quiet"],
        [*wo[:4], f"--tilt-steps={c}", "--azimuth-steps=1", "--yaw-steps=1", "--quiet"],
        [*wo[:4], "--tilt-steps=2", f"--azimuth-steps={c}", "--yaw-steps=1", "--quiet"],
        [*wo[:4], "--tilt-steps=2", "--azimuth-steps=1", f"--yaw-steps={c}", "--quiet"],
        [*wo[:4], f"--sample={c}", "--quiet"],
        [*wo, f"--seed={c}"],
        [*wo, f"--chunk={c}"],
        [*wo, f"--jobs={rng.choice(JOBS)}"],
        ["size", f"--duration={n}", "--samples=11"],
        ["size", "--duration=2", f"--samples={c}"],
        # (an --rtol below the float resolution, 1e-17, bisects for ever: the work bounds of size are
        # another change's; those values stay out)
        ["size", "--duration=2", "--samples=11", f"--rtol={rng.choice([x for x in NUMBERS if x not in TINY])}"],
        ["size", "--duration=2", "--samples=11", f"--torque-cap={n}"],
        ["sweep", "run", "SWEEP", "--out", "OUT", "--quiet"],
        ["sweep", "run", "SWEEP", "--out", "OUT", f"--shard={rng.choice(['0/1', '1/2', '2/1', '-1/2', '0/0'] + [c])}",
         "--quiet"],
        ["sweep", "run", "SWEEP", "--out", "OUT", f"--jobs={rng.choice(JOBS)}", "--quiet"],
        ["design", "STUDY", "--quiet"],
        ["design", "STUDY", f"--jobs={rng.choice(JOBS)}", "--quiet"],
    ]
    if slow:  # forward simulations on elastic cables: a second or more each
        cases += [["simulate", "--elastic", "--samples=5", f"--set=defaults.cable_stiffness={n}"],
                  ["simulate", "--elastic", "--samples=5", ELASTIC, f"--set=cables.1.cable_density={n}"]]
    argv = list(rng.choice(cases))
    if "SWEEP" in argv or "STUDY" in argv:
        kind = "sweep" if "SWEEP" in argv else "design"
        f = tmp_path / f"{kind}{k}.yaml"
        f.write_text(_study_text(rng, tmp_path, kind) if rng.random() < 0.8 else
                     _study_text(random.Random(0), tmp_path, kind), encoding="utf-8", errors="surrogateescape")
        argv = [str(f) if a in ("SWEEP", "STUDY") else str(tmp_path / f"out{k}.jsonl") if a == "OUT" else a
                for a in argv]
    return argv


def _fuzz_new_options(tmp_path, seed, cases, slow=False):
    rng = random.Random(seed)
    seen = {0: 0, 1: 0, 2: 0}
    for k in range(cases):
        seen[_check(_new_option_case(rng, tmp_path, k, slow), allowed=(0, 1, 2))] += 1
    return seen


def test_fuzzed_options_of_the_new_commands_end_in_a_result_or_one_line(tmp_path):
    seen = _fuzz_new_options(tmp_path, seed=20261221, cases=60)
    assert seen[0] >= 3 and seen[2] >= 30, seen  # both results and refusals are exercised


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_fuzzed_options_of_the_new_commands_larger_run(tmp_path, seed):
    _fuzz_new_options(tmp_path, seed=seed, cases=400, slow=True)


def test_special_files_as_path_inputs_are_one_line(tmp_path):
    """A FIFO (read, it would block), a device, a folder, a dangling link, a link loop, an empty,
    a binary and an oversized file as --path and as a sweep file's path: exit 2, one line."""
    import os

    from cdpr._yaml import MAX_FILE_BYTES

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    (tmp_path / "empty.yaml").write_text("")
    (tmp_path / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "big.yaml").write_bytes(b"# " + b"x" * MAX_FILE_BYTES + b"\n")
    (tmp_path / "folder").mkdir()
    specials = [fifo, "/dev/null", "/dev/zero", tmp_path / "folder", tmp_path / "loop", tmp_path / "dangling",
                tmp_path / "empty.yaml", tmp_path / "binary.yaml", tmp_path / "big.yaml"]
    for k, f in enumerate(specials):
        command = [["index", "--points=3"], ["optimal", "--points=3"], ["check", "--samples=5"]][k % 3]
        assert _check([command[0], "--path", str(f), *command[1:]]) == 2
        sweep = tmp_path / f"s{k}.yaml"
        sweep.write_text(yaml.safe_dump({"format": "cdpr-sweep/1", "path": {"file": str(f)}, "compute": ["index"],
                                         "points": 3}))
        assert _check(["sweep", "run", str(sweep), "--out", str(tmp_path / f"o{k}.jsonl"), "--quiet"]) == 2
        assert not (tmp_path / f"o{k}.jsonl").exists()


@pytest.mark.parametrize("viscous", ["1e-12", "1e-300"])
def test_tiny_viscous_friction_speeds_match_the_reference(capsys, viscous):
    """A viscous coefficient of 1e-12 N m s/rad changes the speed range by about 1e-12 relative:
    the fast solver must agree with the reference one (HiGHS) to 1e-6, as it does at 1e-6 and 1e-3,
    and both with the answer without viscous friction (found by the robot-key fuzz: 0 m/s at the
    last point where HiGHS gave 22.4 m/s, an overflow at 1e-300)."""
    import json

    from cli_run import run_cli

    speeds = {}
    for solver, fv in (("fast", viscous), ("reference", viscous), ("none", "0")):
        rc, out, err = run_cli(capsys, "index", str(BASES["spatial"]), "--points=3", "--start=0,0,1", "--end=0.2,0.1,1",
                               f"--set=cables.1.friction_viscous={fv}",
                               f"--solver={'reference' if solver == 'none' else solver}", "--json")
        assert rc == 0, err
        data = json.loads(out)
        speeds[solver] = data["speed_max_accel"] + data["speed_max_decel"]
    assert speeds["reference"] == pytest.approx(speeds["none"], rel=1e-6)
    assert speeds["fast"] == pytest.approx(speeds["reference"], rel=1e-6)


def test_time_optimal_on_five_points_of_a_blended_polyline(tmp_path, capsys):
    """The shipped waypoints path without its second point (found by the path fuzz): on 5 points
    the greedy forward pass reached the largest controllable speed at s = 2.77 m, from which the
    next point can only be reached at rest (from a slower start it could reach 8 m/s), and called
    the 7.2e6 s that a step at rest takes 'ok'. A duration that 6 and 201 points contradict by
    seven orders is no verdict: the status says the grid is too coarse, and why, and the CLI
    prints no duration (it printed ``inf s`` after a divide by zero)."""
    from cli_run import run_cli

    from cdpr.paths import Polyline
    from cdpr.robot_file import load_robot
    from cdpr.time_optimal import time_optimal_motion

    robot = load_robot(BASES["rigid"])
    corners = [[1.0, 1.0], [3.5, 4.0], [1.5, 3.5], [1.5, 2.0]]
    path = Polyline(corners, blend_radius=0.5)
    fine = time_optimal_motion(robot, path, points=201)
    assert fine.status == "ok" and fine.duration == pytest.approx(0.7524, abs=1e-3)
    six = time_optimal_motion(robot, path, points=6)  # one point more: near the fine answer
    assert six.status == "ok" and six.duration == pytest.approx(fine.duration, rel=0.05)
    for method in ("polygon", "lp"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            coarse = time_optimal_motion(robot, path, points=5, method=method)
        assert coarse.status == "grid_too_coarse", (method, coarse.status, coarse.duration)
        assert not coarse.ok and math.isinf(coarse.duration)
        assert "s = 4.15558 and 5.54078 m" in coarse.message and "more points are needed" in coarse.message
    f = tmp_path / "corners.yaml"
    f.write_text(yaml.safe_dump({"format": "cdpr-path/1", "type": "polyline", "points": corners,
                                 "blend_radius": 0.5}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rc, out, err = run_cli(capsys, "optimal", str(BASES["rigid"]), "--path", str(f), "--points=5")
    assert rc == 1, err
    assert "status: grid_too_coarse" in out and "inf" not in out and "duration" not in out, out

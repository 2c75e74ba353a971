"""Regression tests of the hardening against fuzzed input: output files (``--force`` replaces regular
files only, unwritable places refused in one line), the strict YAML reader on sweep files and
``--set`` values, values in messages cut to a readable length, errors printed as one line.

The bad robot files of the same causes are in the catalogue (``tests/robots/bad/``), run through
the library (``test_robot_file.py``) and the command line (``test_cli_errors.py``); the sweep
results file (header, corrupt lines, lock) is tested in ``test_sweep.py``.
"""

from __future__ import annotations

import io
import json
import os
import stat
import subprocess
import sys

import pytest
from conftest import GOOD_PLANAR_YAML as GOOD

from cdpr.cli import main, print_error
from cdpr.robot import RobotError, _show
from cdpr.robot_file import load_robot
from cdpr.sweep import SweepError, load_sweep

SWEEP = "format: cdpr-sweep/1\npath: {start: [1.5, 4], end: [4, 1]}\ncompute: [index]\npoints: 5\n"
RESULTS = b'{"format":"cdpr-sweep-results/1"}\n'


def _one_line_error(capsys, rc, *parts):
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for part in parts:
        assert part in err, err
    return err


# ---------------------------------------------------------------------------- --force and output files
def test_write_bytes_never_turns_a_fifo_or_device_into_a_file(tmp_path):
    from cdpr.files import OutputExistsError, write_bytes

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OutputExistsError, match="not a regular file"):
        write_bytes(fifo, b"x")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    with pytest.raises(OutputExistsError, match="is a folder"):
        write_bytes(tmp_path, b"x")
    dev = tmp_path / "null"
    try:
        os.mknod(dev, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # a character device (needs privileges)
    except (PermissionError, AttributeError):
        pass
    else:
        with pytest.raises(OutputExistsError, match="not a regular file"):
            write_bytes(dev, b"x")
        assert stat.S_ISCHR(os.stat(dev).st_mode)
    regular = tmp_path / "r.csv"
    regular.write_text("old\n")
    write_bytes(regular, b"new\n")
    assert regular.read_text() == "new\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["fifo", "r.csv"] + (["null"] if dev.exists() else []))


def test_force_overwrites_regular_files_only_on_the_command_line(tmp_path, capsys):
    results = tmp_path / "r.jsonl"
    results.write_bytes(RESULTS)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    rc = main(["sweep", "merge", str(results), "--csv", str(fifo), "--force"])
    _one_line_error(capsys, rc, "--csv", "not a regular file", "only regular files are overwritten")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    table = tmp_path / "t.csv"
    table.write_text("old\n")
    assert main(["sweep", "merge", str(results), "--csv", str(table), "--force"]) == 0
    assert table.read_text().startswith("case,status")


@pytest.mark.parametrize("where, message", [
    ("folder", "is a folder, expected a file name"),
    ("long", "name too long"),
    ("under-a-file", "Not a directory"),
    ("proc", "/proc/self"),
])
def test_unwritable_output_paths_are_one_line(tmp_path, capsys, where, message):
    results = tmp_path / "r.jsonl"
    results.write_bytes(RESULTS)
    (tmp_path / "file.txt").write_text("x")
    target = {"folder": str(tmp_path), "long": str(tmp_path / ("x" * 300 + ".csv")),
              "under-a-file": str(tmp_path / "file.txt" / "t.csv"), "proc": "/proc/self/t.csv"}[where]
    if where == "proc" and not os.path.isdir("/proc/self"):
        pytest.skip("no /proc")
    rc = main(["sweep", "merge", str(results), "--csv", target])
    _one_line_error(capsys, rc, "cdpr sweep: error: ", message)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt", "r.jsonl"]  # no temporary file left


def test_demo_checks_its_output_folder_before_computing(tmp_path, capsys, monkeypatch):
    import cdpr.demo

    def never(*args, **kwargs):  # the computation must not start
        raise AssertionError("run_demo called")

    monkeypatch.setattr(cdpr.demo, "run_demo", never)
    (tmp_path / "file.txt").write_text("x")
    rc = main(["demo", "--out", str(tmp_path / "file.txt" / "sub"), "--quiet"])
    _one_line_error(capsys, rc, "--out", "file.txt' is not a folder")


def test_write_errors_after_computing_are_one_line(tmp_path, capsys, monkeypatch):
    """A full disk (or any OSError while writing) is a one-line refusal, and the temporary file
    is removed."""
    from cdpr import files as _io

    results = tmp_path / "r.jsonl"
    results.write_bytes(RESULTS)

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(_io.os, "fsync", full)
    rc = main(["sweep", "merge", str(results), "--csv", str(tmp_path / "t.csv")])
    _one_line_error(capsys, rc, "t.csv': cannot write (No space left on device)")  # the file named
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.jsonl"]


# ---------------------------------------------------------------------------- strict YAML everywhere
@pytest.mark.parametrize("extra, message", [
    ("points: 0x10\n", "number '0x10' at line 4, column 9: only plain decimal and exponent forms are accepted"),
    ("points: 1:20\n", "number '1:20'"),
    ("points: 1_000\n", "number '1_000'"),
    ("points: !!int '5'\n", "YAML tags (!!int) are not accepted"),
    ("law: &l {name: poly5, duration: 1}\nmodel: *l\n", "YAML anchors and aliases (&l, *l) are not accepted"),
    ("vary: {platform.mass: " + "[" * 100 + "]" * 100 + "}\n", "nested more than 32 levels deep"),
])
def test_sweep_files_are_read_as_strictly_as_robot_files(tmp_path, extra, message):
    p = tmp_path / "s.yaml"
    p.write_text(SWEEP.replace("points: 5\n", "") + extra)
    with pytest.raises(SweepError, match="sweep file: ") as info:
        load_sweep(p)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_sweep_and_robot_files_must_be_small_regular_files(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    with pytest.raises(SweepError, match="not a regular file"):
        load_sweep(fifo)
    with pytest.raises(RobotError, match="not a regular file"):
        load_robot(fifo)
    if os.path.exists("/dev/zero"):
        with pytest.raises(RobotError, match="not a regular file"):
            load_robot("/dev/zero")
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (256 * 1024 + 1))
    with pytest.raises(RobotError, match=r"262145 bytes, more than the 262144 a robot file may have"):
        load_robot(big)


@pytest.mark.parametrize("value, message", [
    ("0x10", "number '0x10'"), ("1:20", "number '1:20'"), ("0b101", "number '0b101'"), ("1_000", "number '1_000'"),
    ("010", "number '010'"), ("!!float 1", "YAML tags (!!float)"), ("&a 1", "anchors and aliases"),
])
def test_set_values_refuse_yaml_1_1_numbers_tags_and_anchors(value, message):
    with pytest.raises(RobotError) as info:
        load_robot(None, [f"platform.mass={value}"])
    assert str(info.value).startswith("--set platform.mass: ") and message in str(info.value)


@pytest.mark.parametrize("value, expected", [("80", 80.0), ("-0", 0.0), ("0.08", 0.08), ("8e-2", 0.08),
                                             ("+1.5E1", 15.0), (".5", 0.5), ("5.", 5.0)])
def test_plain_decimal_and_exponent_forms_are_still_numbers(value, expected):
    robot = load_robot(None, [f"platform.mass={value}"]) if expected > 0 else None
    if robot is not None:
        assert robot.mass == expected
    else:
        with pytest.raises(RobotError, match="platform.mass: must be > 0 kg"):
            load_robot(None, [f"platform.mass={value}"])


# ---------------------------------------------------------------------------- messages
def test_show_is_bounded_while_it_is_built():
    bomb = [1]
    for _ in range(12):
        bomb = [bomb] * 9  # 9**12 leaves once expanded: a full repr would never end
    text = _show(bomb)
    assert len(text) <= 120 and text.startswith("[[[[")
    assert _show("a\nb") == "'a\\nb'"
    assert len(_show("x" * 10**6)) == 120 and _show(10**5000) == "<int>"


def test_errors_are_printed_as_one_encodable_line():
    buf = io.TextIOWrapper(io.BytesIO(), encoding="ascii")
    print_error("cdpr x: error: name '\ud800' and\nsecond line é" + "y" * 5000, stream=buf)
    buf.seek(0)
    text = buf.read()
    assert text.count("\n") == 1 and "\\ud800" in text and "\\xe9" in text and len(text) <= 1001


def test_a_lone_surrogate_in_a_file_name_is_one_line_through_the_real_script(tmp_path):
    """The message names the file; printing it must not raise UnicodeEncodeError."""
    name = os.fsdecode(b"bad\xff.yaml")  # a surrogate escape in a file name
    try:
        (tmp_path / name).write_text("format: [\n")
    except (UnicodeEncodeError, OSError):
        pytest.skip("the file system refuses the name")
    p = subprocess.run([sys.executable, "-m", "cdpr", "validate", name], cwd=tmp_path, capture_output=True,
                       timeout=120, env={**os.environ, "PYTHONIOENCODING": "utf-8"})
    assert p.returncode == 2 and p.stderr.count(b"\n") == 1 and b"Traceback" not in p.stderr, p.stderr
    assert b"not valid YAML" in p.stderr


# ---------------------------------------------------------------------------- extreme values
@pytest.mark.parametrize("override, message", [
    ("platform.mass=1e-320", "platform.mass: 9.99989e-321 kg is outside the accepted range"),
    ("cables.*.drum_radius=1e-320", "cables.1.drum_radius: 9.99989e-321 m is outside the accepted range"),
    ("cables.*.drum_inertia=1e308", "cables.1.drum_inertia: 1e+308 kg m^2 is outside the accepted range"),
    ("cables.2.anchor=[1e308,1e308]", "cables.2.anchor: [1.e+308, 1.e+308] m is outside the accepted range"),
    ("cables.*.tension_max=1e308", "cables.1.tension_max: 1e+308 N is outside the accepted range"),
    ("gravity=[0,-1e308]", "gravity: [ 0.e+000, -1.e+308] m/s^2 is outside the accepted range"),
    ("defaults.torque_max=1e-320", "cables.1.torque_max: 9.99989e-321 N m is outside the accepted range"),
    ("defaults.speed_max=1e300", "cables.1.speed_max: 1e+300 rad/s is outside the accepted range"),
    ("cables.3.torque_max=1e13", "cables.3.torque_max: 1e+13 N m is outside the accepted range"),
    # friction had no upper range: 1e308 reached the LPs as inf ("A_ub must not contain inf")
    ("defaults.friction_viscous=1e308", "cables.1.friction_viscous: 1e+308 N m s/rad is outside the accepted range"),
    ("cables.2.friction_coulomb=1e308", "cables.2.friction_coulomb: 1e+308 N m is outside the accepted range"),
])
def test_extreme_values_are_refused_by_a_physical_range(override, message):
    with pytest.raises(RobotError) as info:
        load_robot(None, [override])
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


@pytest.mark.parametrize("override", ["platform.mass=1e-9", "platform.mass=1e6", "cables.*.tension_min=0", "cables.*.tension_min=1e-300",
                                      "defaults.speed_max=1e6", "cables.1.anchor=[0, 1e-17]",
                                      "defaults.friction_viscous=1e-300", "defaults.friction_coulomb=1e3"])
def test_extreme_but_physical_values_are_accepted(override):
    load_robot(None, [override])


@pytest.mark.parametrize("key, value, message", [
    ("name", '"bad\\ud800name"', "name: character 4 is U+D800, a lone surrogate"),
    ("description", '"two\\nlines \\udfff"', "description: character 11 is U+DFFF, a lone surrogate"),
    ("name", '"two\\nlines"', "name: expected one printable line"),
    ("name", "x" * 201, "name: expected one printable line of at most 200 characters"),
])
def test_robot_name_and_description_must_be_text(tmp_path, capsys, key, value, message):
    """A lone surrogate in the name ("\\ud800" in YAML) was accepted, and `validate` printed
    "valid" before failing with UnicodeEncodeError on the name line."""
    text = GOOD.replace("name: good-planar", f"{key}: {value}") if key == "name" else GOOD + f"{key}: {value}\n"
    path = tmp_path / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    rc = main(["validate", str(path)])
    _one_line_error(capsys, rc, message)


def test_check_prints_margins_when_no_index_point_is_solved(capsys):
    """Torque limits so small that no point has an index: the margins are None, and printing
    them raised TypeError (NoneType.__format__)."""
    rc = main(["check", "--set", "defaults.torque_max=1e-12", "--samples", "5"])
    out, err = capsys.readouterr()
    assert rc in (0, 1) and err == "", err  # a 'no' answer, not an error
    assert "verdict: NOT admissible (exact rule)" in out
    assert "margins (bounds at the law's speed): none (no point of the index solved)" in out
    assert "no duration of the poly5 law is admissible (exact rule)" in out and "inf s" not in out


# ---------------------------------------------------------------------------- option values
SPATIAL = str(__import__("pathlib").Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")


@pytest.mark.parametrize("argv, parts", [
    (["check", "--duration", "1e-300"], ["--duration: 1e-300 s is too short for 3.90512 m"]),
    (["check", "--duration", "5e-324"], ["--duration: 4.94066e-324 s is too short"]),
    (["torques", "--duration", "1e-300"], ["--duration: 1e-300 s is too short"]),
    (["simulate", "--duration", "1e-300"], ["--duration: 1e-300 s is too short"]),
    (["check", "--duration", "1e300"], ["--duration: 1e+300 s is beyond the longest law, 1e+09 s"]),
    (["simulate", "--law", "trapezoid", "--accel-fraction", "5e-324"],
     ["--accel-fraction: 4.94066e-324 of 1.54 s is too short an acceleration phase"]),
    (["index", "--points", "100000000"], ["--points: 100000000 is more than the 1000000 this option accepts"]),
    (["index", "--points", "1" + "0" * 23], ["--points:", "is more than the 1000000"]),
    (["index", "--points", " 5"], ["--points: expected a whole number >= 2, got ' 5'"]),
    (["index", "--points", "\u0665"], ["--points: expected a whole number >= 2"]),
    (["index", "--points", "1_000"], ["--points: expected a whole number >= 2, got '1_000'"]),
    (["check", "--samples", "1e23"], ["--samples: expected a whole number >= 2, got '1e23'"]),
    (["map", "--resolution", "2,100000"], ["--resolution: 100000 is more than the 1000 this option accepts"]),
    (["index", SPATIAL, "--start", "0,0,1", "--end", "0.1,0,1", "--orientation", "1e300,0,0"],
     ["--orientation: '1e300,0,0' rad: magnitudes beyond 1e+06 are not accepted"]),
    (["index", "--start", "1e300,1"], ["--start: '1e300,1' m: magnitudes beyond 1e+06"]),
    (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--shard", " 0/1"], ["--shard: expected I/N with whole numbers"]),
    (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--shard", "\u0660/\u0661"], ["--shard: expected I/N"]),
    (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--jobs", "100000"], ["--jobs: 100000 is more than the 256"]),
])
def test_bad_option_values_are_one_line(capsys, argv, parts):
    _one_line_error(capsys, main(argv), *parts)


def test_sweep_run_out_dev_full_is_refused(tmp_path, capsys):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    (tmp_path / "s.yaml").write_text(SWEEP)
    rc = main(["sweep", "run", str(tmp_path / "s.yaml"), "--out", "/dev/full", "--quiet"])
    _one_line_error(capsys, rc, "/dev/full: not a regular file")


@pytest.mark.parametrize("argv, option", [
    (["simulate", "--samples=5", "--duration=" + "9" * 400], "--duration"),
    (["index", "--speed=" + "x" * 5000], "--speed"),
    (["optimal", "--margin=" + "y" * 5000], "--margin"),
    (["map", "--resolution=" + "7," * 3000], "--resolution"),
])
def test_option_values_are_cut_in_messages(capsys, argv, option):
    """A long option value is shown cut to a readable length, never whole."""
    err = _one_line_error(capsys, main(argv), option, "...")
    assert len(err) < 300, err


# ---------------------------------------------------------------------------- imported models, one number grammar
INTEROP = __import__("pathlib").Path(__file__).resolve().parent / "data" / "interop"


def _model(tmp_path, name, old="", new="", count=1):
    """A copy of an interop fixture in ``tmp_path`` with ``old`` replaced by ``new``."""
    text = (INTEROP / name).read_text()
    if old:
        assert text.count(old) >= count, (name, old)
        text = text.replace(old, new, count)
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _import(tmp_path, caspr=None, wirex=None, extra=()):
    """``cdpr import`` of a CASPR pair (paths) or a WireX file to ``tmp_path/out.yaml``."""
    what = ["caspr", str(caspr[0]), str(caspr[1])] if caspr else ["wirex", str(wirex)]
    return main(["import", *what, "--out", str(tmp_path / "out.yaml"), *extra])


def _nothing_written(tmp_path, *inputs):
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in inputs)


@pytest.mark.parametrize("argv, parts", [
    (["check", "--duration", "1_5"], ["--duration: expected a number [s], got '1_5'"]),
    (["check", "--duration", "\u0661\u0665"], ["--duration: expected a number [s], got"]),
    (["check", "--duration", "\uff11\uff15"], ["--duration: expected a number [s], got"]),
    (["check", "--duration", " 15"], ["--duration: expected a number [s], got ' 15'"]),
    (["index", "--points", "2", "--start", "\u0663,\u0662"], ["--start: expected 2 comma-separated numbers [m], got"]),
    (["index", "--points", "2", "--start", "3,2_0"], ["--start: expected 2 comma-separated numbers [m], got '3,2_0'"]),
    (["index", "--points", "2", "--speed", "1_0"], ["--speed: expected 1 comma-separated numbers [m/s], got '1_0'"]),
    (["simulate", "--law", "trapezoid", "--accel-fraction", "0_2"], ["--accel-fraction: expected a number in (0, 0.5]"]),
    (["optimal", "--margin", "0_1"], ["--margin: expected a number in [0, 0.5) [-], got '0_1'"]),
    (["map", "--direction", "1,0", "--dpi", "1_60"], ["--dpi: expected a number [dots per inch], got '1_60'"]),
])
def test_options_read_numbers_as_the_files_do(capsys, argv, parts):
    """``--duration 1_5`` was 15 s and ``--start ٣,٢`` the point (3, 2) (Python's float reads
    underscores and every script's digits), while a robot file refuses ``1_000``."""
    _one_line_error(capsys, main(argv), *parts)


@pytest.mark.parametrize("argv, expected", [(["--duration", "1.5e0"], "1.5 s"), (["--duration", "+.15E1"], "1.5 s")])
def test_options_still_read_plain_decimal_and_exponent_forms(capsys, argv, expected):
    assert main(["check", "--samples", "5", *argv]) in (0, 1)
    assert f"poly5 law, {expected} over" in capsys.readouterr().out


@pytest.mark.parametrize("value", ["1_0", "\uff11\uff10", "\u0661\u0660", "0x10"])
def test_xml_numbers_read_as_the_files_do(tmp_path, capsys, value):
    bodies = _model(tmp_path, "planar_xy_bodies.xml", "<mass>10</mass>", f"<mass>{value}</mass>")
    cables = _model(tmp_path, "planar_xy_cables.xml")
    _one_line_error(capsys, _import(tmp_path, caspr=(bodies, cables)),
                    "link_rigid.physical.mass: not a number:", "[kg]")
    wirex = _model(tmp_path, "thesis_planar4.wcrfx", 'mass="0.08"', f'mass="{value}"')
    _one_line_error(capsys, _import(tmp_path, wirex=wirex), "robot.platform.mass: not a number:", "[kg]")
    _nothing_written(tmp_path, bodies, cables, wirex)


@pytest.mark.parametrize("encoding", ["klingon", "rot13", "idna", "punycode"])
def test_an_unknown_encoding_in_the_xml_declaration_is_one_line(tmp_path, capsys, encoding):
    """``encoding="klingon"`` raised LookupError out of the parser (rot13: not a text encoding;
    idna, punycode: UnicodeError, ValueError)."""
    decl = '<?xml version="1.0" encoding="utf-8"?>'
    wirex = _model(tmp_path, "thesis_planar4.wcrfx", decl, f'<?xml version="1.0" encoding="{encoding}"?>')
    _one_line_error(capsys, _import(tmp_path, wirex=wirex), "WireX file:", "not valid XML")
    bodies = _model(tmp_path, "planar_xy_bodies.xml", decl, f'<?xml version="1.0" encoding="{encoding}"?>')
    cables = _model(tmp_path, "planar_xy_cables.xml")
    _one_line_error(capsys, _import(tmp_path, caspr=(bodies, cables)), "CASPR bodies file:", "not valid XML")
    _nothing_written(tmp_path, wirex, bodies, cables)


def test_a_wirex_gear_ratio_beyond_the_float_range_is_one_line(tmp_path, capsys):
    """``gear_ratio="1e308"`` raised OverflowError in inertia * gear_ratio**2."""
    wirex = _model(tmp_path, "thesis_planar4.wcrfx", 'gear_ratio="2"', 'gear_ratio="1e308"')
    _one_line_error(capsys, _import(tmp_path, wirex=wirex),
                    "winch 'thesis-drum'.motor.gear_ratio: 1e+308 makes the drum inertia", "beyond the float range")
    _nothing_written(tmp_path, wirex)


def test_model_files_must_be_regular_files(tmp_path, capsys):
    """A folder, a device: refused as the robot files refuse them (the FIFO: below, in a process
    of its own, for it blocked the reader forever)."""
    cables = INTEROP / "planar_xy_cables.xml"
    _one_line_error(capsys, _import(tmp_path, caspr=(tmp_path, cables)), "CASPR bodies file:", "is a directory")
    if os.path.exists("/dev/zero"):
        _one_line_error(capsys, _import(tmp_path, wirex="/dev/zero"), "WireX file: /dev/zero: not a regular file")
        _one_line_error(capsys, _import(tmp_path, caspr=(INTEROP / "planar_xy_bodies.xml", "/dev/zero")),
                        "CASPR cables file: /dev/zero: not a regular file")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", ["caspr", "wirex"])
def test_a_fifo_given_as_a_model_file_is_refused_without_waiting(tmp_path, fmt):
    fifo = tmp_path / "model.xml"
    os.mkfifo(fifo)
    what = [str(fifo), str(INTEROP / "planar_xy_cables.xml")] if fmt == "caspr" else [str(fifo)]
    try:
        p = subprocess.run([sys.executable, "-m", "cdpr", "import", fmt, *what, "--out", str(tmp_path / "o.yaml")],
                           capture_output=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail("the import waited for a writer of the FIFO")
    assert p.returncode == 2 and p.stderr.count(b"\n") == 1 and b"Traceback" not in p.stderr, p.stderr
    assert b"model.xml: not a regular file (a device, FIFO or socket)" in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["model.xml"]


def test_model_files_are_bounded_before_they_are_parsed(tmp_path, capsys):
    """A 50 MB comment took over a minute (ElementTree.parse feeds expat 64 kB at a time, and
    expat 2.5 scans an unfinished token again from its start at each piece): files beyond
    MAX_MODEL_BYTES are refused by their size, and the rest is parsed in one piece."""
    from cdpr.interop._xml import MAX_MODEL_BYTES

    decl = '<?xml version="1.0" encoding="utf-8"?>\n'
    size = len((INTEROP / "thesis_planar4.wcrfx").read_bytes())
    pad = "<!--" + "x" * (MAX_MODEL_BYTES - size - 6) + "-->"  # one byte over
    big = _model(tmp_path, "thesis_planar4.wcrfx", decl, decl + pad)
    assert big.stat().st_size == MAX_MODEL_BYTES + 1
    _one_line_error(capsys, _import(tmp_path, wirex=big),
                    f"{MAX_MODEL_BYTES + 1} bytes, more than the {MAX_MODEL_BYTES} a WireX file may have")
    _nothing_written(tmp_path, big)
    big.write_text((INTEROP / "thesis_planar4.wcrfx").read_text().replace(decl, decl + pad.replace("x", "", 1)))
    assert big.stat().st_size == MAX_MODEL_BYTES  # at the limit: read, the same robot file as without the comment
    assert _import(tmp_path, wirex=big) == 0
    assert _import(tmp_path, wirex=INTEROP / "thesis_planar4.wcrfx", extra=["--out", str(tmp_path / "ref.yaml")]) == 0
    capsys.readouterr()
    body = lambda name: (tmp_path / name).read_text().split("\n", 1)[1]  # noqa: E731 (after the source line)
    assert body("out.yaml") == body("ref.yaml")


@pytest.mark.parametrize("fmt, which", [("caspr", 0), ("caspr", 1), ("wirex", 0)])
def test_import_refuses_to_write_over_its_own_input(tmp_path, capsys, fmt, which):
    """``import caspr B C --out B --force`` replaced its own input without a word."""
    inputs = ([_model(tmp_path, "planar_xy_bodies.xml"), _model(tmp_path, "planar_xy_cables.xml")] if fmt == "caspr"
              else [_model(tmp_path, "thesis_planar4.wcrfx")])
    before = [p.read_bytes() for p in inputs]
    (tmp_path / "link.xml").symlink_to(inputs[which].name)
    for out, shown in ((inputs[which], inputs[which]), (tmp_path / "link.xml", tmp_path / "link.xml")):
        rc = main(["import", fmt, *map(str, inputs), "--out", str(out), "--force"])
        label = ("BODIES.xml", "CABLES.xml")[which] if fmt == "caspr" else "FILE.wcrfx"
        _one_line_error(capsys, rc, f"--out: '{shown}' is the input {label}; write the robot file elsewhere")
    assert [p.read_bytes() for p in inputs] == before


@pytest.mark.parametrize("where", ["fsync", "write"])
def test_export_on_a_full_disk_is_one_line_and_leaves_nothing(tmp_path, capsys, monkeypatch, where):
    """The second file's write (or its fsync) fails with ENOSPC: no file, no .tmp, no folder."""
    import cdpr.interop.caspr as caspr_module

    real_fdopen, opened = os.fdopen, []

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    def fdopen(fd, *args, **kwargs):
        fh = real_fdopen(fd, *args, **kwargs)
        opened.append(fh)
        if len(opened) == 2:
            fh.write = full
        return fh

    if where == "fsync":
        monkeypatch.setattr(caspr_module.os, "fsync", full)
    else:
        monkeypatch.setattr(caspr_module.os, "fdopen", fdopen)
    rc = main(["export", "caspr", "--out", str(tmp_path / "new" / "model")])
    _one_line_error(capsys, rc, "cdpr export: error: No space left on device")
    assert list(tmp_path.iterdir()) == []


def _main_warnings_as_errors(argv):
    """``main(argv)`` with warnings raised as errors: a numpy warning printed on stderr is a second
    line (pytest's own warning capture would hide it)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return main(argv)


@pytest.mark.parametrize("argv, message", [
    (["validate", "--set", "cables.1.anchor=[1e308,0]", "--set", "cables.2.anchor=[-1e308,0]"],
     "cables.1.anchor: [1.e+308, 0.e+000] m is outside the accepted range"),
    (["validate", str(INTEROP.parents[2] / "examples" / "robots" / "planar_rigid_4.yaml"),
      "--set", "cables.1.anchor=[1e308,0]", "--set", "cables.2.anchor=[-1e308,0]"], "is outside the accepted range"),
    (["validate", SPATIAL, "--set", "platform.inertia=[[1e308,1e308,0],[-1e308,1e308,0],[0,0,1]]"],
     "platform.inertia: tensor must be symmetric"),
])
def test_far_values_are_refused_without_a_numpy_warning(capsys, argv, message):
    """Anchors at +-1e308: the coincident-anchor check's difference overflowed (numpy's
    RuntimeWarning on stderr before the one line); so did the inertia's symmetry check."""
    _one_line_error(capsys, _main_warnings_as_errors(argv), message)


@pytest.mark.parametrize("names, edits, message", [
    (("cogiro_bodies.xml", "cogiro_cables.xml"), [('<inertia ref="com">', '<inertia ref="joint">'), (
        "<com_location>-0.034 -0.013 0.264</com_location>", "<com_location>1e200 0 0</com_location>")],
     "platform.inertia: non-finite value"),
    (("cogiro_bodies.xml", "cogiro_cables.xml"), [('q_max="7.0 5.0 5.0', 'q_max="1e308 1e308 1e308'), (
        "<location>0.0 0.0 0.0</location>", "<location>1e308 1e308 1e308</location>")],
     "frame.max[0]: non-finite value inf m"),
    (("cogiro.wcrfx",), [('<base x="-7.175"', '<base x="1e308"'), ('<base x="-7.316"', '<base x="-1e308"')],
     "cables.1.anchor: [ 1.000e+308, -5.244e+000, 5.462e+000] m is outside the accepted range"),
])
def test_model_sums_beyond_the_float_range_are_one_line(tmp_path, capsys, names, edits, message):
    """Huge but finite numbers whose sums overflow (a far centre of mass moving the inertia from the
    joint, a joint range added to a far parent location, anchors at +-1e308 compared): one line
    naming the robot's field, no numpy warning."""
    inputs = [_model(tmp_path, n) for n in names]
    text = inputs[0].read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    inputs[0].write_text(text)
    argv = ["import", "caspr" if len(names) == 2 else "wirex", *map(str, inputs), "--out", str(tmp_path / "out.yaml")]
    _one_line_error(capsys, _main_warnings_as_errors(argv), message)
    _nothing_written(tmp_path, *inputs)


@pytest.mark.parametrize("existing", [False, True])
def test_export_whose_second_file_cannot_be_put_in_place_keeps_the_first_as_it_was(tmp_path, capsys, monkeypatch,
                                                                                   existing):
    """The bodies file was in place when the cables file's rename failed: half a model (with
    --force, a new bodies file beside the old cables file)."""
    import cdpr.interop.caspr as caspr_module

    out = tmp_path / "model"
    names = ["thesis-planar-4_bodies.xml", "thesis-planar-4_cables.xml"]
    if existing:
        out.mkdir()
        for n in names:
            (out / n).write_text(f"old {n}\n")
    real_replace, calls = os.replace, []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(28, "No space left on device", str(dst))
        return real_replace(src, dst)

    monkeypatch.setattr(caspr_module.os, "replace", replace)
    rc = main(["export", "caspr", "--out", str(out), "--force"])
    _one_line_error(capsys, rc, "No space left on device")
    if existing:
        assert sorted(p.name for p in out.iterdir()) == names
        assert [(out / n).read_text() for n in names] == [f"old {n}\n" for n in names]
    else:
        assert list(tmp_path.iterdir()) == []


def test_an_entity_expansion_bomb_is_refused_with_the_reason(tmp_path, capsys):
    """Ten levels of entities ten times each (10^11 bytes once expanded, 1.6 kB written): expat's
    amplification limit stops it; the line says why, not only where."""
    entities = '<!ENTITY a "' + "x" * 100 + '">' + "".join(
        f'<!ENTITY {chr(98 + i)} "' + f"&{chr(97 + i)};" * 10 + '">' for i in range(9))
    bomb = tmp_path / "bomb.wcrfx"
    bomb.write_text(f'<?xml version="1.0"?>\n<!DOCTYPE models [{entities}]>\n<models>&j;</models>\n')
    _one_line_error(capsys, _import(tmp_path, wirex=bomb),
                    "not valid XML (line 3, column 9: limit on input amplification factor (from DTD and entities) breached)")
    _nothing_written(tmp_path, bomb)


def test_the_hint_of_a_refused_cable_set_reads_the_files_once_and_tries_a_bounded_number(tmp_path, capsys,
                                                                                        monkeypatch):
    """Every other cable set was tried by importing the files again: a cables file of many small
    sets read itself once per set (the time grew with the square of its size)."""
    import cdpr.interop.caspr as caspr_module

    text = (INTEROP / "planar_xy_cables.xml").read_text()
    empty = "".join(f'<cable_set id="s{i}"/>' for i in range(150))
    cables = tmp_path / "many_cables.xml"
    cables.write_text(text.replace("</cables>", empty + "</cables>"))
    reads, real = [], caspr_module.read_xml
    monkeypatch.setattr(caspr_module, "read_xml", lambda *a: reads.append(a[0]) or real(*a))
    rc = main(["import", "caspr", str(INTEROP / "planar_xy_bodies.xml"), str(cables), "--cable-set", "s0",
               "--out", str(tmp_path / "out.yaml")])
    _one_line_error(capsys, rc, "cable_set 's0': no cables; the file's cable sets that import: 'basic' (choose one "
                    "with --cable-set) (of the first 100 other sets; the file has 150)")
    assert len(reads) == 2  # the bodies file and the cables file, once each
    _nothing_written(tmp_path, cables)


# ---------------------------------------------------------------------------- files left behind
STUDY = ("format: cdpr-design/1\nvary:\n  defaults.drum_radius: {min: 0.05, max: 0.15}\n"
         "objective: {kind: max-accel, region: {min: [2, 2], max: [3, 3], points: 2}, directions: 4}\n"
         "optimizer: {maxiter: 1, popsize: 2, seed: 3}\n")


def _names(folder):
    return sorted(p.name for p in folder.iterdir())


def _full_disk(monkeypatch, after: int = 0):
    """``os.fsync`` fails with ENOSPC from its call number ``after + 1`` on (as on a full disk)."""
    import errno

    calls = []
    real = os.fsync

    def fsync(fd):
        calls.append(fd)
        if len(calls) > after:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    return calls


def test_a_killed_writer_leaves_a_temporary_that_the_next_write_removes(tmp_path):
    """kill -9 in the middle of a streamed table leaves `.big.csv.<pid>.tmp`; the next write of
    big.csv deletes it (its writer holds no lock any more) and leaves a live writer's alone."""
    import fcntl
    import signal

    from cdpr.files import write_bytes

    big = tmp_path / "big.csv"
    big.write_text("old\n")
    code = ("import os, signal, sys\nfrom cdpr.files import write_bytes\n"
            "def rows():\n    yield b'a,b\\n' * 25000\n    os.kill(os.getpid(), signal.SIGKILL)\n    yield b'never'\n"
            f"write_bytes({str(big)!r}, rows())\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=120)
    assert p.returncode == -signal.SIGKILL, p.stderr
    left = [n for n in _names(tmp_path) if n != "big.csv"]
    assert len(left) == 1 and left[0].startswith(".big.csv.") and left[0].endswith(".tmp"), left
    assert (tmp_path / left[0]).stat().st_size == 100000 and big.read_text() == "old\n"
    live = tmp_path / ".big.csv.1.tmp"  # a temporary whose writer is still at work: locked
    live.write_bytes(b"partial")
    with open(live, "rb") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        write_bytes(big, b"new\n")
        assert _names(tmp_path) == [".big.csv.1.tmp", "big.csv"] and big.read_text() == "new\n"
    write_bytes(big, b"newer\n")  # its lock released: the writer is gone
    assert _names(tmp_path) == ["big.csv"] and big.read_text() == "newer\n"


def test_sweep_run_on_a_full_disk_leaves_no_results_file_and_keeps_an_old_one(tmp_path, capsys, monkeypatch):
    (tmp_path / "s.yaml").write_text(SWEEP)
    _full_disk(monkeypatch)
    rc = main(["sweep", "run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "r.jsonl"), "--quiet"])
    _one_line_error(capsys, rc, "r.jsonl: cannot write (No space left on device) after 0 of 1 cases")
    assert _names(tmp_path) == ["s.yaml"]  # it was left empty (or with its header only)
    monkeypatch.undo()
    old = tmp_path / "old.jsonl"
    old.write_bytes(RESULTS)
    _full_disk(monkeypatch)
    rc = main(["sweep", "run", str(tmp_path / "s.yaml"), "--out", str(old), "--quiet"])
    _one_line_error(capsys, rc, "No space left on device")
    assert old.read_bytes() == RESULTS  # the record that could not be synced is not kept
    monkeypatch.undo()
    assert main(["sweep", "run", str(tmp_path / "s.yaml"), "--out", str(old), "--quiet"]) == 0
    assert old.read_bytes().count(b"\n") == 2 and _names(tmp_path) == ["old.jsonl", "s.yaml"]


def test_design_log_force_keeps_the_old_log_until_the_new_run_has_a_generation(tmp_path, capsys, monkeypatch):
    """--force truncated the old log at the start: a run stopped (Ctrl-C, a full disk) before its
    first generation left an empty log. Now the old log stays until then, and nothing else is left."""
    import cdpr.studies.design as design

    study, log = tmp_path / "st.yaml", tmp_path / "d.jsonl"
    study.write_text(STUDY)
    log.write_text("old log\n")

    def interrupted(study, x):
        raise KeyboardInterrupt

    monkeypatch.setattr(design, "_evaluate", interrupted)
    assert main(["design", str(study), "--log", str(log), "--force", "--quiet"]) == 130
    capsys.readouterr()
    assert log.read_text() == "old log\n" and _names(tmp_path) == ["d.jsonl", "st.yaml"]
    monkeypatch.undo()
    _full_disk(monkeypatch)
    rc = main(["design", str(study), "--log", str(log), "--force", "--quiet"])
    _one_line_error(capsys, rc, "d.jsonl': cannot write (No space left on device)")
    assert log.read_text() == "old log\n" and _names(tmp_path) == ["d.jsonl", "st.yaml"]
    monkeypatch.undo()
    assert main(["design", str(study), "--log", str(log), "--force", "--quiet"]) == 0
    lines = log.read_text().splitlines()
    assert lines[0] == '{"format":"cdpr-design-log/1"}'
    assert [json.loads(line)["evaluation"] for line in lines[1:]] == list(range(len(lines) - 1)) and len(lines) > 2
    assert _names(tmp_path) == ["d.jsonl", "st.yaml"]


def test_design_log_killed_before_a_generation_keeps_the_old_log(tmp_path):
    """kill -9 during the first generation: the old log is intact, and the temporary left is
    removed by the next run writing that log."""
    import signal

    study, log = tmp_path / "st.yaml", tmp_path / "d.jsonl"
    study.write_text(STUDY)
    log.write_text("old log\n")
    code = ("import os, signal\nimport cdpr.studies.design as d\nfrom cdpr.cli import main\n"
            "d._evaluate = lambda study, x: os.kill(os.getpid(), signal.SIGKILL)\n"
            f"main(['design', {str(study)!r}, '--log', {str(log)!r}, '--force', '--quiet'])\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=120, env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == -signal.SIGKILL, p.stderr
    assert log.read_text() == "old log\n"
    assert main(["design", str(study), "--log", str(log), "--force", "--quiet"]) == 0
    assert _names(tmp_path) == ["d.jsonl", "st.yaml"] and log.read_text().startswith('{"format":"cdpr-design-log/1"}\n')


def test_design_log_replaces_a_symbolic_link_like_every_other_writer(tmp_path, capsys):
    study, target, link = tmp_path / "st.yaml", tmp_path / "target.jsonl", tmp_path / "link.jsonl"
    study.write_text(STUDY)
    target.write_text("not to be written through\n")
    link.symlink_to(target.name)
    assert main(["design", str(study), "--log", str(link), "--force", "--quiet"]) == 0
    capsys.readouterr()
    assert target.read_text() == "not to be written through\n"
    assert not link.is_symlink() and link.read_text().startswith('{"format":"cdpr-design-log/1"}\n')
    sweep = tmp_path / "merge.csv"  # the same for a table: the link replaced, its target kept
    sweep.symlink_to(target.name)
    (tmp_path / "r.jsonl").write_bytes(RESULTS)
    assert main(["sweep", "merge", str(tmp_path / "r.jsonl"), "--csv", str(sweep), "--force"]) == 0
    assert not sweep.is_symlink() and target.read_text() == "not to be written through\n"


def test_save_path_writes_whole_and_replaces_a_link(tmp_path):
    from cdpr.paths import load_path, save_path
    from cdpr.paths.kinds import Line

    target, link = tmp_path / "target.yaml", tmp_path / "p.yaml"
    target.write_text("mine\n")
    link.symlink_to(target.name)
    save_path(Line([1.0, 1.0], [2.0, 3.0]), link)
    assert target.read_text() == "mine\n" and not link.is_symlink()
    assert load_path(link).end.tolist() == [2.0, 3.0] and _names(tmp_path) == ["p.yaml", "target.yaml"]


@pytest.mark.parametrize("after", [0, 1])
def test_demo_on_a_full_disk_removes_the_folder_it_made(tmp_path, capsys, monkeypatch, after):
    """The folder the demo created was left empty (or with the files written before the disk
    filled); an existing folder keeps what was written, each file whole."""
    import cdpr.demo as demo

    real_fsync = os.fsync
    monkeypatch.setattr(demo, "_compute", lambda *a, **k: None)  # no computation: only the writing
    monkeypatch.setattr(demo, "_render_all", lambda ctx, prog: [{"png": b"png", "svg": b"svg"}])
    _full_disk(monkeypatch, after)
    out = tmp_path / "a" / "demo"
    rc = main(["demo", "--out", str(out), "--quiet"])
    _one_line_error(capsys, rc, "No space left on device")
    assert _names(tmp_path) == []
    (tmp_path / "mine").mkdir()
    monkeypatch.setattr(os, "fsync", real_fsync)
    _full_disk(monkeypatch, after)
    assert main(["demo", "--out", str(tmp_path / "mine"), "--quiet"]) == 2
    capsys.readouterr()
    stem = demo._figures.FIGURES[0].stem
    assert _names(tmp_path / "mine") == ([f"{stem}.png"] if after else [])
    if after:
        assert (tmp_path / "mine" / f"{stem}.png").read_bytes() == b"png"


@pytest.mark.parametrize("argv", [
    ["map", "--resolution", "2", "--out", "{}/m.png/"],
    ["map", "--resolution", "2", "--csv", "{}/m.csv/"],
    ["sweep", "run", "{}/s.yaml", "--out", "{}/r.jsonl/", "--quiet"],
])
def test_a_file_name_ending_in_a_slash_is_refused(tmp_path, capsys, argv):
    """`map --out m.png/` wrote m.png: a trailing slash names a folder."""
    (tmp_path / "s.yaml").write_text(SWEEP)
    rc = main([a.replace("{}", str(tmp_path)) for a in argv])
    _one_line_error(capsys, rc, "ends with '/', which names a folder")
    assert _names(tmp_path) == ["s.yaml"]


HUGE_PATHS = [
    ("type: line\nstart: [0.5, 0.5]\nend: [1e308, 1e308]\n", "end: [1e+308, 1e+308] m: magnitudes beyond 1e+06"),
    ("type: line\nstart: [-1e308, -1e308]\nend: [1e308, 1e308]\n", "start: [-1e+308, -1e+308] m: magnitudes beyond"),
    ("type: polyline\npoints: [[0.5, 0.5], [1e308, 1e308], [1, 1]]\n", "points.2: [1e+308, 1e+308] m: magnitudes"),
    ("type: spline\npoints: [[0.5, 0.5], [1e308, 1e308], [1, 1]]\n", "points.2: [1e+308, 1e+308] m: magnitudes"),
    ("type: arc\ncenter: [1, 1]\nradius: 1\nstart_angle: 0\nend_angle: 1e308\n", "end_angle: 1e+308 rad: magnitudes"),
    ("type: line\nstart: [1, 1]\nend: [2, 2]\norientations: [0, 1e308]\n", "orientations.2: 1e+308 rad: magnitudes"),
    ("type: segments\nsegments:\n  - {type: line, start: [1, 1], end: [2, 2]}\n  - {type: line, start: [2, 2], end: [2e6, 2]}\n",
     "segments.2.end: [2000000.0, 2] m: magnitudes beyond 1e+06"),
]


@pytest.mark.parametrize("body, message", HUGE_PATHS)
def test_path_files_with_huge_numbers_are_refused_in_one_line(tmp_path, capsys, body, message):
    """A line to 1e308 m was accepted (exit 0, the index all nan) after numpy's overflow warnings,
    a spline of it a traceback."""
    f = tmp_path / "p.yaml"
    f.write_text("format: cdpr-path/1\n" + body)
    _one_line_error(capsys, main(["index", "--path", str(f)]), f"--path {f}: {message}")


@pytest.mark.parametrize("where", ["path-file", "sweep"])
def test_huge_geometry_refusals_are_the_only_line_on_stderr(tmp_path, where):
    """Through the real script, so that numpy's RuntimeWarnings would show on stderr."""
    if where == "path-file":
        (tmp_path / "p.yaml").write_text("format: cdpr-path/1\n" + HUGE_PATHS[0][0])
        argv = ["index", "--path", "p.yaml"]
    else:
        (tmp_path / "s.yaml").write_text(SWEEP.replace("start: [1.5, 4]", "start: [1e308, 4]"))
        argv = ["sweep", "run", "s.yaml", "--out", "r.jsonl", "--quiet"]
    p = subprocess.run([sys.executable, "-m", "cdpr", *argv], cwd=tmp_path, capture_output=True, timeout=120,
                       env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == 2 and p.stderr.count(b"\n") == 1, p.stderr
    assert b"magnitudes beyond 1e+06 are not accepted" in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == [{"path-file": "p.yaml", "sweep": "s.yaml"}[where]]


def test_a_temporary_removed_before_its_writer_locks_it_is_made_again(tmp_path, monkeypatch):
    """Two runs writing one name: the cleaning of one may take the other's temporary between its
    creation and its lock; the writer then makes it again instead of failing at the rename."""
    from cdpr import files as _io

    real, calls = _io._lock, []

    def cleaner_first(fd):
        calls.append(fd)
        if len(calls) == 1:  # the other run's cleaner: it got the lock first and removed the file
            os.unlink(tmp_path / f".t.csv.{os.getpid()}.tmp")
        return real(fd)

    monkeypatch.setattr(_io, "_lock", cleaner_first)
    _io.write_bytes(tmp_path / "t.csv", b"a\n")
    assert len(calls) == 2 and (tmp_path / "t.csv").read_bytes() == b"a\n" and _names(tmp_path) == ["t.csv"]

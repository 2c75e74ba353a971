"""The immutable robot description.

A :class:`Robot` holds what does not change while the robot moves: the cable exit points on the
frame, the attachment points on the platform, drums, motors, limits, platform inertia and gravity.
It is validated once, on construction; every array is read-only, so a robot can be shared freely
and design sweeps use :func:`dataclasses.replace` (which validates again).

Bad values raise :class:`RobotError`, whose message names the field, the value and the unit.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Robot", "RobotError", "MOTION_TYPES", "MOTION_ALIASES", "RANGES"]

#: Motion types: name -> (space dimension d, rotational dof, platform is a rigid body)
MOTION_TYPES = {
    "planar-point": (2, 0, False),  # 2T
    "planar-rigid": (2, 1, True),  # 1R2T
    "spatial-point": (3, 0, False),  # 3T
    "spatial-rigid": (3, 3, True),  # 3R3T
}
#: The thesis / literature shorthands accepted for the motion type.
MOTION_ALIASES = {
    "2T": "planar-point",
    "1R2T": "planar-rigid",
    "3T": "spatial-point",
    "3R3T": "spatial-rigid",
}


#: Accepted magnitudes of the robot's values, SI: ``field -> (smallest, largest, unit)``; smallest
#: 0 means no lower bound (positions, tension_min: a tiny value is as good as zero there).
#: Far wider than any robot, narrow enough that the products the analyses form (I alpha, m a,
#: r tau, l^2) stay finite and normal in double precision.
RANGES = {
    "anchors": (0.0, 1e6, "m"),
    "attachments": (0.0, 1e6, "m"),
    "frame_min": (0.0, 1e6, "m"),
    "frame_max": (0.0, 1e6, "m"),
    "mass": (1e-12, 1e12, "kg"),
    "inertia": (1e-24, 1e12, "kg m^2"),
    "gravity": (0.0, 1e6, "m/s^2"),
    "drum_radius": (1e-9, 1e6, "m"),
    "drum_inertia": (1e-24, 1e12, "kg m^2"),
    "tension_min": (0.0, 1e12, "N"),
    "tension_max": (1e-12, 1e12, "N"),
    "torque_max": (1e-12, 1e12, "N m"),
    "speed_max": (1e-12, 1e12, "rad/s"),
    "cable_stiffness": (1e-12, 1e15, "N"),
    "cable_density": (0.0, 1e6, "kg/m"),
    "friction_coulomb": (0.0, 1e12, "N m"),
    "friction_viscous": (0.0, 1e12, "N m s/rad"),
}
#: The longest robot name [characters]: one line in every report and figure title.
MAX_NAME_LENGTH = 200
_ZERO_ALLOWED = {"drum_inertia"}  # massless drums (an ideal drive train)
_PER_CABLE = {"anchors", "attachments", "drum_radius", "drum_inertia", "tension_min", "tension_max", "torque_max",
              "speed_max", "cable_stiffness", "cable_density", "friction_coulomb", "friction_viscous"}
_FIELD = {"anchors": "anchor", "attachments": "attachment", "mass": "platform.mass", "inertia": "platform.inertia",
          "frame_min": "frame.min", "frame_max": "frame.max"}


class RobotError(ValueError):
    """An invalid robot description: the message names the field, value and unit."""


def _fmt(value) -> str:
    arr = np.asarray(value)
    if arr.ndim == 0:
        return f"{arr.item():g}" if np.issubdtype(arr.dtype, np.number) else repr(arr.item())
    # messages are one line: array2string puts the rows of a matrix on separate lines
    text = np.array2string(arr, separator=", ", max_line_width=1000, precision=6)
    return " ".join(text.split())


_SHOW_LEN = 120


def _shower():
    import reprlib

    r = reprlib.Repr()
    r.maxlevel, r.maxlist, r.maxtuple, r.maxdict, r.maxset = 3, 8, 8, 6, 6
    r.maxstring, r.maxlong, r.maxother = _SHOW_LEN, 40, _SHOW_LEN
    return r


_SHOWER = _shower()


def _show(value) -> str:
    """repr of a bad value on one line, at most 120 characters: messages are one line.

    The repr is bounded while it is built (:mod:`reprlib`: a few levels, a few items per list),
    so a huge or deeply nested value costs no more to show than a small one.
    """
    try:
        text = _SHOWER.repr(value)
    except Exception:  # a value whose repr fails: its type is enough
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= _SHOW_LEN else text[:_SHOW_LEN - 3] + "..."


def _near(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two points coincide within 1e-12 m in every coordinate (``np.allclose`` with
    ``rtol=0``, without its overflow warning for points near +-1e308, which are refused later by
    their range)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.all(np.abs(a - b) <= 1e-12))


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a




@dataclass(frozen=True, eq=False)
class Robot:
    r"""A cable-driven parallel robot.

    Parameters
    ----------
    motion : str
        ``'planar-point'`` (2T), ``'planar-rigid'`` (1R2T), ``'spatial-point'`` (3T) or
        ``'spatial-rigid'`` (3R3T).
    anchors : ndarray, shape (m, d)
        Cable exit points on the frame, world frame [m].
    mass : float
        Platform mass [kg].
    drum_radius : ndarray, shape (m,), optional
        Drum radius [m]. ``None`` (with ``drum_inertia``, ``torque_max`` and ``speed_max`` left
        out too): an ideal drive train without drums or motors, where the cable tensions are
        the actuated quantities and only their limits bind (``has_drums`` is then False;
        internally a unit transmission, ``r = 1 m``, ``I = 0``, so that the drum equation
        ``c = r tau`` holds with torques equal to tensions; torque outputs are undefined).
    drum_inertia : ndarray, shape (m,), optional
        Drum (plus motor rotor, seen at the drum) inertia about its axis [kg m^2], ``>= 0``;
        zero (massless drums) when ``None``.
    tension_min, tension_max : ndarray, shape (m,)
        Admissible cable tension range [N]; ``0 <= tension_min < tension_max``. Required.
    torque_max : ndarray, shape (m,), optional
        Motor torque limit [N m]; the torque must lie in ``[-torque_max, torque_max]``.
        ``inf`` (no torque limit) when ``None``, for every cable or some.
    speed_max : ndarray, shape (m,), optional
        Motor (drum) speed limit [rad/s]; the drum speed must lie in ``[-speed_max, speed_max]``.
        ``inf`` (no limit, as in the thesis) by default, for every cable or some.
    cable_stiffness : ndarray, shape (m,), optional
        Axial stiffness ``EA`` of each cable [N]: tension = EA (l - l0) / l0 for a cable of
        unstretched length ``l0`` stretched to ``l``. ``inf`` (rigid, as in the thesis) by default.
    cable_density : ndarray, shape (m,), optional
        Linear mass density of each cable [kg/m]; 0 (massless, as in the thesis) by default.
    friction_coulomb : ndarray, shape (m,), optional
        Coulomb friction torque of each drive train at the drum [N m], ``>= 0``; the motor torque
        is ``c = r tau + I alpha + f_v omega + f_c sign(omega)`` (any value in ``[-f_c, f_c]``
        at rest). 0 (no friction, as in the thesis) by default.
    friction_viscous : ndarray, shape (m,), optional
        Viscous friction coefficient of each drive train at the drum [N m s/rad], ``>= 0``;
        0 by default.
    attachments : ndarray, shape (m, d), optional
        Cable attachment points on the platform, relative to its centre of mass, in the platform
        frame [m]. Zero for point platforms (the default).
    inertia : ndarray, shape (r, r), optional
        Platform inertia tensor about its centre of mass, platform frame [kg m^2]; ``r = 1``
        (planar, about z) or ``r = 3`` (spatial). Rigid bodies only.
    gravity : ndarray, shape (d,), optional
        Gravity acceleration, world frame [m/s^2]; zero by default, as in the thesis.
    cable_names : tuple of str, optional
        One name per cable, used in messages, legends and tables; ``'1'..'m'`` by default.
    frame_min, frame_max : ndarray, shape (d,), optional
        The box the platform must stay in [m]; by default the bounding box of the anchors.
    name : str
        A label for reports.
    plane : str, optional
        Planar robots: the world axes of the plane of motion, ``'xy'`` (the default), ``'xz'`` or
        ``'yz'``; the positions' two coordinates are along them, in that order. Only labels
        (figures, tables, messages) and the CASPR export's joint depend on it: the analyses work
        in the plane's own coordinates. Spatial robots: ``'xyz'`` (the only value).
    has_drums : bool, optional
        Whether the cables are wound on drums driven by motors; by default True exactly when
        ``drum_radius`` is given. False: the ideal drive train above. It is kept by
        :meth:`replace`: give drums to such a robot with ``replace(drum_radius=..., has_drums=True)``.

    Examples
    --------
    A planar point platform on four cables from the corners of a 5 m square; a per-cable value
    given once holds for every cable:

    >>> from cdpr import Robot
    >>> robot = Robot(motion="planar-point", anchors=[[0, 0], [5, 0], [5, 5], [0, 5]], mass=0.08,
    ...               drum_radius=0.1, drum_inertia=5e-4, tension_min=0.1, tension_max=0.5,
    ...               torque_max=0.3)
    >>> robot.m, robot.n, robot.shorthand
    (4, 2, '2T')
    >>> robot.tension_max.tolist()
    [0.5, 0.5, 0.5, 0.5]
    >>> robot.frame_max.tolist()
    [5.0, 5.0]

    Bad values raise :class:`RobotError`, naming the field, the value and the unit:

    >>> robot.replace(mass=-1.0)
    Traceback (most recent call last):
    ...
    cdpr.robot.RobotError: platform.mass: must be > 0 kg, got -1 kg
    """

    motion: str
    anchors: np.ndarray
    mass: float
    drum_radius: np.ndarray | None = None
    drum_inertia: np.ndarray | None = None
    tension_min: np.ndarray | None = None
    tension_max: np.ndarray | None = None
    torque_max: np.ndarray | None = None
    speed_max: np.ndarray | None = None
    cable_stiffness: np.ndarray | None = None
    cable_density: np.ndarray | None = None
    friction_coulomb: np.ndarray | None = None
    friction_viscous: np.ndarray | None = None
    attachments: np.ndarray | None = None
    inertia: np.ndarray | None = None
    gravity: np.ndarray | None = None
    cable_names: tuple = ()
    frame_min: np.ndarray | None = None
    frame_max: np.ndarray | None = None
    name: str = "robot"
    plane: str | None = None
    description: str = field(default="", compare=False)
    has_drums: bool | None = None

    # ------------------------------------------------------------------ validation
    def __post_init__(self):
        motion = MOTION_ALIASES.get(self.motion, self.motion) if isinstance(self.motion, str) else None
        if motion not in MOTION_TYPES:
            raise RobotError(
                f"motion: unknown motion type {_show(self.motion)}; expected one of "
                + ", ".join(f"{k} ({a})" for a, k in MOTION_ALIASES.items())
            )
        d, r, rigid = MOTION_TYPES[motion]
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass)
        set_("motion", motion)

        anchors = self._matrix("anchors", self.anchors, d, "m")
        m = anchors.shape[0]
        n = d + r
        if m < n:
            raise RobotError(
                f"cables: {m} cables for a {motion} platform with {n} degrees of freedom; "
                f"at least {n} are needed"
            )
        given = self.cable_names
        if given is None or (isinstance(given, (tuple, list)) and len(given) == 0):
            names = tuple(str(i + 1) for i in range(m))
        elif (isinstance(given, (tuple, list)) or (isinstance(given, np.ndarray) and given.ndim == 1)) and all(
            isinstance(s, (str, int, np.integer)) and not isinstance(s, (bool, np.bool_)) for s in given
        ):
            names = tuple(str(s) for s in given)
        else:
            raise RobotError(f"cable_names: expected a sequence of strings, got {_show(given)}")
        if len(names) != m:
            raise RobotError(f"cable_names: {len(names)} names for {m} cables")
        if len(set(names)) != m:
            raise RobotError(f"cable_names: names must be unique, got {list(names)}")
        set_("cable_names", names)

        for i in range(m):
            for j in range(i + 1, m):
                same_anchor = _near(anchors[i], anchors[j])
                if same_anchor and not rigid:
                    raise RobotError(
                        f"cables.{names[j]}.anchor: coincides with cables.{names[i]}.anchor "
                        f"at {_fmt(anchors[i])} m"
                    )
        set_("anchors", _readonly(anchors))

        if rigid:
            if self.attachments is None:
                raise RobotError(f"cables.*.attachment: missing; a {motion} platform needs one per cable [m]")
            att = self._matrix("attachments", self.attachments, d, "m", rows=m)
            for i in range(m):
                for j in range(i + 1, m):
                    if _near(anchors[i], anchors[j]) and _near(att[i], att[j]):
                        raise RobotError(
                            f"cables.{names[j]}: anchor and attachment both coincide with "
                            f"cables.{names[i]} ({_fmt(anchors[i])} m, {_fmt(att[i])} m)"
                        )
        else:
            if self.attachments is not None and np.any(np.asarray(self.attachments, float) != 0):
                raise RobotError(
                    f"cables.*.attachment: a {motion} platform is a point; attachments must be "
                    "zero or absent (use a '-rigid' motion type for a body)"
                )
            att = np.zeros((m, d))
        set_("attachments", _readonly(att))

        mass = self._scalar("platform.mass", self.mass, "kg")
        if not mass > 0:
            raise RobotError(f"platform.mass: must be > 0 kg, got {_fmt(mass)} kg")
        set_("mass", mass)

        if rigid:
            if self.inertia is None:
                raise RobotError(f"platform.inertia: missing; a {motion} platform needs it [kg m^2]")
            J = np.asarray(self.inertia, dtype=float) if _numeric(self.inertia) else None
            if J is None:
                raise RobotError(f"platform.inertia: not numeric: {_show(self.inertia)} [kg m^2]")
            if r == 1:
                J = J.reshape(-1)
                if J.size != 1:
                    raise RobotError(f"platform.inertia: a planar body needs one value Izz [kg m^2], got {J.size}")
                J = J.reshape(1, 1)
            else:
                if J.shape == (3,):
                    J = np.diag(J)
                elif J.shape != (3, 3):
                    raise RobotError(
                        f"platform.inertia: expected 3 principal values or a 3x3 tensor [kg m^2], "
                        f"got shape {J.shape}"
                    )
            if not np.all(np.isfinite(J)):
                raise RobotError(f"platform.inertia: non-finite value {_fmt(J)} kg m^2")
            with np.errstate(over="ignore", invalid="ignore"):  # J - J.T of entries near 1e308: inf, not symmetric
                symmetric = np.allclose(J, J.T, rtol=1e-12, atol=1e-15)
            if not symmetric:
                raise RobotError(f"platform.inertia: tensor must be symmetric, got {_fmt(J)} kg m^2")
            smallest = float(np.linalg.eigvalsh(J).min())
            if smallest <= 0:
                raise RobotError(
                    f"platform.inertia: must be positive definite (> 0), got {_fmt(J)} kg m^2 "
                    f"(smallest principal value {smallest:g} kg m^2)"
                )
            set_("inertia", _readonly(J))
        else:
            if self.inertia is not None:
                raise RobotError(f"platform.inertia: a {motion} platform is a point and has no inertia tensor")
            set_("inertia", None)

        if self.gravity is None:
            g = np.zeros(d)
        else:
            g = self._vector("gravity", self.gravity, d, "m/s^2")
        set_("gravity", _readonly(g))

        per = {
            "tension_min": self._per_cable("tension_min", self.tension_min, m, "N", names),
            "tension_max": self._per_cable("tension_max", self.tension_max, m, "N", names),
        }
        for i, nm in enumerate(names):
            if per["tension_min"][i] < 0:
                raise RobotError(f"cables.{nm}.tension_min: must be >= 0 N, got {_fmt(per['tension_min'][i])} N")
            if not per["tension_min"][i] < per["tension_max"][i]:
                raise RobotError(
                    f"cables.{nm}.tension_max: must exceed tension_min = {_fmt(per['tension_min'][i])} N, "
                    f"got {_fmt(per['tension_max'][i])} N"
                )
        per.update(self._drive_train(m, names))
        for key, val in per.items():
            set_(key, _readonly(val))
        set_("cable_stiffness", _readonly(self._cable_property(
            "cable_stiffness", self.cable_stiffness, m, names, "N", np.inf, positive=True)))
        set_("cable_density", _readonly(self._cable_property(
            "cable_density", self.cable_density, m, names, "kg/m", 0.0, positive=False)))
        set_("friction_coulomb", _readonly(self._cable_property(
            "friction_coulomb", self.friction_coulomb, m, names, "N m", 0.0, positive=False, omitted="no friction")))
        set_("friction_viscous", _readonly(self._cable_property(
            "friction_viscous", self.friction_viscous, m, names, "N m s/rad", 0.0, positive=False,
            omitted="no friction")))

        lo = anchors.min(axis=0) if self.frame_min is None else self._vector("frame.min", self.frame_min, d, "m")
        hi = anchors.max(axis=0) if self.frame_max is None else self._vector("frame.max", self.frame_max, d, "m")
        if np.any(hi < lo):
            raise RobotError(f"frame.max: must be >= frame.min = {_fmt(lo)} m, got {_fmt(hi)} m")
        set_("frame_min", _readonly(lo))
        set_("frame_max", _readonly(hi))
        planes = ("xyz",) if d == 3 else ("xy", "xz", "yz")
        plane = planes[0] if self.plane is None else self.plane
        if plane not in planes:
            raise RobotError(f"plane: expected {' or '.join(repr(p) for p in planes)} for a {self.motion} robot, "
                             f"got {_show(self.plane)}")
        set_("plane", plane)
        set_("name", self._text("name", self.name, one_line=True))
        set_("description", self._text("description", self.description, one_line=False))
        self._check_ranges()

    def _check_ranges(self):
        """Refuse values outside :data:`RANGES`: finite but extreme values (1e-320, 1e308) overflow
        or vanish in the products the analyses form, and the LPs would get inf or NaN."""
        names = self.cable_names
        for key, (lo, hi, unit) in RANGES.items():
            value = getattr(self, key)
            if value is None:
                continue
            a = np.abs(np.asarray(value, dtype=float))
            bad = (a > hi) | ((a < lo) & (a != 0 if key in _ZERO_ALLOWED else True))
            if key in ("speed_max", "torque_max", "cable_stiffness"):  # inf: no limit, a rigid cable
                bad &= ~np.isinf(a)
            if key == "inertia":  # a tensor: its size and its smallest principal value
                w = np.linalg.eigvalsh(np.asarray(value, dtype=float))
                bad = np.array([a.max() > hi or w.min() < lo])
            if not bad.any():
                continue
            if key in _PER_CABLE:
                i = int(np.flatnonzero(bad.reshape(len(names), -1).any(axis=1))[0])
                where, shown = f"cables.{names[i]}.{_FIELD.get(key, key)}", _fmt(np.asarray(value)[i])
            else:
                where, shown = _FIELD.get(key, key), _fmt(value)
            raise RobotError(f"{where}: {shown} {unit} is outside the accepted range: magnitudes "
                             + (f"up to {hi:g} {unit}" if lo == 0 else f"from {lo:g} to {hi:g} {unit}")
                             + (" (or 0)" if key in _ZERO_ALLOWED and lo > 0 else ""))

    # helpers ----------------------------------------------------------------------
    @staticmethod
    def _text(key, value, one_line: bool) -> str:
        """``value`` as text that every output can carry: no lone surrogates (they cannot be written
        as UTF-8, so a command failed after printing half its report), and for the name one
        printable line of at most :data:`MAX_NAME_LENGTH` characters."""
        text = str(value)
        bad = next((i for i, ch in enumerate(text) if "\ud800" <= ch <= "\udfff"), None)
        if bad is not None:
            raise RobotError(f"{key}: character {bad + 1} is U+{ord(text[bad]):04X}, a lone surrogate, not text "
                             f"(got {_show(text)})")
        if one_line and (len(text) > MAX_NAME_LENGTH or not text.isprintable()):
            raise RobotError(f"{key}: expected one printable line of at most {MAX_NAME_LENGTH} characters, got {_show(text)}")
        return text

    @staticmethod
    def _scalar(name, value, unit) -> float:
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e308:
            raise RobotError(f"{name}: number too large ({len(str(abs(value)))} digits) [{unit}]")
        if isinstance(value, bool) or not _numeric(value) or np.ndim(value) != 0:
            raise RobotError(f"{name}: expected a number [{unit}], got {_show(value)}")
        v = float(value)
        if not math.isfinite(v):
            raise RobotError(f"{name}: non-finite value {v} {unit}")
        return v

    @staticmethod
    def _vector(name, value, size, unit) -> np.ndarray:
        if not _numeric(value):
            raise RobotError(f"{name}: expected {size} numbers [{unit}], got {_show(value)}")
        v = np.asarray(value, dtype=float)
        if v.shape != (size,):
            raise RobotError(f"{name}: expected {size} numbers [{unit}], got {v.size} ({_fmt(v)})")
        if not np.all(np.isfinite(v)):
            raise RobotError(f"{name}: non-finite value {_fmt(v)} {unit}")
        return v

    @staticmethod
    def _matrix(name, value, cols, unit, rows=None) -> np.ndarray:
        if not _numeric(value):
            raise RobotError(f"{name}: expected rows of {cols} numbers [{unit}], got {_show(value)}")
        a = np.asarray(value, dtype=float)
        if a.ndim != 2 or a.shape[1] != cols or (rows is not None and a.shape[0] != rows):
            want = f"({rows}, {cols})" if rows is not None else f"(m, {cols})"
            raise RobotError(f"{name}: expected shape {want} [{unit}], got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise RobotError(f"{name}: non-finite value {_fmt(a)} {unit}")
        return a

    @staticmethod
    def _cable_values(name, value, m, unit) -> np.ndarray:
        """One number per cable from a number or m numbers (shape checked, not the values)."""
        if not _numeric(value):
            raise RobotError(f"cables.*.{name}: expected a number [{unit}], got {_show(value)}")
        v = np.asarray(value, dtype=float)
        if v.ndim == 0:
            v = np.full(m, float(v))
        if v.shape != (m,):
            raise RobotError(f"cables.*.{name}: expected {m} values [{unit}], got shape {v.shape}")
        return v

    @classmethod
    def _per_cable(cls, name, value, m, unit, names) -> np.ndarray:
        if value is None:
            raise RobotError(f"cables.*.{name}: missing [{unit}]")
        v = cls._cable_values(name, value, m, unit)
        bad = ~np.isfinite(v)
        if bad.any():
            i = int(np.argmax(bad))
            raise RobotError(f"cables.{names[i]}.{name}: non-finite value {v[i]} {unit}")
        return v

    def _drive_train(self, m, names) -> dict:
        """Drum radius, drum inertia, torque and speed limits, and whether there are drums."""
        drums = self.has_drums
        if drums is None:
            drums = self.drum_radius is not None
        elif not isinstance(drums, (bool, np.bool_)):
            raise RobotError(f"has_drums: expected true or false, got {_show(drums)}")
        drums = bool(drums)
        object.__setattr__(self, "has_drums", drums)
        if not drums:
            # an ideal drive train: a unit transmission without inertia, limits or speed caps
            ones = np.ones(m)
            for key, value, ideal, unit in (
                ("drum_radius", self.drum_radius, 1.0, "m"),
                ("drum_inertia", self.drum_inertia, 0.0, "kg m^2"),
                ("torque_max", self.torque_max, np.inf, "N m"),
                ("speed_max", self.speed_max, np.inf, "rad/s"),
            ):
                if value is not None and not np.array_equal(self._cable_values(key, value, m, unit), ideal * ones):
                    raise RobotError(
                        f"cables.*.{key}: given for a robot without drums (no drum_radius); "
                        "give drum_radius too, or leave the drive train out"
                    )
            return {"drum_radius": ones, "drum_inertia": np.zeros(m), "torque_max": np.full(m, np.inf),
                    "speed_max": np.full(m, np.inf)}
        if self.drum_radius is None:
            raise RobotError("cables.*.drum_radius: missing [m] (has_drums is true)")
        r = self._per_cable("drum_radius", self.drum_radius, m, "m", names)
        I = np.zeros(m) if self.drum_inertia is None else self._per_cable("drum_inertia", self.drum_inertia, m, "kg m^2", names)
        if self.torque_max is None:
            cmax = np.full(m, np.inf)
        else:
            cmax = self._cable_values("torque_max", self.torque_max, m, "N m")
        for i, nm in enumerate(names):
            if not r[i] > 0:
                raise RobotError(f"cables.{nm}.drum_radius: must be > 0 m, got {_fmt(r[i])} m")
            if not I[i] >= 0:
                raise RobotError(f"cables.{nm}.drum_inertia: must be >= 0 kg m^2, got {_fmt(I[i])} kg m^2")
            if not cmax[i] > 0:  # NaN and -inf too; +inf is no limit
                raise RobotError(f"cables.{nm}.torque_max: must be > 0 N m, got {_fmt(cmax[i])} N m")
        return {"drum_radius": r, "drum_inertia": I, "torque_max": cmax,
                "speed_max": self._speed_limits(self.speed_max, m, names)}

    @classmethod
    def _speed_limits(cls, value, m, names) -> np.ndarray:
        """Motor speed limits [rad/s]: > 0, ``inf`` meaning none (the default)."""
        if value is None:
            return np.full(m, np.inf)
        v = cls._cable_values("speed_max", value, m, "rad/s")
        for i, nm in enumerate(names):
            if not v[i] > 0:  # NaN and -inf too
                raise RobotError(f"cables.{nm}.speed_max: must be > 0 rad/s (or omitted: no limit), got {_fmt(v[i])} rad/s")
        return v

    @classmethod
    def _cable_property(cls, key, value, m, names, unit, default, positive, omitted="massless") -> np.ndarray:
        """An optional per-cable property: ``default`` when omitted; > 0 (``inf`` allowed) or >= 0 (finite)."""
        if value is None:
            return np.full(m, default)
        v = cls._cable_values(key, value, m, unit)
        for i, nm in enumerate(names):
            ok = v[i] > 0 if positive else (np.isfinite(v[i]) and v[i] >= 0)
            if not ok:
                rule = "> 0 N (or omitted: rigid)" if positive else f">= 0 {unit} and finite (or omitted: {omitted})"
                raise RobotError(f"cables.{nm}.{key}: must be {rule}, got {_fmt(v[i])} {unit}")
        return v

    @property
    def is_elastic(self) -> bool:
        """True when some cable has a finite axial stiffness."""
        return bool(np.any(np.isfinite(self.cable_stiffness)))

    @property
    def has_cable_mass(self) -> bool:
        """True when some cable has a non-zero mass density."""
        return bool(np.any(self.cable_density > 0))

    @property
    def has_torque_limits(self) -> bool:
        """True when some motor has a finite torque limit."""
        return bool(np.any(np.isfinite(self.torque_max)))

    @property
    def has_drum_inertia(self) -> bool:
        """True when some drum has a non-zero inertia."""
        return bool(np.any(self.drum_inertia > 0))

    @property
    def ideal_drive(self) -> bool:
        """True when only the tension limits bind: no drum inertia, torque or speed limits, no friction."""
        return not (self.has_drum_inertia or self.has_torque_limits or self.has_speed_limits or self.has_friction)

    @property
    def has_friction(self) -> bool:
        """True when some drive train has Coulomb or viscous friction."""
        return bool(np.any(self.friction_coulomb > 0) or np.any(self.friction_viscous > 0))

    def require_frictionless(self, analysis: str) -> None:
        """Raise :class:`RobotError` when the robot has friction and ``analysis`` does not model it
        (so that it never returns a result that friction would make optimistic)."""
        if not self.has_friction:
            return
        for key, unit in (("friction_coulomb", "N m"), ("friction_viscous", "N m s/rad")):
            v = getattr(self, key)
            if np.any(v > 0):
                i = int(np.argmax(v > 0))
                raise RobotError(
                    f"cables.{self.cable_names[i]}.{key}: {_fmt(v[i])} {unit}, but {analysis}: friction is not modelled there "
                    "yet (the index, the acceleration trade-off, the law check, the time-optimal motion, inverse "
                    "dynamics and the simulation model it); set it to 0 for this analysis")

    @property
    def has_speed_limits(self) -> bool:
        """True when some motor has a finite speed limit."""
        return bool(np.any(np.isfinite(self.speed_max)))

    # ------------------------------------------------------------------ derived sizes
    @property
    def m(self) -> int:
        """Number of cables."""
        return self.anchors.shape[0]

    @property
    def d(self) -> int:
        """Dimension of the space the platform moves in (2 or 3)."""
        return MOTION_TYPES[self.motion][0]

    @property
    def rotational_dof(self) -> int:
        """Number of rotational degrees of freedom (0, 1 or 3)."""
        return MOTION_TYPES[self.motion][1]

    @property
    def n(self) -> int:
        """Degrees of freedom of the platform (rows of the structure matrix)."""
        return self.d + self.rotational_dof

    @property
    def is_rigid(self) -> bool:
        """True for a rigid-body platform, False for a point."""
        return MOTION_TYPES[self.motion][2]

    @property
    def is_planar(self) -> bool:
        return self.d == 2

    @property
    def axis_names(self) -> str:
        """The world axes the position coordinates are along: :attr:`plane` (``'xyz'`` in space;
        ``'xy'``, ``'xz'`` or ``'yz'`` in the plane, as a CASPR model's joint ``P_XZ``,
        ``PLANAR_XZ`` or ``PLANAR_YZ`` imports)."""
        return self.plane

    @property
    def shorthand(self) -> str:
        """The literature's name of the motion type (2T, 1R2T, 3T, 3R3T)."""
        return {v: k for k, v in MOTION_ALIASES.items()}[self.motion]

    @property
    def pose_coordinates(self) -> tuple:
        """Name and unit of each pose coordinate, length ``n``: ``x, y[, z]`` [m], then ``phi``
        [rad] (planar rigid body) or the rotation vector ``rx, ry, rz`` [rad] (spatial rigid body).

        Examples
        --------
        >>> import cdpr
        >>> cdpr.load_robot().pose_coordinates
        (('x', 'm'), ('y', 'm'))
        """
        position = tuple((c, "m") for c in self.plane)
        angles = {0: (), 1: ("phi",), 3: ("rx", "ry", "rz")}[self.rotational_dof]
        return position + tuple((a, "rad") for a in angles)

    @property
    def pose_size(self) -> int:
        """Length of a pose vector: position (d) plus orientation parameters (0, 1 or 3)."""
        return self.n

    def replace(self, **changes) -> "Robot":
        """A copy with some fields changed (validated again).

        Examples
        --------
        >>> import cdpr
        >>> robot = cdpr.load_robot()
        >>> robot.replace(mass=0.1).mass
        0.1
        """
        return dataclasses.replace(self, **changes)

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r}, motion={self.motion!r}, m={self.m}, n={self.n}, mass={self.mass:g} kg)"


def _numeric(value) -> bool:
    try:
        arr = np.asarray(value)
    except Exception:
        return False
    if arr.dtype == object:
        # only real numbers: numpy would turn None into nan and drop an imaginary part
        return all(
            isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_)) and _fits_float(x) for x in arr.flat
        )
    return np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)


def _fits_float(x) -> bool:
    try:
        float(x)
    except OverflowError:  # an int beyond the float range
        return False
    return True

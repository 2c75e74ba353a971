r"""The elastic platform over the workspace and along a motion.

:func:`stiffness_map` puts the lowest natural frequency (and the stiffness along a direction) on
the grid of :func:`cdpr.workspace.map_grid`, each cell with the tensions of a named distribution
method at rest. :func:`motion_frequencies` follows a motion law: the lowest natural frequency
with the tensions the motion needs, against time, and the share of the motion's acceleration
spectrum that lies at or above it — the number a designer uses to choose a law's duration.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..dynamics import gravity_wrench
from ..robot import Robot
from .stiffness import _require_elastic, natural_frequencies, stiffness_matrix

__all__ = ["ELASTIC_QUANTITIES", "stiffness_map", "MotionFrequencies", "motion_frequencies"]

#: Quantities of a stiffness map: name -> (description, unit).
ELASTIC_QUANTITIES = {
    "frequency": ("lowest natural frequency, drums locked", "Hz"),
    "stiffness": ("translational stiffness along d, d^T K d", "N/m"),
}


def _lowest(freq: np.ndarray) -> float:
    f = freq[np.isfinite(freq) & (freq > 0)]
    return float(f[0]) if f.size else float("nan")


def stiffness_map(robot: Robot, direction=None, *, resolution=50, x_range=None, y_range=None, plane: str = "xy",
                  level=None, orientation=None, method: str = "lp", drums: str = "locked", solver: str | None = None):
    """Lowest natural frequency (and stiffness along ``direction``) on a grid of the workspace.

    Parameters
    ----------
    robot : Robot
        With ``cable_stiffness`` for every cable.
    direction : array_like, shape (d,), optional
        Direction of the stiffness ``d^T K_tt d`` [N/m] (translational block); none: frequency only.
    resolution, x_range, y_range, plane, level
        The grid (:func:`cdpr.workspace.map_grid`).
    orientation : array_like, optional
        Fixed orientation of a rigid platform [rad].
    method : str
        Tension distribution at rest (:func:`cdpr.tensions.distribute_tensions`).
    drums : {'locked', 'free'}
        Which eigenproblem gives the frequency (:func:`natural_frequencies`).
    solver : str, optional
        LP backend of the distribution.

    Returns
    -------
    cdpr.workspace.WorkspaceMap
        Quantities ``frequency`` [Hz] and, with a direction, ``stiffness`` [N/m]; a cell without
        admissible tensions has status ``'infeasible'`` and NaN values.
    """
    from ..kinematics import default_pose
    from ..solvers import DEFAULT_SOLVER
    from ..tensions import distribute_tensions
    from ..workspace import WorkspaceMap, map_grid

    _require_elastic(robot)
    x, y, xe, ye, P, third = map_grid(robot, resolution, x_range, y_range, plane, level)
    ny, nx = P.shape[:2]
    flat = P.reshape(-1, robot.d)
    t0 = time.perf_counter()
    poses = np.array([default_pose(robot, p) for p in flat])
    if orientation is not None and robot.is_rigid:
        poses[:, robot.d:] = np.asarray(orientation, dtype=float).reshape(-1)
    d = None
    if direction is not None:
        d = np.asarray(direction, dtype=float).reshape(-1)
        if d.size != robot.d or not np.linalg.norm(d) > 0:
            raise ValueError(f"direction: expected {robot.d} components, not all zero, got {d.tolist()}")
        d = d / np.linalg.norm(d)
    res = distribute_tensions(robot, poses, -gravity_wrench(robot), method=method, solver=solver)
    N = flat.shape[0]
    freq = np.full(N, np.nan)
    stiff = np.full(N, np.nan)
    for k in np.flatnonzero(res.ok):
        f, _, _ = natural_frequencies(robot, poses[k], res.tension[k], drums)
        freq[k] = _lowest(f)
        if d is not None:
            K = stiffness_matrix(robot, poses[k], res.tension[k])
            stiff[k] = float(d @ K[: robot.d, : robot.d] @ d)
    values = {"frequency": freq.reshape(ny, nx)}
    if d is not None:
        values["stiffness"] = stiff.reshape(ny, nx)
    return WorkspaceMap(
        robot=robot, plane=plane, x=x, y=y, x_edges=xe, y_edges=ye, positions=P,
        status=np.asarray(res.status, dtype=str).reshape(ny, nx), values=values,
        units={q: ELASTIC_QUANTITIES[q][1] for q in values}, direction=d, directions=None, level=third,
        model=f"elastic ({method} tensions, drums {drums})", solver=solver or DEFAULT_SOLVER,
        orientation=None if orientation is None else np.asarray(orientation, float),
        compute_seconds=time.perf_counter() - t0,
    )


@dataclass(frozen=True)
class MotionFrequencies:
    """The lowest natural frequency along a motion against the motion's spectral content.

    Attributes
    ----------
    time : ndarray, shape (K,)
        [s].
    frequency : ndarray, shape (K,)
        Lowest natural frequency with the motion's tensions, drums locked [Hz] (NaN where inverse
        dynamics has no admissible tensions).
    spectrum_frequency : ndarray, shape (F,)
        Frequencies of the acceleration spectrum [Hz].
    spectrum : ndarray, shape (F,)
        Amplitude spectrum of the platform acceleration (all components) [m/s^2 s].
    content_frequency : float
        Frequency below which ``content`` of the spectrum's energy lies [Hz].
    content : float
        The energy share that defines :attr:`content_frequency` (0.99 by default).
    ratio : float
        ``content_frequency / min(frequency)``: well below 1 means the law does not excite the
        cables' vibration.
    energy_above : float
        Share of the acceleration's spectral energy at or above ``min(frequency)``.
    """

    time: np.ndarray
    frequency: np.ndarray
    spectrum_frequency: np.ndarray
    spectrum: np.ndarray
    content_frequency: float
    content: float
    ratio: float
    energy_above: float

    def plot(self, ax=None):
        """Lowest natural frequency against time, with the content frequency; returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        ax.plot(self.time, self.frequency, label="lowest natural frequency (drums locked)")
        ax.axhline(self.content_frequency, ls="--", color="k",
                   label=f"{100 * self.content:g} % of the law's acceleration spectrum below")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("frequency [Hz]")
        ax.set_title(f"spectral ratio {self.ratio:.3g}")
        ax.legend(fontsize=8)
        return ax


def motion_frequencies(robot: Robot, path, law, *, samples: int = 201, method: str = "thesis",
                       content: float = 0.99, solver: str | None = None) -> MotionFrequencies:
    """Lowest natural frequency along a motion law and the share of its spectrum above it.

    Parameters
    ----------
    robot : Robot
        With ``cable_stiffness`` for every cable.
    path, law
        The motion (:func:`cdpr.trajectory.law_states`).
    samples : int
        Times over ``[0, law.duration]``; the spectrum is the FFT of the acceleration at these
        samples, zero-padded eightfold (the motion is rest to rest).
    method : str
        Inverse dynamics method for the tensions along the motion.
    content : float
        Energy share of :attr:`MotionFrequencies.content_frequency`.
    solver : str, optional

    Returns
    -------
    MotionFrequencies
    """
    from ..tensions import inverse_dynamics
    from ..trajectory import law_states

    _require_elastic(robot)
    if not 0 < content < 1:
        raise ValueError(f"content: an energy share in (0, 1), got {content!r}")
    t = np.linspace(0.0, float(law.duration), int(samples))
    q, v, a = law_states(robot, path, law, t)
    inv = inverse_dynamics(robot, q, v, a, method=method, solver=solver)
    freq = np.full(t.size, np.nan)
    for k in np.flatnonzero(inv.status == "ok"):
        f, _, _ = natural_frequencies(robot, q[k], inv.tension[k])
        freq[k] = _lowest(f)
    dt = t[1] - t[0]
    nfft = 8 * t.size
    spec = np.sqrt(np.sum(np.abs(np.fft.rfft(a, n=nfft, axis=0)) ** 2, axis=1)) * dt
    fs = np.fft.rfftfreq(nfft, dt)
    energy = np.cumsum(spec**2)
    energy = energy / energy[-1] if energy[-1] > 0 else energy
    f_content = float(fs[np.searchsorted(energy, content)])
    f_low = float(np.nanmin(freq)) if np.isfinite(freq).any() else float("nan")
    above = float(1.0 - energy[np.searchsorted(fs, f_low) - 1]) if np.isfinite(f_low) and f_low <= fs[-1] else 0.0
    return MotionFrequencies(t, freq, fs, spec, f_content, float(content), f_content / f_low, above)

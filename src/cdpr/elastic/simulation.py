r"""Forward dynamics on elastic cables: platform and drums coupled through the cables' stretch.

The rigid model (:mod:`cdpr.simulation`) ties each drum to its cable's length. Here each cable
is a spring of axial stiffness ``EA``: its unstretched length follows the drum,
``l0_i = l0_i(0) - r_i (beta_i - beta_i(0))`` (``beta`` positive reeling in), and it pulls with
``tau_i = EA_i max(l_i - l0_i, 0) / l0_i`` — zero while slack. The equations of motion are

.. math::

    M \dot\nu + h = S \tau + w_g, \qquad I_i \ddot\beta_i = c_i(t) - r_i \tau_i,

with the platform twist ``nu``, the gyroscopic term ``h`` and the motor torques ``c(t)``. The
state is ``(pose, twist, beta, beta_dot)``; a spatial body's orientation is carried as a unit
quaternion (scipy's ``Rotation`` converts), reported as a rotation vector. The cables carry no
damping, so a vibration excited by the motion stays; as ``EA`` grows the motion tends to the
rigid model's (a test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import gravity_wrench, gyroscopic_term, mass_matrix
from ..kinematics import structure_matrix
from ..robot import Robot
from .._repr import result_repr
from .stiffness import _require_elastic, elastic_tensions, unstretched_lengths

__all__ = ["ElasticSimulation", "simulate_elastic", "verify_law_elastic", "ElasticVerification", "check_elastic_run",
           "MIN_STRETCH"]

#: The smallest stretch ``tau / EA`` (the largest start tension over a cable's ``EA``) the
#: integration resolves: the tension is ``EA (l - l0) / l0``, rounded to about 1e-16 / stretch of
#: itself, and below 1e-7 that rounding sets the steps instead of the motion (the thesis robot's
#: 1.54 s law: steps 1.03 times ``duration / max_step`` at EA 1e6 N, stretch 2.2e-7; 23 times at
#: 1e7 N, 90 times at 1e8 N).
MIN_STRETCH = 1e-7


def _default_max_step(robot: Robot, l0, EA) -> float:
    """A tenth of the shortest axial period ``2 pi sqrt(m l0 / EA)`` [s]."""
    return 0.1 * 2 * np.pi * np.sqrt(robot.mass * np.min(np.asarray(l0) / EA))


def check_elastic_run(robot: Robot, path, law, *, method: str = "thesis", solver: str | None = None,
                      field: str = "duration") -> None:
    """Refuse (``ValueError``: :class:`cdpr._limits.ResultTooLarge`, one line) a run of
    :func:`verify_law_elastic` that cannot give an answer in bounded work, before it starts.

    From the rigid model's tensions at the start ``tau0`` (inverse dynamics) and the cable
    lengths along the law: a cable so soft that the law reels in more than its unstretched
    length ``l / (1 + tau0 / EA)`` (the model loses its meaning as that length reaches zero);
    one so stiff that its stretch ``max(tau0) / EA`` is below :data:`MIN_STRETCH`; and a run
    whose integrator steps, at least ``duration / max_step`` (:func:`simulate_elastic`'s
    ``max_step``, a tenth of the shortest axial period), exceed :data:`cdpr._limits.MAX_STEPS`.
    Where inverse dynamics has no tensions at the start the run reports it: nothing is refused.
    """
    from .._limits import MAX_STEPS, ResultTooLarge, check_work
    from ..tensions import inverse_dynamics
    from ..trajectory import law_states
    from .stiffness import _geometry3

    EA = _require_elastic(robot)
    T = float(law.duration)
    t = np.linspace(0.0, T, 201)
    q, v, a = law_states(robot, path, law, t)
    inv = inverse_dynamics(robot, q[:1], v[:1], a[:1], method=method, solver=solver)
    if inv.status[0] != "ok":
        return
    tau0 = np.asarray(inv.tension[0], float)
    lengths = np.array([_geometry3(robot, pose)[1] for pose in q])  # (K, m)
    l0 = lengths[0] / (1.0 + tau0 / EA)
    reel = np.max(lengths[0] - lengths, axis=0)  # cable reeled in by the drum, at most [m]
    names = robot.cable_names
    bad = np.flatnonzero(reel >= l0)
    if bad.size:
        i = int(bad[0])
        raise ResultTooLarge(f"cables.{names[i]}.cable_stiffness: EA {EA[i]:g} N stretches cable {names[i]} to "
                             f"{lengths[0][i] / l0[i]:.3g} times its unstretched length ({l0[i]:.3g} m) at its start "
                             f"tension {tau0[i]:.4g} N, and the law reels in {reel[i]:.4g} m of it: the unstretched "
                             "length would reach zero; use stiffer cables")
    stretch = np.max(tau0) / EA
    i = int(np.argmin(stretch))
    if stretch[i] < MIN_STRETCH:
        raise ResultTooLarge(f"cables.{names[i]}.cable_stiffness: EA {EA[i]:g} N stretches cable {names[i]} by "
                             f"{stretch[i]:.3g} of its length at the largest start tension {np.max(tau0):.4g} N, "
                             f"below the {MIN_STRETCH:g} the elastic integration resolves (the tension's rounding "
                             f"would set its steps; EA up to {np.max(tau0) / MIN_STRETCH:.3g} N here); use softer "
                             "cables, or the rigid model (without --elastic), their limit")
    h = _default_max_step(robot, l0, EA)
    check_work(field, f"{T:g} s with integrator steps of at most {h:.3g} s (a tenth of the shortest axial "
                      f"period, EA {np.max(EA):g} N)", T / h, MAX_STEPS, "integrator steps",
               "use a shorter law or softer cables", at_least=True)



def _spatial_body(robot: Robot) -> bool:
    return robot.is_rigid and robot.d == 3


def _quat_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions stored (x, y, z, w) as scipy does."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv), [aw * bw - av @ bv]])


class _State:
    """Packing of (pose, twist, beta, beta_dot) into the integrator's vector."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.np = 7 if _spatial_body(robot) else robot.n  # pose entries in the state
        self.n, self.m = robot.n, robot.m

    def pack(self, pose, twist, beta, beta_dot) -> np.ndarray:
        pose = np.asarray(pose, dtype=float)
        if _spatial_body(self.robot):
            from scipy.spatial.transform import Rotation

            pose = np.concatenate([pose[:3], Rotation.from_rotvec(pose[3:]).as_quat()])
        return np.concatenate([pose, twist, beta, beta_dot])

    def pose(self, y) -> np.ndarray:
        if _spatial_body(self.robot):
            from scipy.spatial.transform import Rotation

            return np.concatenate([y[:3], Rotation.from_quat(y[3:7]).as_rotvec()])
        return y[: self.np]

    def split(self, y):
        k = self.np
        return (self.pose(y), y[k : k + self.n], y[k + self.n : k + self.n + self.m], y[k + self.n + self.m :])


@dataclass(frozen=True)
class ElasticSimulation:
    """A run of the elastic-cable model.

    Attributes
    ----------
    status : str
        ``'ok'`` or ``'failed'`` (the integrator gave up; ``message`` says why).
    message : str
    time : ndarray, shape (K,)
        Output times [s].
    poses, twists : ndarray, shape (K, n)
        Platform pose [m, rad] and twist [m/s, rad/s].
    drum_angles, drum_speeds : ndarray, shape (K, m)
        Drum angles from the start [rad] and speeds [rad/s], positive reeling in.
    tensions : ndarray, shape (K, m)
        Cable tensions [N] (0 while slack).
    slack : ndarray of bool, shape (K, m)
        Where a cable is slack.
    unstretched_start : ndarray, shape (m,)
        Unstretched lengths at ``t = 0`` [m].
    nfev : int
        Right-hand-side evaluations.
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    status: str
    message: str
    time: np.ndarray
    poses: np.ndarray
    twists: np.ndarray
    drum_angles: np.ndarray
    drum_speeds: np.ndarray
    tensions: np.ndarray
    slack: np.ndarray
    unstretched_start: np.ndarray
    nfev: int


def simulate_elastic(robot: Robot, torque, pose0, twist0, tension0, duration: float, *, t_eval=None,
                     method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12,
                     max_step: float | None = None) -> ElasticSimulation:
    r"""Integrate platform and drums on elastic cables from a state, under motor torques ``torque(t)``.

    Parameters
    ----------
    robot : Robot
        Every cable needs a finite ``cable_stiffness`` [N].
    torque : callable
        ``torque(t) -> ndarray, shape (m,)``: motor torques [N m].
    pose0, twist0 : array_like, shape (n,)
        Initial pose [m, rad] and twist [m/s, rad/s]; the drums start at angle 0 with the speeds
        that keep the cables' stretch constant (``beta_dot = -l_dot / r``).
    tension0 : array_like, shape (m,)
        Initial tensions [N]: they set the unstretched lengths ``l / (1 + tau / EA)``.
    duration : float
        End time [s].
    t_eval : array_like, optional
        Output times; the integrator's own steps by default.
    method, rtol, atol, max_step
        :func:`scipy.integrate.solve_ivp` options. The default ``max_step`` is a tenth of the
        shortest axial period ``2 pi sqrt(m l0 / EA)`` (so no oscillation is stepped over).

    Returns
    -------
    ElasticSimulation
    """
    from scipy.integrate import solve_ivp

    EA = _require_elastic(robot)
    pose0 = np.asarray(pose0, dtype=float).reshape(-1)
    twist0 = np.asarray(twist0, dtype=float).reshape(-1)
    if pose0.size != robot.n or twist0.size != robot.n:
        raise ValueError(f"pose0, twist0: expected {robot.n} values each [m, rad; m/s, rad/s]")
    l0_start = unstretched_lengths(robot, pose0, tension0)
    r, I = robot.drum_radius, robot.drum_inertia
    S0 = structure_matrix(robot, pose0)
    beta_dot0 = (S0.T @ twist0) / r  # l_dot = -S^T nu, beta_dot = -l_dot / r
    st = _State(robot)
    y0 = st.pack(pose0, twist0, np.zeros(robot.m), beta_dot0)
    wg = gravity_wrench(robot)
    spatial = _spatial_body(robot)
    n = robot.n

    def pose_rate(y, nu):
        """The pose part of the state's derivative: the twist, or (v, q_dot) for a quaternion."""
        if not spatial:
            return nu
        q = y[3:7] / np.linalg.norm(y[3:7])
        return np.concatenate([nu[:3], 0.5 * _quat_product(np.concatenate([nu[3:], [0.0]]), q)])

    def rhs_reference(t, y):
        pose, nu, beta, beta_dot = st.split(y)
        l0 = l0_start - r * beta
        tau = elastic_tensions(robot, pose, l0)
        S = structure_matrix(robot, pose)
        M = mass_matrix(robot, pose)
        nu_dot = np.linalg.solve(M, S @ tau + wg - gyroscopic_term(robot, pose, nu))
        beta_ddot = (np.asarray(torque(t), dtype=float) - r * tau) / I
        return np.concatenate([pose_rate(y, nu), nu_dot, beta_dot, beta_ddot])

    # the same equations from the rigid model's lean geometry (cdpr.simulation._model): the state
    # starts with the rigid model's (pose or quaternion, twist), S = -J^T
    from ..simulation import _model

    const = _model._Constants(robot)
    k0 = st.np + n
    m = robot.m

    def rhs(t, y):
        nu, J, _, lengths, M, h = const.geometry(y)
        beta, beta_dot = y[k0 : k0 + m], y[k0 + m :]
        l0 = l0_start - r * beta
        tau = EA * np.maximum(lengths - l0, 0.0) / l0
        f = -(J.T @ tau) + wg
        if h is not None:
            f = f - h
        nu_dot = _model._solve(M, f)
        beta_ddot = (np.asarray(torque(t), dtype=float) - r * tau) / I
        return np.concatenate([pose_rate(y, nu), nu_dot, beta_dot, beta_ddot])

    if not robot.is_rigid and robot.d == 2:  # a planar point: the same in plain floats
        anchors, EAl, rl, Il = const.anchors.tolist(), EA.tolist(), r.tolist(), I.tolist()
        l0s, (g0, g1), mass = l0_start.tolist(), wg.tolist(), float(robot.mass)

        def rhs(t, y):  # noqa: F811
            yl = y.tolist()
            px, py = yl[0], yl[1]
            f0, f1 = g0, g1
            ddot = []
            for (ax, ay), l0i, bi, EAi, ri, Ii, ci in zip(anchors, l0s, yl[4:4 + m], EAl, rl, Il,
                                                          np.asarray(torque(t), dtype=float).tolist()):
                lx, ly = ax - px, ay - py
                length = math.sqrt(lx * lx + ly * ly)
                l0 = l0i - ri * bi
                tau = EAi * max(length - l0, 0.0) / l0
                f0 += lx / length * tau
                f1 += ly / length * tau
                ddot.append((ci - ri * tau) / Ii)
            return np.array([yl[2], yl[3], f0 / mass, f1 / mass, *yl[4 + m:], *ddot])

    if _model._REFERENCE[-1]:
        rhs = rhs_reference  # noqa: F811  the straightforward evaluation (for the tests)

    if max_step is None:
        max_step = _default_max_step(robot, l0_start, EA)
    sol = solve_ivp(rhs, (0.0, float(duration)), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    max_step=max_step)
    K = sol.t.size
    poses, twists = np.zeros((K, n)), np.zeros((K, n))
    betas, bdots, taus = np.zeros((K, robot.m)), np.zeros((K, robot.m)), np.zeros((K, robot.m))
    for k in range(K):
        pose, nu, beta, beta_dot = st.split(sol.y[:, k])
        poses[k], twists[k], betas[k], bdots[k] = pose, nu, beta, beta_dot
        taus[k] = elastic_tensions(robot, pose, l0_start - r * beta)
    return ElasticSimulation(
        status="ok" if sol.success else "failed", message=str(sol.message), time=sol.t, poses=poses,
        twists=twists, drum_angles=betas, drum_speeds=bdots, tensions=taus, slack=taus <= 0.0,
        unstretched_start=l0_start, nfev=int(sol.nfev),
    )


@dataclass(frozen=True)
class ElasticVerification:
    """A motion law run on elastic cables with the rigid model's torques.

    Attributes
    ----------
    simulation : ElasticSimulation
    desired : ndarray, shape (K, n)
        The law's poses at ``simulation.time``.
    position_error : ndarray, shape (K,)
        ``|p_obtained - p_desired|`` [m].
    max_position_error : float
        [m].
    predicted_frequencies : ndarray, shape (k,)
        Natural frequencies at the start pose and tensions with the drums free (the motors are
        torque-driven, as in the run) [Hz], ascending, the neutral ones left out.
    simulated_frequency : float
        Frequency of the largest peak of the position error's spectrum above the lowest predicted
        frequency's half [Hz] (NaN when the run cannot resolve one: :attr:`frequency_note` says
        why).
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    simulation: ElasticSimulation
    desired: np.ndarray
    position_error: np.ndarray
    max_position_error: float
    predicted_frequencies: np.ndarray
    simulated_frequency: float

    @property
    def predicted_frequency(self) -> float:
        """The predicted frequency nearest the simulated one (the lowest when none was resolved) [Hz]."""
        f = self.predicted_frequencies
        if not f.size:
            return float("nan")
        if not np.isfinite(self.simulated_frequency):
            return float(f[0])
        return float(f[np.argmin(np.abs(f - self.simulated_frequency))])

    @property
    def frequency_note(self) -> str:
        """Why :attr:`simulated_frequency` is NaN, in words ('' when it was measured)."""
        if np.isfinite(self.simulated_frequency):
            return ""
        return _unresolved(self.simulation.time, self.predicted_frequencies)

    def plot(self, ax=None):
        """Position error against time; returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        ax.plot(self.simulation.time, self.position_error)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("position error [m]")
        f = self.predicted_frequencies
        lowest = f"lowest natural frequency {f[0]:.4g} Hz (drums free)" if f.size else "no natural frequency"
        if np.isfinite(self.simulated_frequency):
            ax.set_title(f"elastic cables: vibration {self.simulated_frequency:.4g} Hz, nearest predicted "
                         f"{self.predicted_frequency:.4g} Hz; {lowest}", fontsize=9)
        else:
            ax.set_title(f"elastic cables: {lowest}; vibration not measured", fontsize=9)
        return ax


def verify_law_elastic(robot: Robot, path, law, *, method: str = "thesis", samples: int = 401,
                       torque_samples: int = 2001, solver: str | None = None, rtol: float = 1e-10,
                       atol: float = 1e-12) -> ElasticVerification:
    """Apply the rigid model's inverse-dynamics torques of a law to the elastic model, from rest.

    Parameters
    ----------
    robot : Robot
        With ``cable_stiffness`` for every cable.
    path, law
        As :func:`cdpr.simulation.verify_law`.
    method, solver
        Inverse dynamics options: the torques are the rigid model's, at ``torque_samples`` times
        (one batched inverse dynamics) and interpolated by a cubic spline per cable
        (:class:`cdpr.simulation.SplineTorque`; its error, about 1e-6 m/s^2 on the case study, is
        far below what the cables' elasticity does).
    samples : int
        Output times over ``[0, law.duration]``.
    torque_samples : int
        Inverse-dynamics samples of the torque signal.
    rtol, atol : float
        Integrator tolerances.

    Returns
    -------
    ElasticVerification
    """
    from ..simulation.verification import SplineTorque
    from ..tensions import inverse_dynamics
    from ..trajectory import law_states
    from .stiffness import natural_frequencies

    ts = np.linspace(0.0, float(law.duration), int(torque_samples))
    qs, vs, as_ = law_states(robot, path, law, ts)
    inv = inverse_dynamics(robot, qs, vs, as_, method=method, solver=solver)
    bad = np.flatnonzero(inv.status != "ok")
    if bad.size:
        raise ValueError(f"law: no admissible tensions at t = {ts[bad[0]]:.6g} s (status {inv.status[bad[0]]})")
    torque = SplineTorque(ts, inv.torque)
    tau0 = inv.tension[0]
    t = np.linspace(0.0, float(law.duration), int(samples))
    q, v, a = law_states(robot, path, law, t)
    sim = simulate_elastic(robot, torque, q[0], v[0], tau0, law.duration, t_eval=t, rtol=rtol, atol=atol)
    K = sim.time.size
    err = np.linalg.norm(sim.poses[:, : robot.d] - q[:K, : robot.d], axis=1)
    freq, _, _ = natural_frequencies(robot, q[0], tau0, drums="free")
    f = freq[np.isfinite(freq) & (freq > 0)]
    return ElasticVerification(sim, q[:K], err, float(err.max()) if K else float("nan"), f,
                               _peak_frequency(sim.time, sim.poses[:, : robot.d] - q[:K, : robot.d], f))


def _search_floor(t, predicted) -> float:
    """Lowest frequency the spectral search looks at [Hz]: two periods in the run, and half the
    lowest predicted frequency above that; inf when no predicted frequency is above it."""
    T = t[-1] - t[0]
    above = predicted[predicted > 2.0 / T]
    return max(2.0 / T, 0.5 * above[0]) if above.size else float("inf")


def _unresolved(t, predicted) -> str:
    """Why the run's samples cannot show a vibration, in words ('' when they can)."""
    if not predicted.size:
        return "no natural frequency predicted"
    if t.size < 16:
        return f"{t.size} output times: too few for a spectrum (16 at least)"
    T = t[-1] - t[0]
    floor = _search_floor(t, predicted)
    if not np.isfinite(floor):
        return (f"the run lasts {T:.4g} s: two periods of the predicted {predicted[-1]:.4g} Hz need "
                f"{2.0 / predicted[-1]:.4g} s")
    dt = t[1] - t[0]
    nyquist = 0.5 / dt
    if floor > nyquist:
        target = predicted[predicted > 2.0 / T][0]
        need = int(np.ceil(4.0 * target * T)) + 1
        return (f"{t.size} output times every {dt:.4g} s resolve up to {nyquist:.4g} Hz, below the "
                f"predicted {target:.4g} Hz (the search starts at {floor:.4g} Hz); {need} output times "
                f"(four a period) resolve it")
    return ""


def _peak_frequency(t, e, predicted) -> float:
    """Largest spectral peak of the error components (trend removed), searched above the
    frequencies the run cannot resolve: at least two periods, and half the lowest predicted one."""
    if t.size < 16 or not predicted.size:
        return float("nan")
    floor = _search_floor(t, predicted)
    if not np.isfinite(floor):
        return float("nan")
    dt = t[1] - t[0]
    A = np.vstack([np.ones_like(t), t, t**2]).T
    detrended = e - A @ np.linalg.lstsq(A, e, rcond=None)[0]
    nfft = 16 * t.size
    spec = np.sqrt(np.sum(np.abs(np.fft.rfft(detrended * np.hanning(t.size)[:, None], n=nfft, axis=0)) ** 2, axis=1))
    fs = np.fft.rfftfreq(nfft, dt)
    band = fs >= floor
    if not band.any():
        return float("nan")
    return float(fs[band][np.argmax(spec[band])])

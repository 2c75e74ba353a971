r"""Swivelling pulleys at the cable exits: the geometry over a batch of poses (numpy only).

The model (Pott's swivel-pulley model). A cable comes from its winch along the unit vector ``a``
(the pulley axis, the direction in which the cable *travels* towards the platform) and meets the
pulley at the point ``A`` (the robot's anchor). The pulley, of radius ``r``, swivels about the
line through ``A`` along ``a``, so that its plane always holds the platform's attachment point
``B``. With

* ``w = B - A``, ``z = w . a`` (along the axis), ``p = w - z a`` and ``rho = |p|`` (off the axis),
* ``e_r = p / rho`` (the unit projection of ``B - A`` on the plane normal to ``a``),
* ``M = A + r e_r`` the pulley's centre, and in the pulley plane, the basis ``(e_r, a)`` at ``M``:
  ``x = (B - M) . e_r = rho - r``, ``z = (B - M) . a`` and ``d = |(x, z)| = |B - M|``,

the cable arrives at ``A = M - r e_r`` (the point at the angle ``pi`` of the circle
``M + r (cos theta e_r + sin theta a)``) travelling along ``+a``, which is the direction of
*decreasing* ``theta`` there (``d/dtheta`` at ``theta = pi`` is ``-r a``). It wraps, ``theta``
decreasing, to the tangent point

    ``C = M + r (cos phi e_r + sin phi a)``,  ``phi = atan2(z, x) + arccos(r / d)``,

and leaves it along the travel direction ``(sin phi e_r - cos phi a)`` straight to ``B``. Of the
two tangents from ``B`` to the circle (at ``atan2(z, x) +- arccos(r/d)``), this is the one the
cable takes: with ``psi = atan2(z, x)`` and ``alpha = arccos(r / d)``,
``(B - M) . (sin phi, -cos phi) = d sin(phi - psi) = d sin(alpha) > 0``, so ``B`` lies ahead of
``C`` along the travel direction, while on the other tangent it lies behind. Then

* ``|C - M| = r`` and ``(B - C) . (C - M) = d cos(alpha) r - r^2 = 0`` (tangency),
* the free length is ``|B - C| = d sin(alpha) = sqrt(d^2 - r^2)``,
* the wrap angle, the arc from ``A`` (``theta = pi``) down to ``C`` (``theta = phi``), is
  ``beta = pi - phi``. As ``x >= -r`` (``rho >= 0``), ``cos psi >= -cos alpha``, so
  ``|psi| <= pi - alpha`` and ``beta`` lies in ``[0, 2 pi - 2 alpha]``, within ``[0, 2 pi)``
  with no wrapping of the angle; ``beta = 0`` only for ``B`` on the axis ahead of ``A``;
* the length the drum sees (from ``A`` round the pulley to ``B``) is
  ``l = sqrt(d^2 - r^2) + r beta``,
* the cable pulls the platform along ``u = (C - B) / |C - B| = cos(phi) a - sin(phi) e_r``.

As ``r -> 0``: ``M, C -> A``, ``alpha -> pi/2`` and ``l -> d = |B - A|``, the point model; the
wrap angle then tends to the angle between ``a`` and ``B - A`` (the cable's deflection at ``A``).
These are the formulas of issue #24, checked here: they are right as printed.

The swivel angle ``gamma`` is the angle of ``e_r`` about ``a``, from the pulley's reference
direction ``e_1`` (the ``reference`` given, else the world axis least aligned with ``a``, projected
on the plane normal to ``a``) towards ``e_2 = a x e_1``, in ``(-pi, pi]``.

**The length's gradient is -u.** ``l`` depends on ``B`` only through ``rho`` and ``z`` (the model
is symmetric about the axis), and ``grad rho = e_r``, ``grad z = a``; so
``grad l = (dl/dx) e_r + (dl/dz) a`` with ``x = rho - r``. From ``l = t + r (pi - psi - alpha)``,
``t = sqrt(d^2 - r^2)``: ``grad t = (d/t) grad d``, ``grad psi = (x a - z e_r) / d^2``,
``grad alpha = r grad d / (d t)`` and ``grad d = (x e_r + z a) / d``, whence

    ``grad l = (t/d) grad d - r grad psi = ((t x + r z) e_r + (t z - r x) a) / d^2``.

With ``cos psi = x/d``, ``sin psi = z/d``, ``cos alpha = r/d``, ``sin alpha = t/d``:
``sin phi = (z r + x t)/d^2`` and ``cos phi = (x r - z t)/d^2``, so ``grad l = sin(phi) e_r -
cos(phi) a = -u``: the length rate is ``l_dot = -u . B_dot`` as in the point model, the wrap
adding no term (the first variation of a taut path's length is the unit tangent at its end).
:func:`length_gradients` computes the middle expression; the tests compare it with ``-u`` and
with finite differences.

**The rate of u.** ``u = cos(phi) a - sin(phi) e_r`` changes with ``phi`` and with the swivel
``e_r``: ``e_r_dot = (B_dot . e_t) e_t / rho`` with ``e_t = a x e_r`` (in 3-D; ``e_r`` is fixed
in the plane), ``grad phi = grad psi + grad alpha``, so

    ``du/dB = -n_C (grad phi)^T - (sin(phi) / rho) e_t e_t^T``,  ``n_C = (C - M)/r``,

and ``u_dot = (du/dB) B_dot`` (:func:`unit_vector_jacobians`, :func:`cable_rates`); with
``r = 0`` it is the point model's ``-(I - u u^T) / l``. As ``u = -grad l``, ``du/dB`` is minus the
Hessian of ``l``: a symmetric matrix. The cable acceleration for a moving
``B`` follows: ``l_ddot = -u . B_ddot - u_dot . B_dot``.

**In a planar robot** (``d = 2`` coordinates) the pulley lies in the robot's plane and does not
swivel: ``a`` is a unit vector of the plane, the pulley's centre is on the side of the axis line
where ``B`` is (``e_r = +-n``, ``n`` the in-plane normal of ``a``), which is the spatial model
restricted to a plane holding ``A`` and ``a``. ``B`` crossing the axis line is the singular pose
(the half turn a spatial pulley would swivel); the swivel angle is NaN (none).

**Statuses**, per (pose, cable): ``'singular'`` where ``B`` is on the swivel axis (``rho <= tol``:
``e_r``, so ``C``, ``u`` and the swivel are undefined, while ``l``, the free length and the wrap
angle are still given, the same for every ``e_r``), ``'inside'`` where ``d <= r`` (``B`` within
the pulley: no tangent, everything NaN), else ``'ok'``. A cable of radius 0 is the point model
exactly (``C = A``, ``u = (A - B)/|A - B|``, ``l = |A - B|`` by the point model's arithmetic):
singular only where ``|B - A| <= tol``, its wrap angle the deflection at ``A`` and its swivel
angle NaN on the axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._reduce import sum_last

__all__ = [
    "PULLEY_STATUSES",
    "PulleyGeometry",
    "pulley_geometry",
    "length_gradients",
    "unit_vector_jacobians",
    "cable_rates",
]

#: The statuses of a (pose, cable): a regular geometry, ``B`` on the swivel axis, ``B`` inside the pulley.
PULLEY_STATUSES = ("ok", "singular", "inside")

#: How far from 1 the norm of a pulley axis may be.
_UNIT = 1e-9


@dataclass(frozen=True)
class PulleyGeometry:
    """The cable geometry over swivelling pulleys of N poses and m cables (:func:`pulley_geometry`).

    Vectors are in the world frame, ``d`` (2 or 3) coordinates; NaN where undefined (see
    ``status``).

    Attributes
    ----------
    exit_points : ndarray, shape (N, m, d)
        ``C``, where the cable leaves its pulley [m] (the anchor for a radius 0).
    unit_vectors : ndarray, shape (N, m, d)
        ``u = (C - B)/|C - B|``, the direction the cable pulls the platform.
    free_lengths : ndarray, shape (N, m)
        ``|B - C| = sqrt(d^2 - r^2)`` [m].
    wrap_angles : ndarray, shape (N, m)
        ``beta``, the arc of the pulley the cable wraps from the anchor to ``C`` [rad], in [0, 2 pi).
    swivel_angles : ndarray, shape (N, m)
        ``gamma``, the pulley's swivel about its axis from the reference direction [rad], in
        (-pi, pi]; NaN in the plane (no swivel) and on the axis.
    lengths : ndarray, shape (N, m)
        ``l = sqrt(d^2 - r^2) + r beta``, the length from the anchor to ``B`` the drum sees [m].
    status : ndarray of str, shape (N, m)
        ``'ok'``, ``'singular'`` (``B`` on the swivel axis) or ``'inside'`` (``d <= r``).
    centres : ndarray, shape (N, m, d)
        ``M = A + r e_r``, the pulleys' centres [m].
    radial : ndarray, shape (N, m, d)
        ``e_r``, the unit vector from the anchor to the centre.
    radial_distances : ndarray, shape (N, m)
        ``rho``, the distance of ``B`` from the swivel axis [m].
    axial_distances : ndarray, shape (N, m)
        ``z = (B - A) . a`` [m].
    exit_angles : ndarray, shape (N, m)
        ``phi``, the angle of ``C`` in the pulley plane from ``e_r`` towards ``a`` [rad].
    axes : ndarray, shape (m, d)
        The pulley axes ``a``.
    radii : ndarray, shape (m,)
        The pulley radii ``r`` [m].
    """

    exit_points: np.ndarray
    unit_vectors: np.ndarray
    free_lengths: np.ndarray
    wrap_angles: np.ndarray
    swivel_angles: np.ndarray
    lengths: np.ndarray
    status: np.ndarray
    centres: np.ndarray
    radial: np.ndarray
    radial_distances: np.ndarray
    axial_distances: np.ndarray
    exit_angles: np.ndarray
    axes: np.ndarray
    radii: np.ndarray

    @property
    def N(self) -> int:
        """Number of poses."""
        return self.lengths.shape[0]

    @property
    def m(self) -> int:
        """Number of cables."""
        return self.lengths.shape[1]


def _array(name: str, value, shape_text: str, unit: str = "") -> np.ndarray:
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers{unit}, shape {shape_text}") from None


def _checked(anchors, axes, radii, references, B):
    """The inputs as float arrays of consistent shapes; ValueError naming the field otherwise."""
    A = _array("anchors", anchors, "(m, d)", " [m]")
    if A.ndim != 2 or A.shape[1] not in (2, 3) or A.shape[0] == 0:
        raise ValueError(f"anchors: expected shape (m, 2) or (m, 3) [m], got {A.shape}")
    m, dim = A.shape
    a = _array("axes", axes, f"({m}, {dim})")
    if a.shape != (m, dim):
        raise ValueError(f"axes: expected shape ({m}, {dim}), got {a.shape}")
    r = _array("radii", radii, f"({m},)", " [m]")
    r = np.full(m, float(r)) if r.ndim == 0 else r.reshape(-1)
    if r.shape != (m,):
        raise ValueError(f"radii: expected {m} values [m], got {r.size}")
    X = _array("B", B, f"(N, {m}, {dim})", " [m]")
    if X.ndim == 2:
        X = X[None]
    if X.ndim != 3 or X.shape[1:] != (m, dim):
        raise ValueError(f"B: expected shape (N, {m}, {dim}) [m], got {X.shape}")
    for name, v in (("anchors", A), ("axes", a), ("radii", r), ("B", X)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name}: non-finite value")
    if np.any(r < 0):
        k = int(np.argmax(r < 0))
        raise ValueError(f"radii[{k}]: must be >= 0 m, got {r[k]:g} m")
    norms = np.sqrt(sum_last(a * a))
    if np.any(np.abs(norms - 1.0) > _UNIT):
        k = int(np.argmax(np.abs(norms - 1.0) > _UNIT))
        raise ValueError(f"axes[{k}]: must be a unit vector, got norm {norms[k]:.12g}")
    ref = None
    if references is not None:
        ref = _array("references", references, f"({m}, {dim})")
        if ref.shape != (m, dim):
            raise ValueError(f"references: expected shape ({m}, {dim}), got {ref.shape}")
        unset = np.all(np.isnan(ref), axis=1)
        if not np.all(np.isfinite(ref[~unset])):
            raise ValueError("references: a row is all NaN (the default) or finite")
        if dim == 2 and not unset.all():
            raise ValueError("references: a planar pulley does not swivel, so it has no reference direction")
    return A, a, r, ref, X


def _reference_frames(a: np.ndarray, ref) -> tuple[np.ndarray, np.ndarray]:
    """``e_1`` (the reference projected on the plane normal to ``a``) and ``e_2 = a x e_1``, (m, 3)."""
    default = np.eye(3)[np.argmin(np.abs(a), axis=1)]  # the first of the least aligned world axes
    if ref is None:
        ref = default
    else:
        ref = np.where(np.all(np.isnan(ref), axis=1)[:, None], default, ref)
    q = ref - sum_last(ref * a)[:, None] * a
    qn = np.sqrt(sum_last(q * q))
    bad = qn <= 1e-9 * np.sqrt(sum_last(ref * ref))
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"references[{k}]: parallel to the pulley axis, so it gives no direction about it")
    e1 = q / qn[:, None]
    return e1, np.cross(a, e1)


def pulley_geometry(anchors, axes, radii, references, B, tol: float = 1e-9) -> PulleyGeometry:
    r"""Exit points, unit vectors, lengths, wrap and swivel angles over swivelling pulleys.

    The model and its derivation are in the module docstring (and docs/theory/pulleys.md).

    Parameters
    ----------
    anchors : array_like, shape (m, d)
        ``A``, where each cable meets its pulley, coming along the axis [m]; ``d`` is 2 or 3.
    axes : array_like, shape (m, d)
        ``a``, the unit direction in which the cable runs at ``A`` (towards the pulley), the swivel axis.
    radii : array_like, shape (m,) or float
        ``r >= 0``, the pulley radii [m]; 0 is the point model.
    references : array_like, shape (m, d), or None
        The direction the swivel angle is measured from, per cable (a row of NaN, or None for
        all: the world axis least aligned with ``a``); None (or NaN) in the plane.
    B : array_like, shape (N, m, d) or (m, d)
        The platform's attachment points, world frame [m], of N poses.
    tol : float
        ``B`` within ``tol`` of the swivel axis is singular (for a radius 0: within ``tol`` of
        ``A``) [m].

    Returns
    -------
    PulleyGeometry

    Raises
    ------
    ValueError
        Inconsistent shapes, non-finite values, a negative radius, an axis not of unit norm, a
        reference parallel to its axis (the message names the field).

    Examples
    --------
    A pulley of radius 0.1 m with its axis up at the origin, the platform 1 m below and 1 m out:
    the cable goes up to the pulley, over it and down to the platform.

    >>> import numpy as np
    >>> from cdpr.machine import pulley_geometry
    >>> g = pulley_geometry([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], [0.1], None, [[[1.0, 0.0, -1.0]]])
    >>> g.status.tolist(), np.round(g.exit_points[0, 0], 4).tolist()
    ([['ok']], [0.1791, 0.0, 0.0612])
    >>> round(float(g.wrap_angles[0, 0]), 4), round(float(g.lengths[0, 0]), 4)   # [rad], [m]
    (2.4832, 1.59)
    >>> np.round(g.unit_vectors[0, 0], 4).tolist()   # from B towards C
    [-0.6119, 0.0, 0.791]
    """
    A, a, r, ref, X = _checked(anchors, axes, radii, references, B)
    N, m, dim = X.shape
    w = X - A[None]
    z = sum_last(w * a[None])
    with np.errstate(invalid="ignore", divide="ignore"):
        if dim == 3:
            p = w - z[..., None] * a[None]
            rho = np.sqrt(sum_last(p * p))
            e_r = p / rho[..., None]
        else:
            n = np.column_stack([-a[:, 1], a[:, 0]])  # the in-plane normal of the axis
            s = sum_last(w * n[None])
            rho = np.abs(s)
            e_r = np.where(s[..., None] >= 0, 1.0, -1.0) * n[None]
        x = rho - r
        dist = np.hypot(x, z)
        t = np.sqrt(np.maximum((dist - r) * (dist + r), 0.0))
        phi = np.arctan2(z, x) + np.arctan2(t, r)
        beta = np.maximum(np.pi - phi, 0.0)  # >= 0 in exact arithmetic (module docstring)
        M = A[None] + r[None, :, None] * e_r
        C = M + r[None, :, None] * (np.cos(phi)[..., None] * e_r + np.sin(phi)[..., None] * a[None])
        u = np.cos(phi)[..., None] * a[None] - np.sin(phi)[..., None] * e_r
        lengths = t + r * beta
        if dim == 3:
            e1, e2 = _reference_frames(a, ref)
            gamma = np.arctan2(sum_last(e_r * e2[None]), sum_last(e_r * e1[None]))
        else:
            gamma = np.full((N, m), np.nan)
        # radius 0: the point model, by its own arithmetic
        point = np.broadcast_to(r == 0, (N, m))
        if point.any():
            L = A[None] - X
            ell = np.sqrt(sum_last(L * L))
            U = L / ell[..., None]
            C = np.where(point[..., None], A[None], C)
            M = np.where(point[..., None], A[None], M)
            u = np.where(point[..., None], U, u)
            t = np.where(point, ell, t)
            lengths = np.where(point, ell, lengths)
    on_axis = rho <= tol
    singular = np.where(point, np.sqrt(sum_last(w * w)) <= tol, on_axis)
    inside = ~point & ~singular & (dist <= r)
    status = np.full((N, m), "ok", dtype="<U8")
    status[inside] = "inside"
    status[singular] = "singular"
    undefined = singular | inside
    for v in (C, u, M, e_r):
        v[undefined] = np.nan
    gamma[on_axis | inside | singular] = np.nan
    for v in (t, beta, lengths, phi):
        v[inside | point & singular] = np.nan
    return PulleyGeometry(C, u, t, beta, gamma, lengths, status, M, e_r, rho, z, phi, a, r)


def _plane_terms(geo: PulleyGeometry):
    """``x, z, d, t`` and the gradients of ``psi`` and ``d`` in the pulley plane, (N, m[, d])."""
    a = geo.axes[None]
    r = geo.radii[None]
    x = geo.radial_distances - r
    z = geo.axial_distances
    d2 = x * x + z * z
    d = np.sqrt(d2)
    t = geo.free_lengths
    e_r = geo.radial
    grad_psi = (x[..., None] * a - z[..., None] * e_r) / d2[..., None]
    grad_d = (x[..., None] * e_r + z[..., None] * a) / d[..., None]
    return x, z, d, t, grad_psi, grad_d


def _unset(geo: PulleyGeometry, v: np.ndarray) -> np.ndarray:
    v[geo.status != "ok"] = np.nan
    return v


def length_gradients(geo: PulleyGeometry) -> np.ndarray:
    r"""``dl/dB``, the gradient of the drum length with respect to the attachment point, (N, m, d).

    Computed as ``(t/d) grad d - r grad psi`` (module docstring), which the derivation shows to
    be ``-u``: the length rate is ``l_dot = -u . B_dot``, with or without a pulley. NaN where the
    status is not ``'ok'``.

    Parameters
    ----------
    geo : PulleyGeometry

    Returns
    -------
    ndarray, shape (N, m, d)
        [m/m].

    Examples
    --------
    >>> import numpy as np
    >>> from cdpr.machine import length_gradients, pulley_geometry
    >>> g = pulley_geometry([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], [0.1], None, [[[1.0, 0.3, -1.0]]])
    >>> bool(np.allclose(length_gradients(g), -g.unit_vectors, rtol=0, atol=1e-15))
    True
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        x, z, d, t, grad_psi, grad_d = _plane_terms(geo)
        g = (t / d)[..., None] * grad_d - geo.radii[None, :, None] * grad_psi
        point = np.broadcast_to(geo.radii == 0, geo.lengths.shape)
        g = np.where(point[..., None], -geo.unit_vectors, g)  # |B - A|'s gradient, (B - A)/|B - A|
    return _unset(geo, g)


def unit_vector_jacobians(geo: PulleyGeometry) -> np.ndarray:
    r"""``du/dB``, the derivative of the unit vectors with respect to the attachment point, (N, m, d, d).

    ``du/dB = -n_C (grad phi)^T - (sin(phi)/rho) e_t e_t^T`` with ``n_C = cos(phi) e_r + sin(phi) a``,
    ``grad phi = (x a - z e_r)/d^2 + r (x e_r + z a)/(d^2 t)`` and ``e_t = a x e_r`` (the second
    term, the swivel's, only in 3-D); for a radius 0 the point model's ``-(I - u u^T)/l``. NaN where
    the status is not ``'ok'``.

    Parameters
    ----------
    geo : PulleyGeometry

    Returns
    -------
    ndarray, shape (N, m, d, d)
        ``J[n, i, j, k] = du_j / dB_k`` of cable ``i`` at pose ``n`` [1/m].

    Examples
    --------
    >>> import numpy as np
    >>> from cdpr.machine import pulley_geometry, unit_vector_jacobians
    >>> g = pulley_geometry([[0.0, 0.0]], [[0.0, 1.0]], [0.0], None, [[[3.0, -4.0]]])
    >>> np.round(unit_vector_jacobians(g)[0, 0], 4).tolist()   # the point model: -(I - u u^T)/5
    [[-0.128, -0.096], [-0.096, -0.072]]
    """
    a = geo.axes[None]
    r = geo.radii[None]
    dim = a.shape[-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        x, z, d, t, grad_psi, grad_d = _plane_terms(geo)
        phi = geo.exit_angles
        grad_phi = grad_psi + np.where(r > 0, r / t, 0.0)[..., None] * grad_d / d[..., None]
        n_C = np.cos(phi)[..., None] * geo.radial + np.sin(phi)[..., None] * a
        J = -n_C[..., :, None] * grad_phi[..., None, :]
        if dim == 3:
            e_t = np.cross(np.broadcast_to(a, geo.radial.shape), geo.radial)
            J = J - (np.sin(phi) / geo.radial_distances)[..., None, None] * e_t[..., :, None] * e_t[..., None, :]
        point = np.broadcast_to(geo.radii == 0, geo.lengths.shape)
        if point.any():
            u = geo.unit_vectors
            J0 = -(np.eye(dim) - u[..., :, None] * u[..., None, :]) / geo.lengths[..., None, None]
            J = np.where(point[..., None, None], J0, J)
    return _unset(geo, J)


def cable_rates(geo: PulleyGeometry, velocities) -> tuple[np.ndarray, np.ndarray]:
    r"""The length rates and the unit vectors' rates for attachment points moving at ``velocities``.

    ``l_dot = -u . B_dot`` and ``u_dot = (du/dB) B_dot`` (the anchors and axes fixed); the cable
    acceleration is then ``l_ddot = -u . B_ddot - u_dot . B_dot``.

    Parameters
    ----------
    geo : PulleyGeometry
    velocities : array_like, shape (N, m, d), or broadcastable to it
        ``B_dot``, the attachment points' velocities [m/s].

    Returns
    -------
    l_dot : ndarray, shape (N, m)
        [m/s]; NaN where the status is not ``'ok'``.
    u_dot : ndarray, shape (N, m, d)
        [1/s]; NaN where the status is not ``'ok'``.

    Examples
    --------
    >>> import numpy as np
    >>> from cdpr.machine import cable_rates, pulley_geometry
    >>> g = pulley_geometry([[0.0, 0.0]], [[0.0, 1.0]], [0.1], None, [[[1.0, -1.0]]])
    >>> l_dot, u_dot = cable_rates(g, [1.0, 0.0])
    >>> round(float(l_dot[0, 0]), 4), bool(abs(float(u_dot[0, 0] @ g.unit_vectors[0, 0])) < 1e-15)
    (0.6119, True)
    """
    v = np.broadcast_to(np.asarray(velocities, dtype=float), geo.unit_vectors.shape)
    l_dot = _unset(geo, -sum_last(geo.unit_vectors * v))
    u_dot = np.einsum("nijk,nik->nij", unit_vector_jacobians(geo), v)
    return l_dot, u_dot

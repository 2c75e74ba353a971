"""Motion laws: derivatives against finite differences, boundary conditions, closed-form peaks."""

import math

import numpy as np
import pytest

from cdpr.trajectory import LAWS, Poly5Law, StraightPath, TrapezoidLaw, make_law

L_THESIS = math.hypot(2.5, 3.0)  # (1.5, 4) -> (4, 1): 3.9051 m in the thesis


def _laws():
    return [
        make_law("poly5", duration=1.54, length=L_THESIS),
        make_law("poly5", duration=0.3, length=0.07),
        make_law("trapezoid", duration=2.0, length=3.0),
        make_law("trapezoid", duration=1.2, length=0.5, accel_fraction=0.5),
        make_law("trapezoid", duration=1.0, length=1.0, accel_fraction=0.1),
    ]


@pytest.mark.parametrize("law", _laws(), ids=lambda l: f"{l.name}-{l.duration}")
def test_derivatives_match_finite_differences(law):
    T = law.duration
    # central differences away from the trapezoid's acceleration jumps
    t = np.linspace(0.013 * T, 0.987 * T, 157)
    if law.name == "trapezoid":
        ta = law.accel_time
        t = t[(np.abs(t - ta) > 1e-3 * T) & (np.abs(t - (T - ta)) > 1e-3 * T)]
    h = 1e-6 * T
    s, v, a = law.evaluate(t)
    sp, vp, _ = law.evaluate(t + h)
    sm, vm, _ = law.evaluate(t - h)
    vscale = law.peak_speed
    ascale = law.peak_accel
    np.testing.assert_allclose((sp - sm) / (2 * h), v, atol=1e-7 * vscale, rtol=0)
    np.testing.assert_allclose((vp - vm) / (2 * h), a, atol=1e-6 * ascale, rtol=0)
    # and the integral of v is s (trapezoid rule on a fine grid), independent of the formula for s
    tt = np.linspace(0, T, 200001)
    _, vv, aa = law.evaluate(tt)
    assert np.trapezoid(vv, tt) == pytest.approx(law.length, rel=1e-8)
    assert np.trapezoid(aa, tt) == pytest.approx(0.0, abs=1e-6 * ascale * T)


@pytest.mark.parametrize("law", _laws(), ids=lambda l: f"{l.name}-{l.duration}")
def test_rest_to_rest_and_clamped_outside(law):
    T, L = law.duration, law.length
    s0, v0, _ = law.evaluate(0.0)
    s1, v1, _ = law.evaluate(T)
    assert s0 == 0.0 and v0 == 0.0
    assert s1 == pytest.approx(L, rel=1e-14) and abs(v1) < 1e-12 * law.peak_speed
    s, v, a = law.evaluate(np.array([-1.0, -1e-9, T + 1e-9, T + 5.0]))
    np.testing.assert_array_equal(s, [0.0, 0.0, L, L])
    np.testing.assert_array_equal(v, 0.0)
    np.testing.assert_array_equal(a, 0.0)
    # monotone: speed never negative inside
    _, vv, _ = law.evaluate(np.linspace(0, T, 1001))
    assert vv.min() >= -1e-12 * law.peak_speed


def test_poly5_closed_forms():
    law = make_law("poly5", duration=1.54, length=L_THESIS)
    T, L = law.duration, law.length
    t = np.linspace(0, T, 200001)
    s, v, a = law.evaluate(t)
    assert v.max() == pytest.approx(1.875 * L / T, rel=1e-9)
    assert np.abs(a).max() == pytest.approx(10 / math.sqrt(3) * L / T**2, rel=1e-8)
    assert law.peak_speed == pytest.approx(1.875 * L / T)
    assert law.peak_accel == pytest.approx(10 / math.sqrt(3) * L / T**2)
    # zero acceleration at both ends, midpoint at half length, symmetry s(T - t) = L - s(t)
    assert law.evaluate(0.0)[2] == 0.0 and abs(law.evaluate(T)[2]) < 1e-12
    assert law.evaluate(T / 2)[0] == pytest.approx(L / 2, rel=1e-14)
    np.testing.assert_allclose(law.evaluate(T - t)[0], L - s, atol=1e-12)
    # the polynomial itself, coefficient by coefficient (thesis: a3 = 10, a4 = -15, a5 = 6)
    x = t / T
    np.testing.assert_allclose(s, L * (10 * x**3 - 15 * x**4 + 6 * x**5), atol=1e-13)


def test_trapezoid_closed_forms():
    law = make_law("trapezoid", duration=2.0, length=3.0, accel_fraction=0.25)
    V = 3.0 / (2.0 * 0.75)
    A = V / 0.5
    assert law.peak_speed == pytest.approx(V) and law.peak_accel == pytest.approx(A)
    s, v, a = law.evaluate(np.array([0.25, 1.0, 1.75]))
    np.testing.assert_allclose(a, [A, 0.0, -A])
    np.testing.assert_allclose(v, [A * 0.25, V, A * 0.25])
    np.testing.assert_allclose(s, [0.5 * A * 0.25**2, 1.5, 3.0 - 0.5 * A * 0.25**2])
    tri = make_law("trapezoid", duration=1.0, length=1.0, accel_fraction=0.5)
    assert tri.peak_speed == pytest.approx(2.0) and tri.peak_accel == pytest.approx(4.0)
    assert make_law("trapezoid", duration=1.0, length=1.0).accel_fraction == pytest.approx(1 / 3)


def test_scaled_keeps_shape():
    law = make_law("trapezoid", duration=2.0, length=3.0, accel_fraction=0.2)
    fast = law.scaled(duration=1.0)
    assert isinstance(fast, TrapezoidLaw) and fast.accel_fraction == 0.2 and fast.length == 3.0
    t = np.linspace(0, 1, 11)
    s2, v2, a2 = fast.evaluate(t)
    s1, v1, a1 = law.evaluate(2 * t)
    np.testing.assert_allclose(s2, s1)
    np.testing.assert_allclose(v2, 2 * v1)
    np.testing.assert_allclose(a2, 4 * a1)
    p = make_law("poly5", duration=1.0, length=1.0).scaled(duration=3.0)
    assert isinstance(p, Poly5Law) and p.duration == 3.0


def test_scalar_and_array_evaluation():
    law = make_law("poly5", duration=1.0, length=2.0)
    out = law.evaluate(0.3)
    assert all(isinstance(x, float) for x in out)
    arr = law.evaluate(np.array([0.3]))
    assert all(np.asarray(x).shape == (1,) for x in arr)
    assert arr[0][0] == out[0]
    assert LAWS == ("poly5", "trapezoid")
    assert law.name == "poly5" and make_law("trapezoid", duration=1, length=1).name == "trapezoid"


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(name="poly5", duration=0.0, length=1.0), "duration"),
        (dict(name="poly5", duration=-1.0, length=1.0), "duration"),
        (dict(name="poly5", duration=1.0, length=0.0), "length"),
        (dict(name="trapezoid", duration=1.0, length=-2.0), "length"),
        (dict(name="trapezoid", duration=1.0, length=1.0, accel_fraction=0.0), "accel_fraction"),
        (dict(name="trapezoid", duration=1.0, length=1.0, accel_fraction=0.6), "accel_fraction"),
        (dict(name="poly5", duration=1.0, length=1.0, accel_fraction=0.3), "accel_fraction"),
        (dict(name="cubic", duration=1.0, length=1.0), "law"),
    ],
)
def test_bad_parameters_name_the_parameter(kwargs, word):
    name = kwargs.pop("name")
    with pytest.raises(ValueError, match=word) as info:
        make_law(name, **kwargs)
    msg = str(info.value)
    if word in ("duration", "length"):
        assert (" s" in msg) if word == "duration" else (" m" in msg)


def test_straight_path():
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    assert path.length == pytest.approx(3.9051, abs=5e-5)
    assert math.atan2(path.direction[1], path.direction[0]) == pytest.approx(-0.8761, abs=5e-5)
    assert np.linalg.norm(path.direction) == pytest.approx(1.0)
    np.testing.assert_allclose(path.position(path.length), [4.0, 1.0])
    np.testing.assert_allclose(path.position(0.0), [1.5, 4.0])
    assert path.position(np.zeros((3, 5))).shape == (3, 5, 2)
    s, pts = path.points(5)
    assert s.shape == (5,) and pts.shape == (5, 2)
    np.testing.assert_allclose(pts[2], [2.75, 2.5])
    p3 = StraightPath([0, 0, 0], [1, 2, 2])
    assert p3.length == pytest.approx(3.0) and p3.d == 3
    with pytest.raises(ValueError, match="end"):
        StraightPath([1, 1], [1, 1])
    with pytest.raises(ValueError, match="end"):
        StraightPath([1, 1], [1, 1, 1])


@pytest.mark.parametrize("law", _laws(), ids=lambda l: f"{l.name}-{l.duration}")
def test_scalar_path_agrees_with_array_path(law):
    t = np.linspace(-0.1 * law.duration, 1.1 * law.duration, 301)
    one = np.array([law.evaluate(x) for x in t]).T
    np.testing.assert_allclose(one, np.array(law.evaluate(t)), rtol=1e-14, atol=1e-14 * law.length)

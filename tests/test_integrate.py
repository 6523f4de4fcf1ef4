"""The time grid and the integrators, against independently derived values.

References here never come from wheelsim itself: the textbook circular arc of a constant
twist, a literal Python transcription of the seed's MATLAB loop, a step-by-step SE(2) loop
written with the (sin th / th, (1 - cos th) / th) form of the SE(2) step, and Gauss-Legendre
quadrature of x' = u cos psi - v sin psi with psi known in closed form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wheelsim.errors import OptionError
from wheelsim.simulation.integrate import integrate, integrate_constant
from wheelsim.simulation.timegrid import MAX_STEPS, step_count, time_grid


def textbook_arc(twist, t, initial=(0.0, 0.0, 0.0)):
    """Pose after time t at constant body twist: the circular arc (or line) in closed form."""
    u, v, r = twist
    x0, y0, p0 = initial
    t = np.asarray(t, float)
    if r == 0:
        return np.stack([x0 + t * (u * math.cos(p0) - v * math.sin(p0)),
                         y0 + t * (u * math.sin(p0) + v * math.cos(p0)), np.full_like(t, p0)], axis=-1)
    p = p0 + r * t
    x = x0 + (u / r) * (np.sin(p) - math.sin(p0)) + (v / r) * (np.cos(p) - math.cos(p0))
    y = y0 - (u / r) * (np.cos(p) - math.cos(p0)) + (v / r) * (np.sin(p) - math.sin(p0))
    return np.stack([x, y, p], axis=-1)


def seed_loop(twists, dt, initial):
    """The seed's chapter 1/3 MATLAB loop, line for line in plain Python floats.

    MATLAB (the seed's Mecanum function; chapter 1 has the same body with a fixed zeta)::

        for i = 1:length(t)
            psi = eta(3,i);
            J_psi = [cos(psi) -sin(psi) 0;
                     sin(psi)  cos(psi) 0;
                     0         0        1];
            zeta(:,i) = W*omega;              % chapter 1: zeta = [u;v;r]
            eta_dot(:,i) = J_psi*zeta(:,i);
            eta(:,i+1) = eta(:,i) + dt*eta_dot(:,i);
        end

    ``twists`` holds zeta(:,i) for each i. J_psi*zeta is MATLAB's matrix-vector product,
    each row summed left to right from 0 (what dgemv does for a 3 x 3 matrix); eta is kept
    as a list of columns, 0-based here where MATLAB is 1-based.
    """
    eta = [[float(initial[0]), float(initial[1]), float(initial[2])]]
    for i in range(len(twists)):
        psi = eta[i][2]
        J_psi = [[math.cos(psi), -math.sin(psi), 0.0],
                 [math.sin(psi), math.cos(psi), 0.0],
                 [0.0, 0.0, 1.0]]
        zeta = [float(c) for c in twists[i]]
        eta_dot = [0.0, 0.0, 0.0]
        for row in range(3):
            for col in range(3):
                eta_dot[row] = eta_dot[row] + J_psi[row][col] * zeta[col]
        eta.append([eta[i][row] + dt * eta_dot[row] for row in range(3)])
    return np.array(eta)


def se2_loop(twists, dt, initial):
    """Exact held-twist stepping, one step at a time: the body displacement (dt u sin th/th - dt v (1-cos th)/th,
    dt u (1-cos th)/th + dt v sin th/th) with th = r dt, rotated by psi_k."""
    x, y, psi = initial
    out = [[x, y, psi]]
    for u, v, r in twists:
        th = r * dt
        if abs(th) < 1e-6:
            a, b = 1 - th * th / 6, th / 2 - th ** 3 / 24
        else:
            a, b = math.sin(th) / th, (1 - math.cos(th)) / th
        bx, by = dt * (u * a - v * b), dt * (u * b + v * a)
        x += math.cos(psi) * bx - math.sin(psi) * by
        y += math.sin(psi) * bx + math.cos(psi) * by
        psi += th
        out.append([x, y, psi])
    return np.array(out)


# --------------------------------------------------------------------------------------
# time grid


def test_time_grid_seed():
    t = time_grid(10.0, 0.1)
    assert t.shape == (101,)
    assert t[0] == 0.0 and t[-1] == 10.0
    assert t[3] == 0.3  # the decimal the user meant, not 0.30000000000000004
    assert np.allclose(np.diff(t), 0.1, atol=1e-15)


@pytest.mark.parametrize("duration, dt", [(10, 0.3), (1, 0.7), (0.05, 0.1)])
def test_time_grid_refuses_fractional_steps(duration, dt):
    with pytest.raises(OptionError, match="not a whole number of steps"):
        time_grid(duration, dt)


@pytest.mark.parametrize("duration, dt", [(10, 0), (10, -0.1), (0, 0.1), (-1, 0.1), (math.nan, 0.1),
                                          (10, math.inf), (math.inf, 0.1)])
def test_time_grid_refuses_bad_values(duration, dt):
    with pytest.raises(OptionError):
        time_grid(duration, dt)


def test_time_grid_refuses_too_many_steps_before_allocating():
    with pytest.raises(OptionError, match="1,000,000,000 steps") as info:
        step_count(1e6, 1e-3)
    assert f"{MAX_STEPS:,}" in str(info.value)


def test_tolerance_is_relative_1e9():
    assert step_count(1.0, 1.0 / 3.0) == 3
    assert step_count(10.0 * (1 + 1e-11), 0.1) == 100
    with pytest.raises(OptionError):
        step_count(10.0 * (1 + 1e-7), 0.1)


# --------------------------------------------------------------------------------------
# euler: the seed's loop


def test_euler_reproduces_seed_chapter1():
    """Bit for bit: euler exists to reproduce the seed's numbers, so no tolerance."""
    twists = [(0.1, 0.1, 0.0)] * 101  # the loop runs length(t) = 101 times
    ref = seed_loop(twists, 0.1, (0.0, 0.0, 0.0))[:101]  # and plots the first length(t) poses
    got = integrate(np.array(twists[:100]), 0.1, (0, 0, 0), "euler")
    assert got.shape == ref.shape == (101, 3)
    assert np.array_equal(got, ref), np.flatnonzero(got != ref)
    assert np.allclose(got[-1], [1.0, 1.0, 0.0], rtol=0, atol=1e-12)  # the seed's (1, 1), up to its sums' round-off


def test_euler_equals_literal_loop_for_varying_twists():
    """Bit for bit over three blocks of CHUNK steps, from a turned start: blocks continue exactly."""
    rng = np.random.default_rng(3)
    twists = rng.normal(size=(70_000, 3))
    ref = seed_loop(twists.tolist(), 0.01, (0.3, -0.2, 1.0))
    got = integrate(twists, 0.01, (0.3, -0.2, 1.0), "euler")
    assert np.array_equal(got, ref), np.flatnonzero(got != ref)[:10]


# --------------------------------------------------------------------------------------
# exact: SE(2) arcs


@pytest.mark.parametrize("twist", [(1.0, 0.5, 0.3), (0.2, -0.4, -1.7), (0.5, 0.0, 0.0), (0.0, 0.0, 2.0)])
def test_exact_matches_closed_form_arc_at_dt_1(twist):
    steps = 25
    got = integrate(np.tile(twist, (steps, 1)), 1.0, (0.4, -1.0, 0.7), "exact")
    ref = textbook_arc(twist, np.arange(steps + 1.0), (0.4, -1.0, 0.7))
    assert np.max(np.abs(got - ref)) <= 1e-12


def test_exact_constant_fast_path_matches_closed_form():
    twist = (1.0, 0.5, 0.3)
    got = integrate_constant(twist, 40, 1.0, (0.4, -1.0, 0.7))
    ref = textbook_arc(twist, np.arange(41.0), (0.4, -1.0, 0.7))
    assert np.max(np.abs(got - ref)) <= 1e-12


@pytest.mark.parametrize("steps", [1, 4, 7, 360])
def test_full_circle_returns_to_start(steps):
    r = 0.5
    dt = 2 * math.pi / r / steps
    twist = np.tile([0.8, 0.1, r], (steps, 1))
    for got in (integrate(twist, dt, (1.0, 2.0, 0.3)), integrate_constant(twist[0], steps, dt, (1.0, 2.0, 0.3))):
        assert np.allclose(got[-1, :2], [1.0, 2.0], atol=1e-12)
        assert got[-1, 2] == pytest.approx(0.3 + 2 * math.pi, abs=1e-12)


def test_exact_equals_stepwise_se2_loop_for_varying_twists():
    rng = np.random.default_rng(7)
    twists = rng.normal(size=(70_000, 3)) * [1.0, 1.0, 3.0]
    twists[::5, 2] = 0.0  # straight steps mixed in
    twists[1::7, 2] = 1e-9  # and nearly straight ones
    ref = se2_loop(twists.tolist(), 0.05, (0.1, 0.2, -0.5))
    got = integrate(twists, 0.05, (0.1, 0.2, -0.5))
    scale = 1 + np.abs(ref).max()
    assert np.max(np.abs(got - ref)) <= 1e-12 * scale


def test_exact_is_exact_for_held_twists_whatever_dt():
    # two held steps of 1 s each equal the arcs chained by hand
    first, second = (1.0, 0.0, math.pi / 2), (0.0, 1.0, -math.pi)
    got = integrate(np.array([first, second]), 1.0)
    mid = textbook_arc(first, [1.0])[0]
    end = textbook_arc(second, [1.0], mid)[0]
    assert np.allclose(got[1], mid, atol=1e-15) and np.allclose(got[2], end, atol=1e-14)


def test_long_run_accumulates_little_round_off():
    # 2e6 steps round a unit circle ~318 times; a plain running sum drifts ~1e-9 here
    steps, dt, twist = 2_000_000, 1e-3, (1.0, 0.0, 1.0)
    got = integrate(np.broadcast_to(twist, (steps, 3)), dt)
    ref = textbook_arc(twist, [steps * dt])[0]
    assert np.max(np.abs(got[-1] - ref)) < 1e-11


# --------------------------------------------------------------------------------------
# convergence on a time-varying twist


def _linear_twist(t):
    """u, v, r linear in time (knot values at t)."""
    t = np.asarray(t, float)
    return np.stack([0.5 + 0.3 * t, 0.2 - 0.1 * t, 0.4 + 0.25 * t], axis=-1)


def _reference_final_pose(T, psi0=0.1):
    """x(T), y(T), psi(T) for the linear twist by Gauss-Legendre quadrature (psi is quadratic)."""
    nodes, weights = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(0.0, T, 401)
    a, b = edges[:-1, None], edges[1:, None]
    t = (0.5 * (b - a) * nodes + 0.5 * (a + b)).ravel()
    w = (0.5 * (b - a) * weights).ravel()
    u, v = 0.5 + 0.3 * t, 0.2 - 0.1 * t
    psi = psi0 + 0.4 * t + 0.125 * t * t
    return np.array([w @ (u * np.cos(psi) - v * np.sin(psi)), w @ (u * np.sin(psi) + v * np.cos(psi)),
                     psi0 + 0.4 * T + 0.125 * T * T])


def _order(method):
    T = 4.0
    ref = _reference_final_pose(T)
    steps = np.array([25, 50, 100, 200])
    errors = []
    for n in steps:
        knots = _linear_twist(np.linspace(0, T, n + 1))
        pose = integrate(knots, T / n, (0.0, 0.0, 0.1), method, interp="linear")
        errors.append(np.linalg.norm(pose[-1] - ref))
    return np.polyfit(np.log(T / steps), np.log(errors), 1)[0], errors


def test_euler_converges_at_first_order():
    slope, _ = _order("euler")
    assert 0.9 < slope < 1.1


def test_rk4_converges_at_fourth_order():
    slope, errors = _order("rk4")
    assert 3.8 < slope < 4.2
    assert errors[-1] < 1e-7


def test_exact_refuses_linear_interpolation():
    with pytest.raises(OptionError, match="rk4"):
        integrate(_linear_twist([0, 1, 2]), 1.0, method="exact", interp="linear")


def test_rk4_on_held_twists_converges_to_exact():
    rng = np.random.default_rng(1)
    held = rng.normal(size=(50, 3))
    ref = integrate(held, 0.2)  # exact for held twists (checked against se2_loop above)
    errors = []
    for split in (1, 2, 4):
        fine = np.repeat(held, split, axis=0)
        errors.append(np.abs(integrate(fine, 0.2 / split, method="rk4")[-1] - ref[-1]).max())
    assert errors[0] / errors[1] > 12 and errors[1] / errors[2] > 12  # ~16 for fourth order


# --------------------------------------------------------------------------------------
# shapes and refusals


@pytest.mark.parametrize("twists", [np.zeros((0, 3)), np.zeros((5, 2)), np.zeros(3), np.zeros((2, 3, 1))])
def test_refuses_bad_shapes(twists):
    with pytest.raises(OptionError):
        integrate(twists, 0.1)


def test_refuses_unknown_method_and_bad_initial():
    with pytest.raises(OptionError, match="exact, euler or rk4"):
        integrate(np.zeros((3, 3)), 0.1, method="verlet")
    with pytest.raises(OptionError):
        integrate(np.zeros((3, 3)), 0.1, initial=(0, 0))
    with pytest.raises(OptionError):
        integrate(np.zeros((3, 3)), 0.0)


def test_row_zero_is_the_initial_pose():
    for method in ("exact", "euler", "rk4"):
        got = integrate(np.ones((3, 3)), 0.1, (1.0, 2.0, 3.0), method)
        assert got.shape == (4, 3)
        assert got[0].tolist() == [1.0, 2.0, 3.0]


# --------------------------------------------------------------------------------------
# properties

finite = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(u=finite, v=finite, r=st.floats(-3.0, 3.0).filter(lambda r: abs(r) > 0.05),
       dt=st.floats(0.01, 1.0), steps=st.integers(1, 300), psi0=st.floats(-4.0, 4.0))
def test_property_exact_constant_twist_is_the_arc(u, v, r, dt, steps, psi0):
    got = integrate(np.broadcast_to((u, v, r), (steps, 3)), dt, (0.5, -0.5, psi0))
    ref = textbook_arc((u, v, r), np.arange(steps + 1) * dt, (0.5, -0.5, psi0))
    # the textbook form divides by r: allow for its own cancellation as well as ours
    assert np.max(np.abs(got - ref)) <= 1e-11 * (1 + abs(u) + abs(v)) / min(1.0, abs(r)) * (1 + steps * dt)


@settings(max_examples=40, deadline=None)
@given(u=finite, v=finite, r=st.floats(-2.0, 2.0).filter(lambda r: abs(r) > 0.2), psi0=st.floats(-4.0, 4.0))
def test_property_euler_converges_at_first_order(u, v, r, psi0):
    T = 2.0
    ref = textbook_arc((u, v, r), [T], (0.0, 0.0, psi0))[0]
    errors = [np.linalg.norm(integrate(np.broadcast_to((u, v, r), (n, 3)), T / n, (0.0, 0.0, psi0), "euler")[-1] - ref)
              for n in (400, 800)]
    if errors[0] < 1e-9:  # u = v = 0: only psi, which euler sums exactly
        return
    assert 1.8 < errors[0] / errors[1] < 2.2


@pytest.mark.parametrize("top", [1e-6, 1e-4, 1e-3, 1e-2, 0.1, 0.25, 3.0])
def test_sinc_matches_an_exact_rational_series(top):
    """sinc(h) against sin(h)/h summed in exact rational arithmetic (20 terms, far past the
    last bit), rounded once: within half an ulp plus the polynomial's own rounding (1 ulp),
    whatever number of terms the magnitude lets it keep."""
    from fractions import Fraction

    from wheelsim.simulation.se2 import sinc

    rng = np.random.default_rng(11)
    h = rng.uniform(-top, top, 400)
    h[0] = top
    got = sinc(h)
    for x, y in zip(h.tolist(), got.tolist()):
        q = Fraction(x)
        ref = float(sum(Fraction((-1) ** k, math.factorial(2 * k + 1)) * q ** (2 * k) for k in range(20)))
        assert abs(y - ref) <= math.ulp(ref), (x, y, ref)


def test_exact_scratch_kept_between_calls_leaves_no_trace():
    """The exact integrator keeps its scratch buffers for the next call of the same shape (a
    drift study calls it thousands of times). Every one must be written before it is read:
    with all of them poisoned by NaN between two calls, the second gives the first's numbers,
    for blocks of every length, and so does a call after one on other twists."""
    from wheelsim.simulation import integrate as module

    rng = np.random.default_rng(3)
    first, other = (rng.normal(0.0, 0.3, (5, 7000, 3)) for _ in range(2))  # 7000 steps: the last block short
    expected = integrate(first, 0.1, (1.0, -2.0, 0.5))
    kept = [buf for bufs in module._SCRATCH.sets.values() for buf in bufs]
    assert kept  # the buffers are kept, so the poison below reaches them
    for buf in kept:
        buf.fill(np.nan)
    assert np.array_equal(integrate(first, 0.1, (1.0, -2.0, 0.5)), expected)
    integrate(other * 40.0, 0.1, (3.0, 1.0, -7.0))
    assert np.array_equal(integrate(first, 0.1, (1.0, -2.0, 0.5)), expected)

"""Washout time simulation: linear agreement, final value, the tilt-rate limit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from emdopt.motion import simulate_washout
from emdopt.tasks import TaskHistory
from emdopt.washout import OUTPUTS, state_space


def _history(t, q=None, fx=None, fz=None):
    zero = np.zeros_like(t)
    y = np.stack([zero if v is None else v for v in (q, fx, fz)], axis=1)
    return TaskHistory("synthetic", t, np.zeros((len(t), 4)), y, np.zeros((len(t), 2)), zero, zero, zero, 20.0)


def test_third_order_returns_to_neutral_after_step(washouts):
    # a 1 m/s^2 step in fz (after a quiet first sample): z_s back to 0, heave stroke used meanwhile
    t = np.arange(0, 60, 0.01)
    fz = np.where(t > 0.5, 1.0, 0.0)
    m = simulate_washout(washouts["emd-ch47"], _history(t, fz=fz))
    assert np.max(np.abs(m.pose.z)) > 0.05
    assert abs(m.pose.z[-1]) < 1e-4 and abs(m.pose.zd[-1]) < 1e-4
    # and a surge step: x_s back to 0 as well (third-order surge of set C)
    m = simulate_washout(washouts["emd-ch47"], _history(t, fx=0.2 * (t > 0.5)))
    assert np.max(np.abs(m.pose.x)) > 0.01 and abs(m.pose.x[-1]) < 1e-4


def test_linear_simulation_matches_lsim(washouts):
    """Without the rate limit the simulator is the linear washout (scipy lsim as reference)."""
    w = washouts["stoev"]
    t = np.arange(0, 20, 0.005)
    q = np.radians(2) * np.sin(0.9 * t) * (1 - np.exp(-t))
    fx = 0.3 * np.sin(0.4 * t) ** 2
    fz = 0.5 * np.sin(2.1 * t) * np.exp(-0.1 * t)
    m = simulate_washout(w, _history(t, q, fx, fz), rate_limit=False)
    ss = state_space(w.structure, w.params)
    idx = [OUTPUTS.index(o) for o in ("q_s", "fx_s", "fz_s", "x_s", "z_s", "theta_s")]
    u = np.stack([q, fx, fz], 1)
    got = np.column_stack([m.felt, m.pose.x, m.pose.z, m.pose.theta])
    # scipy's own zero-order-hold simulation of the same continuous system: equal to round-off
    _, y, _ = signal.lsim((ss.A, ss.B, ss.C[idx], ss.D[idx]), u, t, interp=False)
    err = np.max(np.abs(got - y), axis=0) / np.max(np.abs(y), axis=0)
    assert np.all(err < 1e-9), err
    # against linear interpolation of the input the difference is the half-step hold delay, O(dt)
    _, y_lin, _ = signal.lsim((ss.A, ss.B, ss.C[idx], ss.D[idx]), u, t)
    err = np.max(np.abs(got - y_lin), axis=0) / np.max(np.abs(y_lin), axis=0)
    assert np.all(err < 0.02), err


def test_tilt_rate_limit_holds(washouts):
    w = washouts["stoev"]  # fast tilt low-pass (2.5 rad/s)
    t = np.arange(0, 20, 0.01)
    fx = np.where(t > 1.0, 2.0, 0.0)  # a 2 m/s^2 step asks for a fast 8 deg tilt
    lim = simulate_washout(w, _history(t, fx=fx))
    lin = simulate_washout(w, _history(t, fx=fx), rate_limit=False)
    rate = np.diff(lim.tilt) / 0.01
    assert lim.tilt_rate_limited and not lin.tilt_rate_limited
    assert np.max(np.abs(rate)) <= w.tilt_rate_limit * (1 + 1e-9)
    assert np.max(np.abs(np.diff(lin.tilt) / 0.01)) > 2 * w.tilt_rate_limit
    assert np.max(np.abs(rate)) == pytest.approx(math.radians(3.0), rel=1e-9)  # it rides the limit
    # the limited tilt still reaches the same final attitude K_x/g fx
    assert lim.tilt[-1] == pytest.approx(0.7 * 2.0 / 9.81, rel=1e-3)


def test_starts_at_rest_in_neutral(washouts, model20):
    from emdopt.io.config import get_task
    from emdopt.tasks import run_task

    h = run_task(get_task("accel-decel").with_timing(step_s=0.05), model20)
    m = simulate_washout(washouts["emd-ch47"], h)
    assert m.pose.x[0] == 0 and m.pose.z[0] == 0 and m.pose.theta[0] == 0
    # the washout sees the signals relative to the steady start (hover, 20 kt below the trim)
    np.testing.assert_array_equal(m.vehicle, h.outputs - h.start_outputs)
    np.testing.assert_allclose(m.vehicle[0], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.vehicle, h.outputs - h.outputs[0], rtol=0, atol=1e-12)


def test_task_from_trim_is_not_shifted(washouts, model20):
    """A task that starts in trim hands the washout its perceived signals unshifted: a collective
    step at t = 0 reaches the washout as a step, not as zero."""
    from emdopt.tasks import Task, run_task

    h = run_task(Task("step-at-0", "collective-step", 10.0, 0.01, {"start_s": 0.0}), model20)
    assert h.start_outputs is None and np.max(np.abs(h.outputs[0])) > 0
    m = simulate_washout(washouts["emd-ch47"], h)
    np.testing.assert_array_equal(m.vehicle, h.outputs)

"""Tasks on the linear CH-47: exact simulation, the accel-decel pilot, task files."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from emdopt.config import available, get_task, load_task
from emdopt.constants import KNOT
from emdopt.errors import ConfigError
from emdopt.tasks import Task, accelerating, equilibrium, run_task


def test_mode_excitation_is_the_analytic_free_response(model20, fastest_mode):
    """Exact discretisation: x(t) = Re(c v exp(lambda t)), peak pitch rate as stated."""
    task = Task("m", "mode-excitation", 6.0, 0.02, {"peak_pitch_rate_deg_s": 3.0})
    h = run_task(task, model20)
    iq = model20.state_index("q")
    v = fastest_mode.eigenvector / fastest_mode.eigenvector[iq]
    analytic = np.real(np.exp(fastest_mode.eigenvalue * h.t)[:, None] * v[None, :])
    scale = np.radians(3.0) / np.max(np.abs(analytic[:, iq]))
    np.testing.assert_allclose(h.states, scale * analytic, atol=1e-12)
    assert np.max(np.abs(h.outputs[:, 0])) == pytest.approx(np.radians(3.0), rel=1e-12)


def test_collective_step_matches_scipy(model20):
    task = get_task("collective-step").with_timing(step_s=0.05)
    h = run_task(task, model20)
    sys = signal.StateSpace(model20.A, model20.B[:, [0]], model20.C, model20.D[:, [0]])
    dsys = signal.cont2discrete((sys.A, sys.B, sys.C, sys.D), 0.05, method="zoh")
    _, y, _ = signal.dlsim(dsys, h.controls[:, [0]], t=h.t)
    np.testing.assert_allclose(h.outputs, y, atol=1e-12)


def test_equilibria_are_steady(model20):
    x, u = equilibrium(model20, 2.0)
    np.testing.assert_allclose(model20.A @ x + model20.B @ u, 0, atol=1e-12)
    xa, ua = accelerating(model20)
    xe, _ = equilibrium(model20, 1.0)
    np.testing.assert_allclose(model20.A @ xa + model20.B @ ua, xe, atol=1e-12)


def test_accel_decel_pilot(model20):
    """The simulated pilot reaches about 30 kt, stops at the 400 m target, holds height."""
    task = get_task("accel-decel").with_timing(step_s=0.02)
    h = run_task(task, model20)
    assert h.ground_speed.max() / KNOT == pytest.approx(30.0, abs=1.5)
    assert abs(h.ground_speed[-1]) / KNOT < 0.5          # hover at the end (0.5 kt)
    assert h.distance[-1] == pytest.approx(400.0, abs=10.0)  # stopped over the target (10 m)
    assert np.max(np.abs(h.height)) < 15 * 0.3048         # height below 50 ft, held within 15 ft
    stray = h.stray()
    assert stray["ground_speed_kt"][1] > 28 and stray["max_delta_u_m_s"] == pytest.approx(20 * KNOT, abs=1.0)


def test_cyclic_doublet_input(model20):
    h = run_task(get_task("cyclic-doublet"), model20)
    th1s = h.controls[:, 1]
    assert th1s.max() == pytest.approx(5.0) and th1s.min() == pytest.approx(-5.0)
    assert np.sum(th1s > 0) == np.sum(th1s < 0)  # equal halves
    assert np.max(np.abs(h.outputs[:, 0])) > 0


TASK_CASES = [
    ("bad-kind", "name: t\nkind: loop\nduration_s: 10\nstep_s: 0.01\n", "kind: expected one of accel-decel"),
    ("zero-step", "name: t\nkind: collective-step\nduration_s: 10\nstep_s: 0\n", "step_s: must be in (0, 1] s"),
    ("step-too-long", "name: t\nkind: collective-step\nduration_s: 1\nstep_s: 0.9\n", "step_s: must be at most half"),
    ("unknown-parameter", "name: t\nkind: collective-step\nduration_s: 10\nstep_s: 0.01\nparameters: {period_s: 2}\n",
     "parameters.period_s: unknown key"),
    ("bad-mode", "name: t\nkind: mode-excitation\nduration_s: 10\nstep_s: 0.01\nparameters: {mode: slow}\n",
     "parameters.mode: expected 'fastest' or a mode index"),
    ("missing-duration", "name: t\nkind: collective-step\nstep_s: 0.01\n", "duration_s: missing required key"),
    ("negative-amplitude", "name: t\nkind: collective-step\nduration_s: 10\nstep_s: 0.01\nparameters: {amplitude: -1}\n",
     "parameters.amplitude: must be > 0"),
]


@pytest.mark.parametrize("text,message", [c[1:] for c in TASK_CASES], ids=[c[0] for c in TASK_CASES])
def test_bad_task_file(tmp_path, text, message):
    p = tmp_path / "t.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_task(p)
    assert message in str(err.value) and str(p) in str(err.value)


def test_accel_decel_too_short(model20):
    task = Task("short", "accel-decel", 60, 0.05, {"distance_m": 100.0})
    with pytest.raises(ConfigError, match="distance_m 100 m is too short"):
        run_task(task, model20)


def test_shipped_tasks():
    assert set(available("tasks")) >= {"accel-decel", "mode-excitation", "cyclic-doublet", "collective-step"}

"""The tuner's workspace constraints: smooth peaks over time of the platform's limited signals.

Each constraint is a smooth upper bound of the peak over a task of one or more signals,
``s log sum_k exp(v_k / s)``, where the signals are washout outputs or leg lengths, with a sign and
optionally a finite difference in time (velocities, accelerations). :func:`describe` lists them
once for a problem; :class:`NumericPeaks` evaluates them with exact first derivatives and the
exact Hessian of any weighted sum (the Lagrangian), from :mod:`emdopt.tuning.sensitivity`; the symbolic
formulation of :mod:`emdopt.tuning.tune` builds the same list as CasADi expressions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..hexapod import LegCurvature, PoseCurvature, leg_derivatives  # noqa: F401  (re-exported)
from .sensitivity import TaskInput, WashoutSensitivity

SIGNALS = ("x_s", "z_s", "theta_s", "xd_s", "zd_s", "q_s", "q_tc", "fx_s", "fz_s")
"""Washout outputs the constraints and the perceived task error use; the platform's limited signals
(a hexapod's leg lengths) follow them as signals 9 .. 14."""

LATERAL_SIGNALS = ("y_s", "phi_s", "psi_s", "yd_s", "p_s", "r_s", "p_tc", "fy_s")
"""Washout outputs a six-axis problem adds after :data:`SIGNALS` (sway, roll and yaw attitude, sway
rate, roll and yaw rate, roll tilt-coordination rate, sway specific force)."""

SIGNALS_6 = SIGNALS + LATERAL_SIGNALS
"""The washout outputs of a six-axis problem."""

N_OUT = len(SIGNALS)


def signals_of(six_axis: bool = False) -> tuple[str, ...]:
    """The washout outputs a problem computes: :data:`SIGNALS`, or :data:`SIGNALS_6` in six axes."""
    return SIGNALS_6 if six_axis else SIGNALS


@dataclass(frozen=True)
class Peak:
    """One constraint: ``smooth * log sum exp(sign * D^diff signal / smooth) <= upper``."""

    task: int
    terms: tuple[tuple[int, float], ...]  # (signal index, sign)
    diff: int  # 0: the signal, 1: its first difference / step, 2: second difference / step^2
    smooth: float
    upper: float
    with_margin: bool  # the length margin is subtracted from the upper bound at solve time
    tilt: bool  # the tilt-rate constraint (scaled at solve time)
    usage: tuple[float, float] | None = None  # stroke fraction = a * g + b
    roll_tilt: bool = False  # the roll tilt-rate constraint (scaled at solve time)


def describe(structure, platform, samples: Sequence[int], check_rates: bool, tilt_rate_limit: float,
             smoothing: float, room: float, six_axis: bool = False,
             roll_tilt_rate_limit: float | None = None) -> list[Peak]:
    """The constraints of a tuning problem, task by task (``samples``: each task's length at the
    NLP step; a difference needs more samples than its order): the platform's limits
    (:meth:`emdopt.platform.HexapodPlatform.limit_rows`, :meth:`emdopt.platform.BoxPlatform.limit_rows`)
    and the tilt-rate limit of each tilt coordination (pitch; in six axes also roll, with
    ``roll_tilt_rate_limit`` [rad/s], default ``tilt_rate_limit``). Each row's smoothing is
    ``smoothing`` times the row's scale (for the legs the platform's room to its nearest limit,
    ``room``, which the platform states itself)."""
    names = signals_of(six_axis) + platform.limited_signals(six_axis)
    index = {nm: i for i, nm in enumerate(names)}
    roll_limit = tilt_rate_limit if roll_tilt_rate_limit is None else roll_tilt_rate_limit
    peaks: list[Peak] = []
    for t, N in enumerate(samples):
        for row in platform.limit_rows(six_axis, check_rates, N):
            peaks.append(Peak(t, tuple((index[nm], sg) for nm, sg in row.terms), row.diff, smoothing * row.scale,
                              row.upper, row.with_margin, False, row.usage))
        if structure.tilt:
            q = index["q_tc"]
            peaks.append(Peak(t, ((q, 1.0), (q, -1.0)), 0, smoothing * tilt_rate_limit, tilt_rate_limit, False, True))
        if six_axis and structure.roll_tilt:
            p = index["p_tc"]
            peaks.append(Peak(t, ((p, 1.0), (p, -1.0)), 0, smoothing * roll_limit, roll_limit, False, False,
                              roll_tilt=True))
    return peaks


def difference(v: np.ndarray, order: int, h: float) -> np.ndarray:
    """Finite difference along the first axis (order 0, 1 or 2), divided by ``h^order``."""
    if order == 0:
        return v
    if order == 1:
        return (v[1:] - v[:-1]) / h
    return (v[2:] - 2 * v[1:-1] + v[:-2]) / (h * h)


def difference_adjoint(w: np.ndarray, order: int, h: float, N: int) -> np.ndarray:
    """Transpose of :func:`difference`: weights on the differences to weights on the samples."""
    if order == 0:
        return w
    out = np.zeros((N,) + w.shape[1:])
    if order == 1:
        out[1:] += w / h
        out[:-1] -= w / h
    else:
        out[2:] += w / (h * h)
        out[1:-1] -= 2 * w / (h * h)
        out[:-2] += w / (h * h)
    return out


@dataclass
class _Group:
    """The constraints of one task with one difference order, vectorised: each column is one
    term (signal, sign) of one row; ``starts`` are the rows' first columns."""

    task: int
    diff: int
    rows: np.ndarray
    cols: np.ndarray  # signal index per column
    signs: np.ndarray
    row_of: np.ndarray  # row (position in rows) per column
    starts: np.ndarray
    smooth: np.ndarray  # per row


class NumericPeaks:
    """Values, Jacobian and Lagrangian Hessians of the peak constraints, vectorised.

    Parameters
    ----------
    sensitivity : WashoutSensitivity
        On the outputs :data:`SIGNALS`.
    inputs : sequence of ndarray
        Each task's washout input (samples x 3) at the NLP step.
    peaks : list of Peak
    platform
        A hexapod (legs are computed) or a box platform.
    step : float
        The NLP step [s] (for the finite differences).
    task_cost : PerceivedTaskCost, optional
        A cost term on the same tasks, evaluated from the same sensitivities (:meth:`cost`,
        :meth:`cost_gradient`, and its weight in :meth:`hessian`). ``inputs`` may hold tasks that
        carry no constraint, only this cost.
    """

    def __init__(self, sensitivity: WashoutSensitivity, inputs: Sequence[np.ndarray], peaks: Sequence[Peak],
                 platform, step: float, task_cost: "PerceivedTaskCost | None" = None,
                 six_axis: bool = False) -> None:
        self.task_cost = task_cost
        self.sens = sensitivity
        self.tasks = [TaskInput(U) for U in inputs]
        self.peaks = list(peaks)
        self.platform = platform
        signals = signals_of(six_axis)
        self.n_out = len(signals)
        self.n_limited = len(platform.limited_signals(six_axis))
        # the pose columns the platform's limited signals depend on (a slice when contiguous)
        cols = [signals.index(nm) for nm in platform.pose_signals(six_axis)]
        contiguous = bool(cols) and cols == list(range(cols[0], cols[0] + len(cols)))
        self._pose = slice(cols[0], cols[0] + len(cols)) if contiguous else np.array(cols, dtype=int)
        self.n_signals = self.n_out + self.n_limited
        self.h = step
        self.p = sensitivity.p
        self.groups = []
        for t in range(len(self.tasks)):
            for d in (0, 1, 2):
                rows = [n for n, pk in enumerate(self.peaks) if pk.task == t and pk.diff == d]
                if not rows:
                    continue
                cols, signs, row_of, starts = [], [], [], []
                for k, n in enumerate(rows):
                    starts.append(len(cols))
                    for b, sg in self.peaks[n].terms:
                        cols.append(b)
                        signs.append(sg)
                        row_of.append(k)
                self.groups.append(_Group(t, d, np.array(rows), np.array(cols), np.array(signs, dtype=float),
                                          np.array(row_of), np.array(starts),
                                          np.array([self.peaks[n].smooth for n in rows])))
        self._key: bytes | None = None
        self._order = -1
        self._cost = self._cost_gradient = None  # (the point's results, value / gradient)
        self.evaluations = 0

    def _evaluate(self, theta: np.ndarray, order: int) -> None:
        key = np.asarray(theta, dtype=float).tobytes()
        if key == self._key and self._order >= order:
            return
        self.evaluations += 1
        order = 2 if order >= 1 else 0  # the Hessian nearly always follows the Jacobian at a point
        known = key == self._key  # the peaks here are known from a values-only call (a trial point)
        res = self.sens.evaluate(theta, self.tasks, order)
        for r in res:
            Y = r.Y
            if not self.n_limited:
                r.S, r.dS, r.legs = Y, r.dY, None
            elif not order:
                r.S = np.concatenate([Y, self.platform.limited_values(Y[:, self._pose])], axis=1)
            else:
                L, JL, curvature = self.platform.limited_derivatives(Y[:, self._pose])
                r.S = np.concatenate([Y, L], axis=1)
                r.dS = np.concatenate([r.dY, np.matmul(JL, r.dY[:, self._pose, :])], axis=1)
                r.legs = (JL, curvature)
        if known:
            g, pis = self._g, self._pi
        else:
            g, pis = np.empty(len(self.peaks)), []
            for gr in self.groups:
                V = difference(res[gr.task].S[:, gr.cols] * gr.signs, gr.diff, self.h)  # (K, columns)
                top = np.maximum.reduceat(V.max(axis=0), gr.starts)
                e = np.exp((V - top[gr.row_of]) / gr.smooth[gr.row_of])
                tot = np.add.reduceat(e.sum(axis=0), gr.starts)
                g[gr.rows] = top + gr.smooth * np.log(tot)
                pis.append(e / tot[gr.row_of])  # softmax weights of each row over its samples and terms
        J = np.zeros((len(self.peaks), self.p)) if order else None
        self._pi, self._dV = pis, []
        if order:
            for gr, pi in zip(self.groups, pis):
                r = res[gr.task]
                # gradient: sum_k pi_k dV_k = sum_k (D^T pi)_k sign dS_k
                dV = difference(r.dS[:, gr.cols, :] * gr.signs[None, :, None], gr.diff, self.h)  # (K, cols, p)
                Jc = np.matmul(pi.T[:, None, :], dV.transpose(1, 0, 2))[:, 0, :]
                J[gr.rows] = np.add.reduceat(Jc, gr.starts, axis=0)
                self._dV.append(dV)
        self._res, self._g, self._J = res, g, J
        self._key, self._order = key, order

    def values(self, theta: np.ndarray) -> np.ndarray:
        self._evaluate(theta, 0)
        return self._g.copy()

    def jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._evaluate(theta, 1)
        return self._g.copy(), self._J.copy()

    def cost(self, theta: np.ndarray) -> float:
        """Value of the task cost (0 without one)."""
        if self.task_cost is None:
            return 0.0
        self._evaluate(theta, 0)
        if self._cost is None or self._cost[0] is not self._res:
            self._cost = (self._res, self.task_cost.value(self._res))
        return self._cost[1]

    def cost_gradient(self, theta: np.ndarray) -> tuple[float, np.ndarray]:
        """Value and gradient of the task cost."""
        if self.task_cost is None:
            return 0.0, np.zeros(self.p)
        self._evaluate(theta, 1)
        if self._cost_gradient is None or self._cost_gradient[0] is not self._res:
            self._cost_gradient = (self._res, self.task_cost.gradient(self._res))
        return self.cost(theta), self._cost_gradient[1].copy()

    def hessian(self, theta: np.ndarray, mu: np.ndarray, sigma: float = 0.0) -> np.ndarray:
        """``sum_n mu_n d2 g_n / dtheta^2 + sigma d2 J / dtheta^2`` (parameters x parameters), with
        ``J`` the task cost."""
        self._evaluate(theta, 2)
        mu = np.asarray(mu, dtype=float)
        H = np.zeros((self.p, self.p))
        weights = [np.zeros((r.N, self.n_signals)) for r in self._res]
        if self.task_cost is not None and sigma:
            H += self.task_cost.hessian(self._res, sigma, weights)
        for gr, pi, dV in zip(self.groups, self._pi, self._dV):
            m = mu[gr.rows]
            if not np.any(m):
                continue
            r = self._res[gr.task]
            # curvature of the log-sum-exp: (sum pi dV dV^T - grad grad^T) / s, row by row
            c = (m / gr.smooth)[gr.row_of]
            flat = dV.reshape(-1, self.p)
            H += flat.T @ (flat * (pi * c).reshape(-1, 1))
            Jr = self._J[gr.rows]
            H -= Jr.T @ (Jr * (m / gr.smooth)[:, None])
            # weights on the signals' own second derivatives, through the difference's transpose
            w = difference_adjoint(pi, gr.diff, self.h, r.N) * (gr.signs * m[gr.row_of])
            np.add.at(weights[gr.task].T, gr.cols, w.T)
        for r, w in zip(self._res, weights):
            wY = w[:, :self.n_out].copy()
            if r.legs is not None:
                JL, curvature = r.legs
                wL = w[:, self.n_out:]
                wY[:, self._pose] += np.matmul(wL[:, None, :], JL)[:, 0, :]
                M = curvature.weighted(wL)  # (N, k, k) for a pose of k components
                dYp = r.dY[:, self._pose, :]
                H += np.tensordot(dYp, np.matmul(M, dYp), ([0, 1], [0, 1]))
            if np.any(wY):
                H += r.contract(wY)
        return H


class PerceivedTaskCost:
    """Mean square perceived error along tasks, with exact derivatives from the washout's.

    ``J = sum_t sum_c mean_k e_{t,c,k}^2`` with ``e = (F_c y_s,c - F_c y_v,c) / T_c``: ``F_c`` the
    perception filter of channel c (:meth:`emdopt.perception.PerceptionModel.filter`, discretised
    at the NLP step), ``T_c`` its threshold. The vehicle side is constant; the simulator side is a
    linear filter of the washout output, so ``de/dtheta = F_c(dy_s,c/dtheta) / T_c`` and the
    second-derivative part of the Hessian is the washout's second derivatives contracted with
    ``v = F_c^T e`` (docs/perception.md, "As one more stage after the washout").

    Parameters
    ----------
    perception : PerceptionModel
    inputs : sequence of ndarray
        Each task's washout input (samples x 3: q_v [rad/s], fx_v, fz_v [m/s^2]; six-axis samples
        x 6, then p_v, r_v [rad/s], fy_v [m/s^2]) at the NLP step.
    tasks : sequence of int
        Position of each of these tasks in the sensitivity's task list.
    step : float
        NLP step [s].
    hold : str
        Hold of the perception filters (:data:`emdopt.perception.HOLDS`).
    six_axis : bool
        Judge the six cues q, fx, fz, p, r, fy (the perception model needs the lateral channels).
    """

    def __init__(self, perception, inputs: Sequence[np.ndarray], tasks: Sequence[int], step: float,
                 hold: str | None = None, six_axis: bool = False) -> None:
        from ..perception import CHANNELS, DEFAULT_HOLD
        from ..washout import SIX_AXIS_CUES

        channels = SIX_AXIS_CUES if six_axis else CHANNELS
        self.channels = channels
        self.filters = [perception.filter(c, step, hold or DEFAULT_HOLD) for c in channels]
        self.thresholds = np.array([perception.threshold(c) for c in channels])
        self.cols = [signals_of(six_axis).index(f"{c}_s") for c in channels]
        self.tasks = list(tasks)
        self.reference = [np.stack([F.apply(np.asarray(U, dtype=float)[:, k]) for k, F in enumerate(self.filters)], axis=1)
                          for U in inputs]
        self._memo = None  # (the results, their errors, filtered derivatives): one point's work

    def errors(self, res) -> list[np.ndarray]:
        """Perceived errors ``e`` (samples x channels) [threshold units] of each task."""
        memo = self._memo
        if memo is not None and memo[0] is res:
            # the value, gradient and Hessian at one point filter the same outputs once
            return [e.copy() for e in memo[1]]
        out = []
        for t, ref in zip(self.tasks, self.reference):
            Y = res[t].Y
            out.append(np.stack([F.apply(Y[:, col]) for F, col in zip(self.filters, self.cols)], axis=1) - ref)
        out = [e / self.thresholds for e in out]
        self._memo = (res, [e.copy() for e in out], {})
        return out

    def _filtered_derivatives(self, res, t: int, k: int) -> np.ndarray:
        """``F_c(dy_s,c / dtheta) / T_c`` of task ``t``, channel ``k`` (samples x parameters)."""
        self.errors(res)
        cache = self._memo[2]
        if (t, k) not in cache:
            cache[(t, k)] = self.filters[k].apply(res[t].dY[:, self.cols[k], :]) / self.thresholds[k]
        return cache[(t, k)]

    def terms(self, res) -> np.ndarray:
        """``mean_k e^2`` per task and channel (tasks x channels)."""
        return np.array([np.mean(e * e, axis=0) for e in self.errors(res)])

    def value(self, res) -> float:
        return float(self.terms(res).sum())

    def gradient(self, res) -> np.ndarray:
        g = 0.0
        for t, e in zip(self.tasks, self.errors(res)):
            N = e.shape[0]
            for k in range(len(self.filters)):
                de = self._filtered_derivatives(res, t, k)
                g = g + (2.0 / N) * (e[:, k] @ de)
        return np.asarray(g, dtype=float)

    def hessian(self, res, sigma: float, weights: list[np.ndarray]) -> np.ndarray:
        """``sigma`` times the Gauss-Newton part ``(2/N) sum de de^T``; the part with the washout's
        second derivatives goes into ``weights`` (per task, samples x signals) to be contracted."""
        H = 0.0
        for t, e in zip(self.tasks, self.errors(res)):
            N = e.shape[0]
            for k, (F, col) in enumerate(zip(self.filters, self.cols)):
                de = self._filtered_derivatives(res, t, k)
                H = H + (2.0 * sigma / N) * (de.T @ de)
                weights[t][:, col] += (2.0 * sigma / N) * F.adjoint(e[:, k]) / self.thresholds[k]
        return np.asarray(H, dtype=float)

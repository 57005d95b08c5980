"""The tuner's workspace constraints: smooth peaks over time of the platform's limited signals.

Each constraint is a smooth upper bound of the peak over a task of one or more signals,
``s log sum_k exp(v_k / s)``, where the signals are washout outputs or leg lengths, with a sign and
optionally a finite difference in time (velocities, accelerations). :func:`describe` lists them
once for a problem; :class:`NumericPeaks` evaluates them with exact first derivatives and the
exact Hessian of any weighted sum (the Lagrangian), from :mod:`emdopt.sensitivity`; the symbolic
formulation of :mod:`emdopt.tune` builds the same list as CasADi expressions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .platform import HexapodPlatform
from .sensitivity import TaskInput, WashoutSensitivity

SIGNALS = ("x_s", "z_s", "theta_s", "xd_s", "zd_s", "q_s", "q_tc")
"""Washout outputs the constraints use; leg lengths follow them as signals 7 .. 12."""

N_OUT = len(SIGNALS)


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


def describe(structure, platform, n_tasks: int, check_rates: bool, tilt_rate_limit: float,
             smoothing: float, room: float) -> list[Peak]:
    """The constraints of a tuning problem, task by task."""
    peaks: list[Peak] = []
    for t in range(n_tasks):
        if isinstance(platform, HexapodPlatform):
            geo, j = platform.geometry, platform.jacks
            s_len = smoothing * room
            for i in range(6):
                neutral = float(geo.neutral_lengths()[i])
                up, down = j.max_length - neutral, neutral - j.min_length
                peaks.append(Peak(t, ((N_OUT + i, 1.0),), 0, s_len, j.max_length, True, False, (1 / up, -neutral / up)))
                peaks.append(Peak(t, ((N_OUT + i, -1.0),), 0, s_len, -j.min_length, True, False,
                                  (1 / down, neutral / down)))
            legs = tuple((N_OUT + i, s) for i in range(6) for s in (1.0, -1.0))
            if check_rates and j.max_velocity is not None:
                peaks.append(Peak(t, legs, 1, smoothing * j.max_velocity, j.max_velocity, False, False))
            if check_rates and j.max_acceleration is not None:
                peaks.append(Peak(t, legs, 2, smoothing * j.max_acceleration, j.max_acceleration, False, False))
        else:
            for k, axis in enumerate(("x", "z", "theta")):
                lim = platform.axes.get(axis)
                if lim is None:
                    continue
                bounds = [abs(b) for b in (lim.min, lim.max) if b is not None]
                smooth = smoothing * (min(bounds) if bounds else 1.0)
                length = axis != "theta"
                if lim.max is not None:
                    peaks.append(Peak(t, ((k, 1.0),), 0, smooth, lim.max, length, False, (1 / lim.max, 0.0)))
                if lim.min is not None:
                    peaks.append(Peak(t, ((k, -1.0),), 0, smooth, -lim.min, length, False, (-1 / lim.min, 0.0)))
                if check_rates and lim.max_velocity is not None:
                    v = SIGNALS.index("q_s" if axis == "theta" else ("xd_s", "zd_s")[k])
                    peaks.append(Peak(t, ((v, 1.0), (v, -1.0)), 0, smoothing * lim.max_velocity, lim.max_velocity,
                                      False, False))
        if structure.tilt:
            q = SIGNALS.index("q_tc")
            peaks.append(Peak(t, ((q, 1.0), (q, -1.0)), 0, smoothing * tilt_rate_limit, tilt_rate_limit, False, True))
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


def leg_derivatives(geometry, x: np.ndarray, z: np.ndarray, theta: np.ndarray):
    """Leg lengths (N x 6) with their gradients (N x 6 x 3) and Hessians (N x 6 x 3 x 3) with
    respect to the pose (x, z, theta) of the reference point: the inverse kinematics of
    :meth:`emdopt.hexapod.HexapodGeometry.leg_lengths`, differentiated by hand."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    r = geometry.reference_point
    a = geometry.upper[:, 0] - r[0]  # upper point relative to the reference point
    b = geometry.upper[:, 2] - r[2]
    qx, qz = c * a + s * b, -s * a + c * b  # rotated: d qx/d theta = qz, d qz/d theta = -qx
    lx = x[:, None] + qx + (r[0] - geometry.lower[:, 0])
    ly = np.broadcast_to(geometry.upper[:, 1] - geometry.lower[:, 1], lx.shape)
    lz = z[:, None] + qz + (r[2] - geometry.lower[:, 2])
    L = np.sqrt(lx * lx + ly * ly + lz * lz)
    N = L.shape[0]
    gx = np.zeros((N, 6, 3))
    gz = np.zeros((N, 6, 3))
    gx[:, :, 0], gx[:, :, 2] = 1.0, qz
    gz[:, :, 1], gz[:, :, 2] = 1.0, -qx
    grad = (lx[..., None] * gx + lz[..., None] * gz) / L[..., None]
    hess = (np.einsum("nli,nlj->nlij", gx, gx) + np.einsum("nli,nlj->nlij", gz, gz)
            - np.einsum("nli,nlj->nlij", grad, grad) * L[..., None, None])
    hess[:, :, 2, 2] += -lx * qx - lz * qz
    hess /= L[..., None, None]
    return L, grad, hess


class NumericPeaks:
    """Values, Jacobian and Lagrangian Hessians of the peak constraints, at C speed.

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
    """

    def __init__(self, sensitivity: WashoutSensitivity, inputs: Sequence[np.ndarray], peaks: Sequence[Peak],
                 platform, step: float) -> None:
        self.sens = sensitivity
        self.tasks = [TaskInput(U) for U in inputs]
        self.peaks = list(peaks)
        self.geometry = platform.geometry if isinstance(platform, HexapodPlatform) else None
        self.h = step
        self.p = sensitivity.p
        self._key: bytes | None = None
        self._order = -1
        self.evaluations = 0

    def _evaluate(self, theta: np.ndarray, order: int) -> None:
        key = np.asarray(theta, dtype=float).tobytes()
        if key == self._key and self._order >= order:
            return
        self.evaluations += 1
        order = 2 if order >= 1 else 0  # the Hessian nearly always follows the Jacobian at a point
        res = self.sens.evaluate(theta, self.tasks, order)
        self._res = res
        self._legs = []
        for r in res:
            if self.geometry is not None:
                L, JL, HL = leg_derivatives(self.geometry, r.Y[:, 0], r.Y[:, 1], r.Y[:, 2])
                S = np.concatenate([r.Y, L], axis=1)
                if order:
                    dL = np.einsum("klj,kjp->klp", JL, r.dY[:, 0:3, :])
                    dS = np.concatenate([r.dY, dL], axis=1)
                else:
                    dS = None
                self._legs.append((JL, HL))
            else:
                S, dS = r.Y, r.dY
                self._legs.append(None)
            r.S, r.dS = S, dS
        g = np.empty(len(self.peaks))
        J = np.zeros((len(self.peaks), self.p)) if order else None
        self._pi, self._dV = [], []
        for n, pk in enumerate(self.peaks):
            r = res[pk.task]
            V = np.stack([sg * difference(r.S[:, b], pk.diff, self.h) for b, sg in pk.terms])  # (T, K)
            top = V.max()
            e = np.exp((V - top) / pk.smooth)
            tot = e.sum()
            g[n] = top + pk.smooth * math.log(tot)
            if order:
                pi = e / tot
                dV = np.stack([sg * difference(r.dS[:, b, :], pk.diff, self.h) for b, sg in pk.terms])  # (T, K, p)
                J[n] = np.tensordot(pi, dV, ([0, 1], [0, 1]))
                self._pi.append(pi)
                self._dV.append(dV)
        self._g, self._J = g, J
        self._key, self._order = key, order

    def values(self, theta: np.ndarray) -> np.ndarray:
        self._evaluate(theta, 0)
        return self._g.copy()

    def jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._evaluate(theta, 1)
        return self._g.copy(), self._J.copy()

    def hessian(self, theta: np.ndarray, mu: np.ndarray) -> np.ndarray:
        """``sum_n mu_n d2 g_n / dtheta^2`` (parameters x parameters)."""
        self._evaluate(theta, 2)
        H = np.zeros((self.p, self.p))
        weights = [np.zeros_like(r.S) for r in self._res]
        for n, pk in enumerate(self.peaks):
            if mu[n] == 0.0:
                continue
            r = self._res[pk.task]
            pi, dV = self._pi[n], self._dV[n]
            # curvature of the log-sum-exp: (sum pi dV dV^T - grad grad^T) / s
            wdV = dV * pi[..., None]
            H += (mu[n] / pk.smooth) * (np.tensordot(wdV, dV, ([0, 1], [0, 1])) - np.outer(self._J[n], self._J[n]))
            # weights on the signals' own second derivatives
            for (b, sg), pt in zip(pk.terms, pi):
                weights[pk.task][:, b] += mu[n] * sg * difference_adjoint(pt, pk.diff, self.h, r.S.shape[0])
        for r, w, legs in zip(self._res, weights, self._legs):
            wY = w[:, :N_OUT].copy()
            if legs is not None:
                JL, HL = legs
                wL = w[:, N_OUT:]
                wY[:, 0:3] += np.einsum("kl,klj->kj", wL, JL)
                M = np.einsum("kl,klij->kij", wL, HL)  # (N, 3, 3)
                dYp = r.dY[:, 0:3, :]
                H += np.einsum("kip,kiq->pq", dYp, np.matmul(M, dYp))
            if np.any(wY):
                H += r.contract(wY)
        return H

"""Exact parameter sensitivities of the discretised washout along a task, evaluated numerically.

The tuner's workspace constraints need, at every iterate, the washout's outputs along each task and
their first and second derivatives with respect to the free washout parameters. Written as one
symbolic expression over every sample (the ``symbolic`` formulation of :mod:`emdopt.tune`), the
second derivatives cost thousands of expression nodes per sample. Here the same quantities are
computed exactly, but numerically:

- the washout splits into independent filter chains (surge high-pass, tilt low-pass, pitch
  high-pass, heave high-pass): connected components of its state matrix, each depending on a few
  parameters only;
- for each chain, its zero-order-hold matrices ``Phi, Gamma`` (the same truncated exponential series
  as the symbolic formulation), their first and second parameter derivatives and those of the
  output matrix come from a small CasADi function of the parameters (a few hundred nodes);
- the chain's states obey ``x' = Phi x + Gamma u`` and their forward sensitivities
  ``S_i' = Phi S_i + (Phi_i x + Gamma_i u)``: each is the state-transition kernel ``Phi^k`` (built
  by repeated doubling) convolved with a known forcing, done by FFT, so that no Python loop runs
  over the samples;
- second derivatives are only ever needed contracted with weights (the Hessian of the
  Lagrangian), so they come from one adjoint (a backward convolution with ``Phi^T``) and the
  forcing of the second-order sensitivities, ``Phi_i S_l + Phi_l S_i + Phi_il x + Gamma_il u``,
  without forming a second-order trajectory.

The results are exact derivatives of the discrete simulation (to rounding), the same numbers
CasADi's automatic differentiation gives for the symbolic formulation (cross-checked in the tests).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np
from scipy import fft as sfft

from .washout import OUTPUTS, WashoutStructure, state_space


def discrete(A: Any, B: Any, h: float, terms: int = 10) -> tuple[Any, Any]:
    """Zero-order-hold discretisation by the truncated exponential series (symbolic-friendly).

    ``Phi = sum_k (hA)^k / k!``, ``Gamma = sum_k (hA)^k / (k+1)! h B``; with ``|hA| < 0.5`` ten
    terms are exact to about 1e-10."""
    n = A.shape[0]
    term = ca.SX.eye(n) if isinstance(A, ca.SX) else np.eye(n)
    Phi, S = term, term
    for k in range(1, terms + 1):
        term = (h / k) * (term @ A)
        Phi = Phi + term
        S = S + term / (k + 1)
    return Phi, (h * S) @ B


def _components(A: ca.SX) -> list[list[int]]:
    """Connected components of the state graph of ``A`` (structural non-zeros), in state order."""
    n = A.shape[0]
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    rows, cols = A.sparsity().get_triplet()
    for i, j in zip(rows, cols):
        parent[find(i)] = find(j)
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return sorted(groups.values(), key=lambda g: g[0])


@dataclass
class _Chain:
    states: list[int]
    inputs: list[int]
    params: list[int]  # indices into the free parameters


def impulse_response(A: np.ndarray, B: np.ndarray, K: int) -> np.ndarray:
    """``H[k] = A^k B`` for ``k = 0 .. K-1`` by repeated doubling (``log2 K`` matrix products)."""
    H = np.empty((max(K, 0),) + B.shape)
    if K <= 0:
        return H
    H[0] = B
    P, k = A, 1
    while k < K:
        take = min(k, K - k)
        H[k:k + take] = P @ H[:take]
        k += take
        if k < K:
            P = P @ P
    return H


class TaskInput:
    """A task's washout input (samples x inputs), with its spectrum cached for the convolutions."""

    def __init__(self, U: np.ndarray) -> None:
        self.U = np.asarray(U, dtype=float)
        self.N = self.U.shape[0]
        self.nfft = 0
        self.spectrum = None

    def prepare(self, nfft: int) -> None:
        if nfft != self.nfft:
            self.nfft = nfft
            self.spectrum = sfft.rfft(self.U, nfft, axis=0)


def _causal(kernel_f: np.ndarray, signal: np.ndarray, N: int, nfft: int, transpose: bool = False) -> np.ndarray:
    """``c_t = sum_{m=0..t} K[m] s_{t-m}`` for ``t < N``: the kernel's spectrum (f x n x n), a signal
    (time x ... x n) zero-padded to ``nfft``."""
    sf = sfft.rfft(signal, nfft, axis=0)
    K = kernel_f if transpose else kernel_f.transpose(0, 2, 1)
    if sf.ndim == 2:
        out = np.matmul(sf[:, None, :], K)[:, 0, :]
    else:
        out = np.matmul(sf, K)  # (f, q, n) @ (f, n, n)
    return sfft.irfft(out, nfft, axis=0)[:N]


class WashoutSensitivity:
    """Outputs of the discretised washout along tasks, with exact first and second derivatives
    with respect to the free parameters.

    Parameters
    ----------
    structure : WashoutStructure
    params : mapping
        Parameter values: floats for fixed ones, entries of ``P`` for the free ones.
    P : casadi.SX
        The free parameters (column vector).
    step : float
        Zero-order-hold step [s].
    outputs : sequence of str
        Washout outputs computed (names of :data:`emdopt.washout.OUTPUTS`).
    """

    def __init__(self, structure: WashoutStructure, params: Mapping[str, Any], P: ca.SX, step: float,
                 outputs: Sequence[str]) -> None:
        ss = state_space(structure, params)
        rows = [OUTPUTS.index(nm) for nm in outputs]
        self.n_out = len(rows)
        self.p = int(P.numel())
        A, B = ca.SX(ss.A), ca.SX(ss.B)
        C, D = ca.SX(ss.C)[rows, :], ca.SX(ss.D)[rows, :]
        self.n_states, self.n_inputs = A.shape[0], B.shape[1]
        self.chains: list[_Chain] = []
        exprs = []
        for states in (_components(A) if self.n_states else []):
            Bc = B[states, :]
            inputs = [j for j in range(Bc.shape[1]) if Bc[:, j].nnz() > 0]
            Ac, Bc, Cc = A[states, states], B[states, inputs], C[:, states]
            Phi, Gam = discrete(Ac, Bc, step)
            v = ca.vertcat(ca.vec(Phi), ca.vec(Gam), ca.vec(Cc))
            used = [i for i in range(self.p) if ca.depends_on(v, P[i])]
            self.chains.append(_Chain(states, inputs, used))
            exprs += self._derivatives(v, P, used)
        vD = ca.vec(D)
        self._D_params = [i for i in range(self.p) if ca.depends_on(vD, P[i])]
        exprs += self._derivatives(vD, P, self._D_params)
        self._mats = ca.Function("washout_matrices", [P], exprs)

    @staticmethod
    def _derivatives(v: ca.SX, P: ca.SX, used: list[int]) -> list[ca.SX]:
        Pu = ca.vertcat(*[P[i] for i in used]) if used else ca.SX(0, 1)
        J = ca.jacobian(v, Pu)
        return [v, J, ca.jacobian(ca.vec(J), Pu)]

    def evaluate(self, theta: np.ndarray, tasks: Sequence[TaskInput], order: int = 2) -> list["TaskSensitivity"]:
        """Outputs along each task (order 0), with gradients (order 1) and the means to contract
        their second derivatives (order 2)."""
        theta = np.asarray(theta, dtype=float).ravel()
        mats = [np.asarray(m.full()) for m in self._mats(theta)]
        Nmax = max((t.N for t in tasks), default=1)
        K = max(Nmax - 1, 1)
        nfft = sfft.next_fast_len(2 * Nmax, real=True)
        for t in tasks:
            t.prepare(nfft)
        results = [TaskSensitivity(t.N, self.n_out, self.p, order) for t in tasks]
        for c, chain in enumerate(self.chains):
            v, J, H2 = mats[3 * c: 3 * c + 3]
            n, m, p = len(chain.states), len(chain.inputs), len(chain.params)
            Phi, Gam, Cc = _split(v, n, m, self.n_out)
            kern_f = sfft.rfft(impulse_response(Phi, np.eye(n), K), nfft, axis=0)  # Phi^k, k < K
            q = p if order >= 1 else 0
            if q:
                dPhi, dGam, dC = _split(J.T, n, m, self.n_out)
                # H2[row + L i, l] = d2 v[row] / d theta_i d theta_l
                d2 = _split(H2.reshape(p, v.size, p).transpose(0, 2, 1), n, m, self.n_out)
            for task, res in zip(tasks, results):
                N = task.N
                U = task.U[:, chain.inputs]
                # x_k = sum_{j<k} Phi^(k-1-j) Gamma u_j, from the input's cached spectrum
                gu_f = task.spectrum[:, chain.inputs] @ Gam.T
                x = np.zeros((N, n))
                x[1:] = sfft.irfft(np.matmul(kern_f, gu_f[:, :, None])[:, :, 0], nfft, axis=0)[:N - 1]
                res.Y += x @ Cc.T
                if not q:
                    continue
                F = np.tensordot(x, dPhi, ([1], [2])) + np.tensordot(U, dGam, ([1], [2]))  # (N, q, n)
                S = np.zeros((N, q, n))
                S[1:] = _causal(kern_f, F, N - 1, nfft)
                res.dY[:, :, chain.params] += (np.tensordot(x, dC, ([1], [2])) + S @ Cc.T).transpose(0, 2, 1)
                if order >= 2:
                    res._chains.append(_ChainState(chain.params, kern_f, nfft, Cc, dPhi, dC, d2, x, S, U))
        # direct feed-through
        v, J, H2 = mats[3 * len(self.chains): 3 * len(self.chains) + 3]
        Dm = v.reshape(self.n_inputs, self.n_out).T
        for task, res in zip(tasks, results):
            res.Y += task.U @ Dm.T
            if order >= 1 and self._D_params:
                for i, gi in enumerate(self._D_params):
                    res.dY[:, :, gi] += task.U @ J[:, i].reshape(self.n_inputs, self.n_out)
                if order >= 2:
                    pD = len(self._D_params)
                    res._direct = (self._D_params, task.U, H2.reshape(pD, v.size, pD), self.n_inputs)
        return results


@dataclass
class _ChainState:
    params: list[int]
    kern_f: np.ndarray
    nfft: int
    C: np.ndarray
    dPhi: np.ndarray  # (q, n, n)
    dC: np.ndarray  # (q, r, n)
    d2: tuple  # d2Phi (q, q, n, n), d2Gamma (q, q, n, m), d2C (q, q, r, n)
    x: np.ndarray  # (N, n)
    S: np.ndarray  # (N, q, n)
    U: np.ndarray  # (N, m)


def _split(v: np.ndarray, n: int, m: int, r: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``[vec(Phi); vec(Gamma); vec(C)]`` (column-major) into the three matrices."""
    v = np.asarray(v)
    if v.ndim == 2 and v.shape[1] == 1:
        v = v[:, 0]
    lead = v.shape[:-1]
    Phi = v[..., :n * n].reshape(lead + (n, n)).swapaxes(-1, -2)
    Gam = v[..., n * n:n * n + n * m].reshape(lead + (m, n)).swapaxes(-1, -2)
    C = v[..., n * n + n * m:n * n + n * m + r * n].reshape(lead + (n, r)).swapaxes(-1, -2)
    return Phi, Gam, C


class TaskSensitivity:
    """Washout outputs along one task: ``Y`` (samples x outputs), ``dY`` (samples x outputs x
    parameters) and :meth:`contract` for their second derivatives."""

    def __init__(self, N: int, n_out: int, p: int, order: int) -> None:
        self.N = N
        self.Y = np.zeros((N, n_out))
        self.dY = np.zeros((N, n_out, p)) if order >= 1 else None
        self.p = p
        self._chains: list[_ChainState] = []
        self._direct = None

    def contract(self, w: np.ndarray) -> np.ndarray:
        """``sum_k sum_o w[k, o] d2Y[k, o] / dtheta^2`` (parameters x parameters) for weights
        ``w`` (samples x outputs)."""
        H = np.zeros((self.p, self.p))
        N = self.N
        for cs in self._chains:
            d2Phi, d2Gam, d2C = cs.d2
            # terms of the output matrix' derivatives
            wdC = np.tensordot(w, cs.dC, ([1], [1]))  # (N, q, n)
            cross = np.tensordot(wdC, cs.S, ([0, 2], [0, 2]))
            loc = cross + cross.T + np.tensordot(d2C, w.T @ cs.x, ([2, 3], [0, 1]))
            if N > 1:
                # adjoint: lam_j = sum_{k>j} (Phi^T)^(k-1-j) C^T w_k, j < N-1 (a backward convolution)
                a = w @ cs.C  # (N, n): C^T w_k
                lam = _causal(cs.kern_f, a[:0:-1], N - 1, cs.nfft, transpose=True)[::-1]  # lam_0 .. lam_{N-2}
                S, x, U = cs.S[:N - 1], cs.x[:N - 1], cs.U[:N - 1]
                ldP = np.tensordot(lam, cs.dPhi, ([1], [1]))  # lam_j^T Phi_i: (N-1, q, n)
                sec = np.tensordot(ldP, S, ([0, 2], [0, 2]))
                loc += (sec + sec.T + np.tensordot(d2Phi, lam.T @ x, ([2, 3], [0, 1]))
                        + np.tensordot(d2Gam, lam.T @ U, ([2, 3], [0, 1])))
            idx = np.array(cs.params)
            H[np.ix_(idx, idx)] += loc
        if self._direct is not None:
            params, U, Hr, n_in = self._direct
            wU = w.T @ U  # (r, inputs)
            q = len(params)
            loc = np.array([[float(np.sum(Hr[i, :, l].reshape(n_in, -1).T * wU)) for l in range(q)] for i in range(q)])
            idx = np.array(params)
            H[np.ix_(idx, idx)] += loc
        return H

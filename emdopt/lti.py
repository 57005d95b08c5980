"""Linear time-invariant helpers shared by the simulators and the tuner: the exact zero-order
hold and the recursion ``z_{k+1} = Phi z_k + f_k`` over every sample at once."""

from __future__ import annotations

import numpy as np


def zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation ``(Phi, Gamma)`` of ``dx/dt = A x + B u`` at step
    ``dt`` [s], by the matrix exponential of the block matrix ``[[A, B], [0, 0]] dt``."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * dt, B * dt
    from scipy import linalg

    E = linalg.expm(M)
    return E[:n, :n], E[:n, n:]


class Recursion:
    """``z_{k+1} = Phi z_k + f_k``, ``z_0 = 0``, for any forcing, in the coordinates of the real
    Schur form ``Phi = Q T Q^T`` (T quasi-triangular): block by block, each a first-order recursion
    (a real eigenvalue) or a second-order one (a complex pair), each a banded triangular solve.

    :meth:`run` takes and returns arrays in the original coordinates with time first;
    :meth:`solve` runs in place on arrays already in Schur coordinates with time last (the layout
    the filters run along), which is how the sensitivities use it: any number of leading axes
    (tasks, parameters) are filtered in the same calls.
    """

    def __init__(self, Phi: np.ndarray) -> None:
        from scipy.linalg import schur

        self.T, self.Q = schur(np.asarray(Phi, dtype=float), output="real")
        n = self.n = Phi.shape[0]
        self.blocks, a = [], 0
        while a < n:
            size = 2 if a + 1 < n and self.T[a + 1, a] != 0.0 else 1
            self.blocks.append((a, size))
            a += size

    def run(self, f: np.ndarray, transpose: bool = False) -> np.ndarray:
        """States (time x ... x n) for a forcing of the same shape (time first); with
        ``transpose``, of the recursion with ``Phi^T = Q T^T Q^T`` instead."""
        w = self.Q.T @ np.moveaxis(np.asarray(f, dtype=float), 0, -1)  # (..., n, time), a new array
        self.solve(w, transpose)
        return np.moveaxis(self.Q @ w, -1, 0)

    def solve(self, w: np.ndarray, transpose: bool = False) -> np.ndarray:
        """In place: the forcing ``w`` (... x n x time, Schur coordinates, time last) becomes the
        states of ``z_{k+1} = T z_k + w_k`` (``T^T`` with ``transpose``), ``z_0 = 0``; returns ``w``.

        Each block's recursion over the samples is a banded unit lower-triangular system (the
        states ``z_1 .. z_N`` against the forcing ``w_0 .. w_(N-1)``; for a pair, its two states
        interleaved), solved by LAPACK's ``dtbtrs`` for every leading index at once: the same
        multiply-adds as the recursion, in compiled code."""
        from scipy.linalg.lapack import dtbtrs

        n, N = self.n, w.shape[-1]
        lead = w.shape[:-2]
        M = int(np.prod(lead, dtype=int))
        if N == 0 or M == 0:
            return w
        T = self.T.T if transpose else self.T
        order = range(len(self.blocks)) if transpose else range(len(self.blocks) - 1, -1, -1)
        for bl in order:
            a, size = self.blocks[bl]
            if transpose:
                h = w[..., a:a + size, :] + T[a:a + size, :a] @ w[..., :a, :] if a > 0 else w[..., a:a + size, :]
            else:
                e = a + size
                h = w[..., a:e, :] + T[a:e, e:] @ w[..., e:, :] if e < n else w[..., a:e, :]
            if size == 1:
                ab = np.empty((2, N))
                ab[0], ab[1] = 1.0, -T[a, a]
                rhs = np.array(h, order="C").reshape(M, N)
            else:
                (b11, b12), (b21, b22) = T[a:a + 2, a:a + 2]
                ab = np.empty((4, 2 * N))
                ab[0] = 1.0
                ab[1, 0::2], ab[2, 0::2], ab[3, 0::2] = 0.0, -b11, -b21
                ab[1, 1::2], ab[2, 1::2], ab[3, 1::2] = -b12, -b22, 0.0
                rhs = np.empty((M, N, 2))
                rhs[..., 0] = h[..., 0, :].reshape(M, N)
                rhs[..., 1] = h[..., 1, :].reshape(M, N)
                rhs = rhs.reshape(M, 2 * N)
            x, info = dtbtrs(ab, rhs.T, uplo="L", trans="N", diag="U", overwrite_b=1)
            if info != 0:
                raise RuntimeError(f"Recursion: LAPACK dtbtrs returned {info}")
            z = x.T.reshape((M, N, size))  # z_1 .. z_N of each state of the block
            for c in range(size):
                w[..., a + c, 0] = 0.0
                w[..., a + c, 1:] = z[:, :-1, c].reshape(lead + (N - 1,))
        return w

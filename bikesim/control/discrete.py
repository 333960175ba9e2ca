"""Discrete-time LQR design at a control period: zero-order-hold sampling and the gain."""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def zero_order_hold(A: ArrayLike, B: ArrayLike, dt: float) -> tuple[FloatArray, FloatArray]:
    """(A_d, B_d) of ẋ = A x + B u with u held over each period ``dt`` [s]: the blocks of
    exp([[A, B], [0, 0]] dt)."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float).reshape(len(A), -1)
    n, m = B.shape
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n], augmented[:n, n:] = A, B
    transition = scipy.linalg.expm(augmented * float(dt))
    return transition[:n, :n], transition[:n, n:]


def discrete_lqr_gain(Ad: ArrayLike, Bd: ArrayLike, Q: ArrayLike, R: ArrayLike) -> FloatArray:
    """G (m×n) of u = −G x minimizing Σ xᵀQx + uᵀRu on x_{k+1} = A_d x_k + B_d u_k."""
    Ad, Bd = np.asarray(Ad, dtype=float), np.asarray(Bd, dtype=float)
    R = np.atleast_2d(np.asarray(R, dtype=float))
    P = scipy.linalg.solve_discrete_are(Ad, Bd, np.asarray(Q, dtype=float), R)
    return np.asarray(np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad))

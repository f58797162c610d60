"""Small numpy helpers of the baseline model: cross products, the DCM, tables, named parameters."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

N_STATE = 13
X_S = np.array([1.0, 0.0, 0.0])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (cheaper than ``np.cross`` for one pair)."""
    return np.array([
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ])


def cross_rows_sum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Sum over rows of ``cross(a[j], b[j])`` for (n, 3) arrays."""
    return np.array([
        (a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]).sum(),
        (a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]).sum(),
        (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum(),
    ])


def skew(a: np.ndarray) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b == cross(a, b)``."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def dcm_quaternion(q: np.ndarray) -> np.ndarray:
    """C_BL (maps L to B) of an attitude quaternion, normalised: R(q / |q|)^T."""
    w, x, y, z = q / math.sqrt(float(q @ q))
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)],
        [2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)],
        [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)],
    ])


def table_factor(t: float, table: tuple[np.ndarray, np.ndarray] | None) -> float:
    """Piecewise-linear factor at time ``t``, held at the end values; 1 without a table."""
    if table is None:
        return 1.0
    return float(np.interp(t, table[0], table[1]))


class ParamReader:
    """Named access to a parameter vector.

    Parameters
    ----------
    names
        Parameter names, as ``model.params.names``.
    values
        Parameter values, same order.
    """

    def __init__(self, names: Sequence[str], values: Sequence[float]) -> None:
        if len(names) != len(values):
            raise ValueError("names and values differ in length")
        self._p = dict(zip(names, (float(v) for v in values), strict=True))

    def scalar(self, name: str) -> float:
        """The entry ``name``."""
        return self._p[name]

    def vector(self, name: str, n: int = 3) -> np.ndarray:
        """Entries ``name[0]`` .. ``name[n-1]``."""
        return np.array([self._p[f"{name}[{i}]"] for i in range(n)])

    def symmetric(self, name: str) -> np.ndarray:
        """Symmetric 3x3 matrix from entries ``name[i,j]``, i <= j."""
        m = np.empty((3, 3))
        for i in range(3):
            for j in range(i, 3):
                m[i, j] = m[j, i] = self._p[f"{name}[{i},{j}]"]
        return m

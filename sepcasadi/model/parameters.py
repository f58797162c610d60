"""The parameter vector: every physical number of the model enters through it.

A :class:`ParameterBuilder` hands out named CasADi symbols while the model is
assembled and records each one's nominal value and unit. The result is a
:class:`ParameterTable` (names, values, units) and one symbolic vector ``p``,
so the same CasADi Function serves simulation, NLPs, Monte Carlo and codegen.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class ParameterTable:
    """Names, nominal values and units of the entries of ``p``."""

    names: tuple[str, ...]
    units: tuple[str, ...]
    values: tuple[float, ...]

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of ``name`` in ``p``; KeyError naming the entry if absent."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no parameter named {name!r}") from None

    def indices(self, prefix: str) -> list[int]:
        """Positions of all entries whose name starts with ``prefix``."""
        return [i for i, n in enumerate(self.names) if n.startswith(prefix)]

    def nominal(self) -> np.ndarray:
        """Nominal parameter vector."""
        return np.array(self.values, dtype=float)

    def with_values(self, base: np.ndarray, changes: dict[str, float]) -> np.ndarray:
        """Copy of ``base`` with the named entries replaced."""
        p = np.array(base, dtype=float)
        for name, value in changes.items():
            p[self.index(name)] = value
        return p


class ParameterBuilder:
    """Collects named symbols and their values while the model is built."""

    def __init__(self) -> None:
        self._names: list[str] = []
        self._units: list[str] = []
        self._values: list[float] = []
        self._symbols: list[ca.SX] = []

    def scalar(self, name: str, value: float, unit: str) -> ca.SX:
        """A scalar parameter ``name`` [unit] with nominal ``value``."""
        if name in self._names:
            raise ValueError(f"parameter {name!r} declared twice")
        sym = ca.SX.sym(name)
        self._names.append(name)
        self._units.append(unit)
        self._values.append(float(value))
        self._symbols.append(sym)
        return sym

    def vector(self, name: str, values: Sequence[float], unit: str) -> ca.SX:
        """A column of scalars named ``name[0]``, ``name[1]``, ..."""
        return ca.vertcat(*[self.scalar(f"{name}[{i}]", v, unit) for i, v in enumerate(values)])

    def matrix(self, name: str, values: Sequence[Sequence[float]], unit: str) -> ca.SX:
        """A matrix of scalars named ``name[i,j]``."""
        rows = [
            ca.horzcat(*[self.scalar(f"{name}[{i},{j}]", v, unit) for j, v in enumerate(row)])
            for i, row in enumerate(values)
        ]
        return ca.vertcat(*rows)

    def symmetric(self, name: str, values: Sequence[Sequence[float]], unit: str) -> ca.SX:
        """A symmetric 3x3 matrix from its upper triangle, named ``name[i,j]`` (i <= j)."""
        m = [[None] * 3 for _ in range(3)]
        for i in range(3):
            for j in range(i, 3):
                m[i][j] = m[j][i] = self.scalar(f"{name}[{i},{j}]", values[i][j], unit)
        return ca.vertcat(*[ca.horzcat(*row) for row in m])

    def build(self) -> tuple[ca.SX, ParameterTable]:
        """The symbolic vector ``p`` and its table."""
        table = ParameterTable(tuple(self._names), tuple(self._units), tuple(self._values))
        return ca.vertcat(*self._symbols), table

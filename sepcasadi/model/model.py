"""The assembled model: CasADi Functions plus the tables that name their entries."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

from sepcasadi import names as nm
from sepcasadi.model.aero import MULTIPLIERS
from sepcasadi.model.parameters import ParameterTable
from sepcasadi.model.rigid_body import N_STATE, STATE_NAMES


@dataclass(frozen=True)
class VariableTable:
    """Names and units of the entries of a vector (states or outputs)."""

    names: tuple[str, ...]
    units: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of ``name``; KeyError naming it if absent."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no entry named {name!r}") from None


def state_table(body_names: tuple[str, ...]) -> VariableTable:
    """State names ``<body>.<quantity>`` for bodies in order."""
    made, units = [], []
    for body in body_names:
        for quantity, unit in STATE_NAMES:
            made.append(nm.state(body, quantity))
            units.append(unit)
    return VariableTable(tuple(made), tuple(units))


@dataclass(frozen=True)
class VerdictRules:
    """What the verdict counts (:mod:`sepcasadi.runtime.verdict`), from ``analysis``.

    ``pair_contact``: ``report`` (two strap-ons touching after both are clear
    of the core is reported, not a failure) or ``failure``;
    ``requirement_m`` [m]: the hazard metric's required clearance;
    ``beta_max``: (strap-on, validity limit of its aero data [rad]) pairs.
    """

    pair_contact: str = "report"
    requirement_m: float = 0.0
    beta_max: tuple[tuple[str, float], ...] = ()

    def beta_limit(self, strapon: str) -> float | None:
        """The aero validity limit of ``strapon`` [rad] (None: no aero data)."""
        return dict(self.beta_max).get(strapon)


@dataclass(frozen=True)
class Model:
    """Symbolic separation model, built once; every number is in ``p``.

    Attributes
    ----------
    f
        ``f(t, x, p) -> dx/dt``.
    outputs
        ``outputs(t, x, p) -> y`` (clearances, gaps, sideslip, loads, ...).
    x0
        ``x0(p) -> x(0)``, paper Eqs. (4) and (8).
    states, output_table
        Names and units of x and y.
    params
        Names, nominal values and units of p.
    core_name, strapon_names
        Body names in state order (core first).
    rules
        What the verdict counts (the problem's ``analysis``).
    """

    f: ca.Function
    outputs: ca.Function
    x0: ca.Function
    states: VariableTable
    output_table: VariableTable
    params: ParameterTable
    core_name: str
    strapon_names: tuple[str, ...]
    rules: VerdictRules = field(default_factory=VerdictRules)

    @property
    def body_names(self) -> tuple[str, ...]:
        """Core first, then the strap-ons."""
        return (self.core_name, *self.strapon_names)

    def state_slice(self, body: str) -> slice:
        """Slice of ``body``'s 12 states in x."""
        i = self.body_names.index(body)
        return slice(N_STATE * i, N_STATE * (i + 1))


def aero_multiplier_names(model: Model) -> list[str]:
    """Names of every aero multiplier of every strap-on, in parameter order."""
    wanted = {f"strapons.{s}.aero.multipliers.{m}" for s in model.strapon_names
              for m in MULTIPLIERS}
    return [n for n in model.params.names if n in wanted]

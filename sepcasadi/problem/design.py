"""Schema of the ``design`` section: what the spring design varies, requires and minimises.

A design variable sets one value for a group of model parameters (the
stiffness of both upper springs of every strap-on, say), matched by
shell-style patterns over the parameter names (problem-file paths:
``strapons.*.springs.[01].stiffness``), within bounds. Requirements are
the hazard metric's ``min_clearance_m`` (every strap-on, every scenario of
the uncertainty box), optionally its ``clearance_at_clear_m``, and each
spring's peak force ``stiffness * compression`` (the force at t = 0, the
largest of a linear spring) and, if given, each strap-on's tip-off rate
``max_tipoff_rate_deg_s`` (below). Objectives:

- ``energy``: least total stored spring energy ``sum k delta^2 / 2`` (every
  spring of the model, designed or not), subject to the requirements;
- ``peak_force``: least largest spring force, subject to the requirements;
- ``max_margin``: the largest worst-case ``min_clearance_m`` within the
  ``budget`` (stored energy or peak force), subject to the other
  requirements.

Tip-off rate. What a separation analyst limits: the angular rate the
separation system leaves the strap-on with, relative to the core, at the
moment the system stops acting on it. Here: the rate of its opening angle
(``<strapon>.opening_angle``: its axis from the core's in the separation
plane through the core axis and the strap-on, positive nose out), i.e. the
component of its angular velocity relative to the core about the normal
of that plane, at the end of its spring stroke (``t_release_s`` of the
hazard metric, the last spring out of contact). The requirement bounds its
magnitude, nose out or nose in: ``|d(opening_angle)/dt (t_release)| <=
max_tipoff_rate_deg_s``. This is the component the upper/lower split of
the springs (stiffness or station) sets; the norm of the whole relative
angular velocity (roll and out-of-plane included) is reported beside it.

Stations. A variable with ``shift: true`` adds its value [m] to each
parameter it matches (their problem-file values differ: a spring's
station on the strap-on and its point on the core); matching the ``[0]``
components of a group's ``strapon_point_S`` and ``core_point_C`` moves
those springs along the axis, both ends together. Patterns are matched
against the parameter names and against their problem-file paths
(``strapons.*.springs.[01].strapon_point_S.0``: no bracket to escape).

Names are checked against the model's parameter table when the study is
built (the names are not known before the model is).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from sepcasadi.problem.strict import Strict

MAX_VARIABLES = 32
MAX_SCENARIOS = 50
VARIABLE_NAME = r"^[a-z][a-z0-9_]{0,63}$"


class DesignVariable(Strict):
    """One design variable: the value of every parameter its patterns match."""

    name: str = Field(pattern=VARIABLE_NAME, description="lower case, digits, underscores")
    parameters: tuple[str, ...] = Field(
        min_length=1, max_length=1000,
        description="shell-style patterns (fnmatch) over model parameter names")
    low: float
    high: float
    shift: bool = Field(False, description="the variable is added to each matched parameter's "
                        "problem-file value (stations); false: it is their value")

    @model_validator(mode="after")
    def _ordered(self) -> DesignVariable:
        if not self.low < self.high:
            raise ValueError("low must be below high")
        return self


class Requirements(Strict):
    """What every design must satisfy (in every scenario, when robust)."""

    min_clearance_m: float = Field(description="[m] hazard metric: required margin")
    clearance_at_clear_m: float | None = Field(
        None, description="[m] required clearance when each strap-on is clear of the core")
    peak_spring_force: Annotated[float, Field(gt=0)] | None = Field(
        None, description="[N] structural limit of each spring's force (k * compression)")
    max_tipoff_rate_deg_s: Annotated[float, Field(gt=0)] | None = Field(
        None, description="[deg/s] limit of each strap-on's tip-off rate: |rate of its "
        "opening angle| at the end of its spring stroke (module docstring)")


class Budget(Strict):
    """The max-margin design's budget: stored energy or peak spring force (one of them)."""

    energy: Annotated[float, Field(gt=0)] | None = Field(None, description="[J] total")
    peak_spring_force: Annotated[float, Field(gt=0)] | None = Field(None, description="[N]")

    @model_validator(mode="after")
    def _one(self) -> Budget:
        if (self.energy is None) == (self.peak_spring_force is None):
            raise ValueError("give exactly one of energy and peak_spring_force")
        return self


class Design(Strict):
    """The spring design study (studies/design.py)."""

    objective: Literal["energy", "peak_force", "max_margin"] = "energy"
    variables: tuple[DesignVariable, ...] = Field(min_length=1, max_length=MAX_VARIABLES)
    requirements: Requirements
    budget: Budget | None = Field(None, description="max_margin only: the budget")
    robust: bool = Field(True, description="over the uncertainty box (scenario iteration); "
                         "false: nominal only")
    max_scenarios: Annotated[int, Field(ge=1, le=MAX_SCENARIOS)] = Field(
        8, description="scenario iteration stops (infeasible-robust) beyond this many")
    trade_margins_m: tuple[float, ...] = Field(
        (), max_length=20, description="[m] required margins of the trade curve (energy "
        "objective)")

    @model_validator(mode="after")
    def _budget(self) -> Design:
        if self.objective == "max_margin" and self.budget is None:
            raise ValueError("objective max_margin needs a budget")
        if self.objective != "max_margin" and self.budget is not None:
            raise ValueError("budget is for objective max_margin only")
        names = [v.name for v in self.variables]
        if len(set(names)) != len(names):
            raise ValueError("variable names must be distinct")
        return self

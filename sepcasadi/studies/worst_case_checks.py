"""Checks of the worst-case study: the paper's heuristic on the hazard metric, the
aerodynamic model's validity along a case."""

from __future__ import annotations

import numpy as np

from sepcasadi import names
from sepcasadi.runtime.evaluator import Evaluator
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.runtime.hazard_grid import GridHazardMetric
from sepcasadi.runtime.simulate import Trajectory
from sepcasadi.solvers.box import UncertainBox
from sepcasadi.solvers.multistart import SearchResult


def heuristic_theta(ev: Evaluator, box: UncertainBox, fraction: float,
                    gradient: np.ndarray, strapon: str | None = None,
                    at_clear: bool = False) -> np.ndarray:
    """The paper's adverse corner on the hazard metric, extended to the box's other entries.

    Each aero multiplier of strap-on X is ``1 - f sign(d m_X / d multiplier)`` at
    nominal, ``m_X`` X's own hazard metric (grid form, AD through the
    integrator): reduced if favourable, raised if adverse, nominal if it has
    no effect (with ``strapon`` given, only that strap-on's move). Other
    entries: the bound in the adverse direction of ``gradient`` (the study
    metric's derivative at nominal), nominal if zero.
    """
    theta = box.clip(box.nominal)
    others = np.array([k != "aero" for k in box.kinds])
    theta = np.where(others & (gradient > 0), box.lower,
                     np.where(others & (gradient < 0), box.upper, theta))
    for s in ev.model.strapon_names:
        own = np.array([k == "aero" and n.startswith(f"strapons.{s}.")
                        for n, k in zip(box.names, box.kinds, strict=True)])
        if not own.any() or (strapon is not None and s != strapon):
            continue
        _, g = ev.metric_gradient(GridHazardMetric.of(ev.model, [s], at_clear), box.nominal)
        theta = np.where(own, box.nominal - fraction * np.sign(g), theta)
    return box.clip(theta)


def aero_validity(traj: Trajectory, hazard: HazardMetric,
                  beta_max_deg: dict[str, float]) -> dict[str, dict]:
    """Per strap-on: the largest |beta| up to its clear time and whether it leaves the
    validity of the aero model (``beta_max_deg``), with the first time it does."""
    out = {}
    for body in hazard.bodies:
        limit = beta_max_deg.get(body.name)
        key = names.output(body.name, "beta")
        if limit is None or key not in traj.model.output_table.names:
            continue
        t_end = body.t_clear_s if body.t_clear_s is not None else float(traj.t[-1])
        inside = traj.t <= t_end + 1e-12
        beta = np.degrees(np.abs(np.asarray(traj[key])[inside]))
        beyond = np.flatnonzero(beta > limit)
        out[body.name] = {"max_abs_beta_deg": float(beta.max()), "limit_deg": limit,
                          "until_s": t_end, "valid": not beyond.size,
                          "leaves_at_s": float(traj.t[beyond[0]]) if beyond.size else None}
    return out


def validity_warnings(cases: dict[str, dict[str, dict]]) -> list[str]:
    """One line per case and strap-on whose |beta| left the model's validity."""
    lines = []
    for case, bodies in cases.items():
        for name, v in bodies.items():
            if not v["valid"]:
                lines.append(f"{case}: {name} |beta| reaches {v['max_abs_beta_deg']:.1f} deg "
                             f"before it is clear (from t = {v['leaves_at_s']:.3g} s), beyond "
                             f"the aero model's {v['limit_deg']:g} deg: extrapolated there")
    return lines


def overlap_floor(ev: Evaluator) -> float:
    """The lowest value a clearance to the core can take [m]: ``-(R_core + R_strapon)``
    with the largest radii of each surface (the bodies' axes crossing). A worst case at it
    is the global one: nothing in the box can go lower."""
    tab, p = ev.model.params, ev.base_p

    def radius(prefix: str) -> float:
        keys = [f"{prefix}.surface.radius", f"{prefix}.surface.aft_radius"]
        return max((float(p[tab.index(k)]) for k in keys if k in tab.names), default=np.inf)

    r_s = max(radius(f"strapons.{s}") for s in ev.model.strapon_names)
    return -(radius("core") + r_s)


def case_checks(cases: dict[str, tuple[Trajectory, HazardMetric]], ends: tuple,
                beta_max_deg: dict[str, float], search: SearchResult, floor: float,
                floor_tolerance: float) -> tuple[dict[str, dict], list[str]]:
    """The aero validity of every case (and margin end) and the study's warnings."""
    validity = {k: aero_validity(t, h, beta_max_deg) for k, (t, h) in cases.items()}
    validity.update({f"margin {e.key}": aero_validity(e.trajectory, e.hazard, beta_max_deg)
                     for e in ends if e.trajectory is not None})
    warnings = validity_warnings(validity) + list(cases["worst"][1].warnings)
    if search.best.value <= floor + floor_tolerance:
        warnings.append(f"the worst case reaches the lowest value a clearance can take, "
                        f"{floor:.3f} m (the bodies' axes cross: the model has no contact "
                        f"forces) to {1e3 * floor_tolerance:g} mm: nothing in the box is "
                        "worse, and the search stopped there")
    elif not search.n_at_best:
        warnings.append("the lowest value came from a start where IPOPT did not converge (a "
                        "valid point of the box, not a certified local minimum)"
                        + ("; it collides, which that point proves" if search.best.value <= 0
                           else ""))
    return validity, warnings



def study_status(nominal: HazardMetric, search: SearchResult, floor: float,
                 floor_tolerance: float) -> tuple[str, str]:
    """The worst case's status (``studies.worst_case_result.STATUSES``) and why.

    ``nominal_collides``: the nominal case's verdict is a collision
    (:func:`~sepcasadi.runtime.hazard.hazard_metric`); ``floor``: the box
    minimum is within ``floor_tolerance`` of ``floor`` (the bodies' axes
    cross); both are answers, not solver failures (IPOPT has nothing to
    resolve there). Else ``converged`` or ``unconverged`` (the lowest value
    came from a start whose IPOPT run did not converge).
    """
    if nominal.collision:
        return "nominal_collides", (f"the nominal case collides already ({nominal.reason}): "
                                    "no widening of the box is collision-free")
    if search.best.value <= floor + floor_tolerance:
        return "floor", (f"the box minimum {search.best.value:.4f} m is the floor {floor:.3f} m "
                         "(the bodies' axes cross; no contact forces): nothing in the box is "
                         "worse")
    if search.n_at_best:
        return "converged", ""
    return "unconverged", ("the lowest value came from a start where IPOPT did not converge "
                           "(a valid point of the box, not a certified local minimum)")

"""Files and console lines of the simulate study (:mod:`sepcasadi.studies.nominal`)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sepcasadi.problem.aero import strapons_reading
from sepcasadi.problem.schema import Problem
from sepcasadi.report import figures
from sepcasadi.report.console import clearance_lines, verdict, warning_lines
from sepcasadi.report.writer import write_json, write_trajectory_csv
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.runtime.simulate import Trajectory
from sepcasadi.studies.nominal import NominalResult, beta_limits


def integrator_entry(problem: Problem) -> dict[str, Any]:
    """The integrator settings of a run, as summary.json records them."""
    sim = problem.simulation
    return {"method": sim.integrator, "rtol": sim.rtol, "atol": sim.atol,
            "output_points": sim.n_output, "contact_smoothing_m": sim.contact_smoothing}


def headline_entries(hazard: HazardMetric, whole_run: Mapping[str, Any]) -> dict[str, Any]:
    """The contract's clearance keys from the hazard metric, the whole-run minima beside.

    ``collision``, ``min_clearance_m``, ``t_first_contact_s`` and per strap-on
    the hazard keys (``min_clearance_m`` from release until clear, its time and
    ``parts``, ``clearance_at_clear_m``, ``initial_clearance_m``, ``t_release_s``,
    ``t_clear_s``, ``t_first_contact_s``) plus ``whole_run_min_clearance_m`` and
    ``max_abs_beta_deg``; the strap-on pairs' whole-run minima as before.
    """
    head = hazard.as_summary()
    bodies = {}
    for name, body in head["bodies"].items():
        whole = whole_run["bodies"][name]
        extra = {k: whole[k] for k in ("max_abs_beta_deg",) if k in whole}
        bodies[name] = {**body, "whole_run_min_clearance_m": whole["min_clearance_m"], **extra}
    return {**head, "bodies": bodies,
            "whole_run_min_clearance_m": whole_run["min_clearance_m"],
            "strapon_pairs_min_clearance_m": dict(whole_run["strapon_pairs_min_clearance_m"])}


def beta_line(problem: Problem) -> float | None:
    """The validity limit of the free-body fits to mark on sideslip plots [deg]."""
    limits = beta_limits(problem)
    return min(limits.values()) if limits else None


def write_params(path: Path, traj: Trajectory) -> None:
    """params.json: every model parameter with its value and unit."""
    tab = traj.model.params
    write_json(path, {n: {"value": v, "unit": u}
                      for n, v, u in zip(tab.names, traj.p, tab.units, strict=True)})


def write_nominal(result: NominalResult, folder: Path) -> dict[str, Any]:
    """trajectory.csv, params.json and the figures; the summary entries."""
    problem, traj = result.problem, result.trajectory
    name = problem.name
    write_trajectory_csv(folder / "trajectory.csv", traj)
    figures.lateral_gap(traj, folder / "lateral_gap.png", f"{name}: lateral gap")
    figures.attitude(traj, folder / "attitude.png", f"{name}: attitude")
    files = ["trajectory.csv", "lateral_gap.png", "attitude.png"]
    if problem.forces.aero:
        figures.sideslip(traj, folder / "sideslip.png", beta_line(problem),
                         title=f"{name}: sideslip")
        files.append("sideslip.png")
    figures.trace(traj, folder / "trace.png", title=f"{name}: trace")
    write_params(folder / "params.json", traj)
    files += ["trace.png", "params.json"]
    return {**headline_entries(result.hazard, result.clearance),
            "warnings": list(result.warnings),
            "integrator": integrator_entry(problem), "files": [*files, "summary.json"]}


def console_nominal(result: NominalResult) -> list[str]:
    """The answer: the verdict, each strap-on's clearance metric and the warnings."""
    head = headline_entries(result.hazard, result.clearance)
    problem = result.problem
    aero = problem.forces.aero
    reading = [f"  aero reading: {strapons_reading(problem.strapons)}"] if aero else []
    return [f"simulate {problem.name}: {verdict(head)}", *clearance_lines(head), *reading,
            *warning_lines(result.warnings)]

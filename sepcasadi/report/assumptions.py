"""The assumption ledger as a table: ``assumptions.json``, a summary entry, console lines.

One row per assumption and choice (the file's and the alternative), with the
hazard metric (collision, minimum clearance and its time per strap-on) of
the nominal and the adverse run (:mod:`sepcasadi.studies.assumptions`).
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

from sepcasadi.report.writer import write_json
from sepcasadi.studies.assumptions import CASES, Ledger, Reading

FILE = "assumptions.json"


def _reading(entry_name: str, role: str, reading: Reading) -> dict[str, Any]:
    row: dict[str, Any] = {"assumption": entry_name, "role": role, "choice": reading.choice}
    for case in CASES:
        bodies = {n: asdict(b) for n, b in reading.cases[case].items()}
        row[case] = {"collision": any(b["collision"] for b in bodies.values()),
                     "min_clearance_m": min(b["min_clearance_m"] for b in bodies.values()),
                     "bodies": bodies}
    return row


def ledger_table(ledger: Ledger) -> list[dict[str, Any]]:
    """Rows: per assumption the file's choice, then the alternative (or why none)."""
    rows = []
    for e in ledger.entries:
        rows.append(_reading(e.name, "file", e.file))
        if e.alternative is None:
            rows.append({"assumption": e.name, "role": "alternative", "choice": None,
                         "note": e.reason})
        else:
            rows.append({**_reading(e.name, "alternative", e.alternative), "note": e.reason})
    return rows


def write_assumptions(ledger: Ledger, folder: Path, reading: str) -> dict[str, Any]:
    """Write ``assumptions.json``; return its content for the summary."""
    data = {"aero_reading": reading,
            "adverse_case": "the study's heuristic corner, the same multipliers for every "
                            "choice", "adverse_multipliers": dict(ledger.adverse_multipliers),
            "metric": "hazard metric (sepcasadi.runtime.hazard.hazard_metric): release to "
                      "clear, per strap-on",
            "table": ledger_table(ledger)}
    write_json(folder / FILE, data)
    return data


def _cell(row: dict[str, Any], case: str) -> str:
    if case not in row:
        return "-"
    c = row[case]
    return f"{c['min_clearance_m']:+.4f} m{' COLLISION' if c['collision'] else ''}"


def console_ledger(ledger: Ledger) -> list[str]:
    """Lines: assumption, choice, nominal and adverse minimum clearance."""
    lines = ["assumption ledger (hazard metric, min over strap-ons; nominal | adverse):"]
    for row in ledger_table(ledger):
        choice = row["choice"] if row["choice"] is not None else row.get("note", "")
        lines.append(f"  {row['assumption']:17s} {row['role']:11s} {choice[:52]:52s} "
                     f"{_cell(row, 'nominal'):>20s} | {_cell(row, 'adverse')}")
    return lines

"""Console lines shared by the studies' reports: the answer in a few lines.

They read the one verdict of a run (:meth:`sepcasadi.runtime.hazard.HazardMetric.as_summary`):
``verdict``, ``collision``, ``min_clearance_m`` and per strap-on ``bodies``,
with ``t_min_clearance_s``, the parts involved (``parts``), the time it is
clear (``t_clear_s``) and its ``contacts``, each naming its partner.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from sepcasadi import names
from sepcasadi.runtime.verdict import describe_contact


def _number(value: Any, fmt: str) -> str:
    return "n/a" if value is None else format(float(value), fmt)


def parts_text(parts: Any) -> str:
    """``nose vs core nozzle`` from the parts involved.

    ``parts`` is a string, a mapping (body -> part), or the hazard metric's
    pair (feature of the strap-on, feature of the core).
    """
    if parts is None or parts == "":
        return ""
    if isinstance(parts, str):
        return parts
    if isinstance(parts, Mapping):
        return " vs ".join(f"{k} {v}" for k, v in parts.items())
    parts = [str(p) for p in parts]
    if len(parts) == 2:
        return f"{parts[0]} vs {names.CORE} {parts[1]}"
    return " vs ".join(parts)


def pair_label(key: str) -> str:
    """``leeward vs windward`` for the clearance output ``leeward.clearance.windward``."""
    try:
        parsed = names.parse(key)
    except ValueError:
        return key
    return f"{parsed.body} vs {parsed.other}" if parsed.other else key


def verdict(clearance: Mapping[str, Any]) -> str:
    """``clear``, ``COLLISION`` or ``BELOW REQUIREMENT``, with the smallest clearance.

    Reads the one verdict (:mod:`sepcasadi.runtime.verdict`): ``verdict``
    where the summary has it, else ``collision``.
    """
    word = clearance.get("verdict") or ("collision" if clearance.get("collision") else "clear")
    text = {"collision": "COLLISION", "below_requirement": "BELOW REQUIREMENT"}.get(word, word)
    return f"{text}, min clearance {_number(clearance.get('min_clearance_m'), '.4f')} m"


def body_line(name: str, body: Mapping[str, Any]) -> str:
    """One strap-on's verdict, its hazard-metric minimum (time, parts) and each contact.

    ``leeward: clear of the core (min 0.189 m at 0.052 s, shoulder vs core
    cylinder); touches windward at 1.268 s after both are clear of the core
    (...)``.
    """
    parts = parts_text(body.get("parts"))
    where = (f"min {_number(body.get('min_clearance_m'), '.4f')} m at "
             f"{_number(body.get('t_min_clearance_s'), '.3f')} s" + (f", {parts}" if parts else ""))
    word = body.get("verdict") or ("collision" if body.get("collision") else "clear")
    head = {"collision": "COLLISION", "below_requirement": "BELOW REQUIREMENT"}.get(
        word, "clear of the core")
    text = f"{name}: {head} ({where})"
    if "t_clear_s" in body:
        clear = body["t_clear_s"]
        text += "; not clear by t_final" if clear is None else f"; clear at {clear:.3f} s"
    contacts = body.get("contacts")
    if contacts is None and body.get("t_first_contact_s") is not None:
        text += f"; first contact at t = {float(body['t_first_contact_s']):.3f} s"
    for c in contacts or ():
        text += "; " + describe_contact(c)
    return text


def clearance_lines(clearance: Mapping[str, Any], indent: str = "  ") -> list[str]:
    """One line per strap-on, then one per strap-on pair that has a clearance."""
    lines = [indent + body_line(n, b) for n, b in clearance.get("bodies", {}).items()]
    for pair, value in clearance.get("strapon_pairs_min_clearance_m", {}).items():
        lines.append(f"{indent}{pair_label(pair)}: whole-run min clearance "
                     f"{_number(value, '.4f')} m")
    return lines


def warning_lines(warnings: Any, indent: str = "  ") -> list[str]:
    """``warning: ...`` lines."""
    return [f"{indent}warning: {w}" for w in warnings]

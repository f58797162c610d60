"""The one verdict of a separation: every contact classified, and one answer.

Rules (``README``, "One verdict"; the problem's ``analysis`` block):

- a contact of a strap-on with the core is a failure (class ``core``);
- two strap-ons touching while either is not yet clear of the core
  (``t < max(t_clear_a, t_clear_b)``, a strap-on never clear counting as
  clear at infinity) is a failure (class ``pair_before_clear``);
- two strap-ons touching after both are clear (class ``pair_after_clear``)
  is reported with its time and partner, and is a failure only where
  ``analysis.pair_contact`` is ``failure``;
- ``collision`` is true exactly when a failure-class contact exists;
- ``verdict`` is ``collision`` then, else ``below_requirement`` when the
  hazard metric's minimum clearance is below ``analysis.requirement_m``,
  else ``clear``.

The classification is written once, vectorised over samples
(:func:`pair_before_clear`, :func:`failure_mask`, :func:`verdict_words`):
the accurate path (:mod:`sepcasadi.runtime.hazard`) calls it with arrays of
one, the Monte Carlo backends with a chunk.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # the console reads describe_contact without loading CasADi
    from sepcasadi.model.model import VerdictRules

CORE_CONTACT = "core"
PAIR_BEFORE_CLEAR = "pair_before_clear"
PAIR_AFTER_CLEAR = "pair_after_clear"
CLASSES = (CORE_CONTACT, PAIR_BEFORE_CLEAR, PAIR_AFTER_CLEAR)

CLEAR = "clear"
COLLISION = "collision"
BELOW_REQUIREMENT = "below_requirement"
VERDICTS = (CLEAR, COLLISION, BELOW_REQUIREMENT)


def _times(t: Any) -> np.ndarray:
    """Times as floats, None or NaN (never happened) as +inf."""
    a = np.asarray(t, dtype=object if t is None else None)
    if a.dtype == object:
        a = np.array([np.inf if v is None else float(v) for v in np.ravel(a)]).reshape(a.shape)
    a = np.asarray(a, dtype=float)
    return np.where(np.isnan(a), np.inf, a)


def pair_before_clear(t_contact: Any, t_clear_a: Any, t_clear_b: Any) -> np.ndarray:
    """Whether a pair contact at ``t_contact`` [s] is before either strap-on is clear.

    ``t_clear_*`` [s]: when each is clear of the core (None or NaN: never).
    Vectorised over samples.
    """
    t = _times(t_contact)
    return t < np.maximum(_times(t_clear_a), _times(t_clear_b))


def pair_class(t_contact: Any, t_clear_a: Any, t_clear_b: Any) -> np.ndarray:
    """``pair_before_clear`` or ``pair_after_clear`` per sample."""
    return np.where(pair_before_clear(t_contact, t_clear_a, t_clear_b),
                    PAIR_BEFORE_CLEAR, PAIR_AFTER_CLEAR)


def failure_mask(classes: Any, rules: VerdictRules) -> np.ndarray:
    """Which contacts of the classes ``classes`` are failures under ``rules``."""
    c = np.asarray(classes)
    fail = (c == CORE_CONTACT) | (c == PAIR_BEFORE_CLEAR)
    if rules.pair_contact == "failure":
        fail = fail | (c == PAIR_AFTER_CLEAR)
    return fail


def verdict_words(collision: Any, min_clearance_m: Any, requirement_m: float) -> np.ndarray:
    """``collision``, ``below_requirement`` or ``clear`` per sample."""
    col = np.asarray(collision, dtype=bool)
    below = np.asarray(min_clearance_m, dtype=float) < requirement_m
    return np.where(col, COLLISION, np.where(below, BELOW_REQUIREMENT, CLEAR))


@dataclass(frozen=True)
class Contact:
    """One contact: who touched what, when, where, how deep, and whether it fails.

    Times [s], lengths [m]. ``depth_m`` is the lowest clearance the pair
    reaches from the contact on (negative: interpenetration of the rigid
    surfaces; the model has no contact forces, so below about -1 m it says
    only "deep"). ``outside_aero_validity``: either body's |beta| was beyond
    its aero data's validity (``beta_max_deg``) at the contact.
    """

    body: str
    partner: str
    t_s: float
    feature: str
    partner_feature: str
    depth_m: float
    contact_class: str
    failure: bool
    outside_aero_validity: bool = False
    max_abs_beta_deg: float | None = None

    def as_summary(self) -> dict[str, Any]:
        """The ``contacts`` entry of summary.json."""
        return {"body": self.body, "partner": self.partner, "t_s": self.t_s,
                "feature": self.feature, "partner_feature": self.partner_feature,
                "depth_m": self.depth_m, "class": self.contact_class, "failure": self.failure,
                "outside_aero_validity": self.outside_aero_validity,
                "max_abs_beta_deg": self.max_abs_beta_deg}

    def describe(self) -> str:
        """``touches windward at 1.268 s after both are clear of the core (...)``."""
        return describe_contact(self.as_summary())


def _num(value: Any) -> str:
    return "n/a" if value is None else f"{float(value):.3f}"


def describe_contact(contact: Mapping[str, Any]) -> str:
    """One contact, from its summary entry (:meth:`Contact.as_summary`), in words.

    ``touches windward at 1.268 s after both are clear of the core (aft
    frustum vs windward nose tip, depth -0.344 m; not a failure; ...)``; the
    console prints the same sentence from ``summary.json``.
    """
    partner = contact.get("partner", "?")
    what = "hits the core" if partner == "core" else f"touches {partner}"
    when = {PAIR_BEFORE_CLEAR: " before both are clear of the core",
            PAIR_AFTER_CLEAR: " after both are clear of the core"}.get(
        str(contact.get("class")), "")
    notes = ["a failure" if contact.get("failure") else "not a failure"]
    beta = contact.get("max_abs_beta_deg")
    if contact.get("outside_aero_validity") and beta is not None:
        notes.append(f"|beta| {float(beta):.0f} deg, outside the aero data")
    return (f"{what} at {_num(contact.get('t_s'))} s{when} ({contact.get('feature')} vs "
            f"{partner} {contact.get('partner_feature')}, depth {_num(contact.get('depth_m'))} "
            f"m; {'; '.join(notes)})")


def verdict_reason(name: str, collision: bool, contacts: tuple[Contact, ...],
                   min_clearance_m: float, t_min_s: float, requirement_m: float) -> str:
    """One sentence saying why the verdict is what it is."""
    failing = [c for c in contacts if c.failure]
    if collision:
        first = min(failing, key=lambda c: c.t_s)
        return f"{name} {first.describe()}"
    if min_clearance_m < requirement_m:
        return (f"{name}: min clearance {min_clearance_m:.4f} m at {t_min_s:.3f} s is below "
                f"the requirement {requirement_m:g} m")
    return (f"{name}: clear of the core (min {min_clearance_m:.4f} m at {t_min_s:.3f} s)")


def definitions(rules: VerdictRules, clear_distance_m: float) -> dict[str, Any]:
    """The definitions the verdict rests on, for every summary.json."""
    return {
        "hazard_interval": "per strap-on, from the end of its spring stroke (t_release_s) "
                           "until its nose tip is clear_distance_m aft of the core's aft face "
                           "(t_clear_s)",
        "clear_distance_m": clear_distance_m,
        "min_clearance_m": "minimum surface clearance to the core over the hazard interval",
        "floor_m": -1.0,
        "floor": "the model has no contact forces: bodies pass through each other, so a "
                 "clearance below about -1 m only says the contact is deep",
        "pair_contact": rules.pair_contact,
        "pair_contact_rule": "two strap-ons touching while either is not yet clear of the core "
                             "are a failure; touching after both are clear is reported and is "
                             + ("a failure (analysis.pair_contact: failure)"
                                if rules.pair_contact == "failure" else
                                "not a failure (analysis.pair_contact: report)"),
        "requirement_m": rules.requirement_m,
        "verdict": "collision: a failure-class contact; below_requirement: no failure but "
                   "min_clearance_m below requirement_m; clear: otherwise",
        "beta_max_deg": {k: math.degrees(v) for k, v in rules.beta_max},
    }

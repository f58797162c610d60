"""The one place where state, output and parameter names are made and read.

Scheme (dots separate; body names cannot contain one):

- states: ``<body>.<quantity>``, for example ``core.x_L``, ``windward.q_S``;
- per-body outputs: ``<body>.<quantity>``, for example ``windward.beta``;
- clearances: ``<strapon>.clearance.<other>`` with ``other`` the core or
  another strap-on, for example ``windward.clearance.core``;
- whole-system outputs: a bare ``<quantity>`` (no dot), for example
  ``kinetic_energy``;
- parameters: the dotted path of the problem-file entry, for example
  ``strapons.windward.springs.0.stiffness`` (what ``--set`` takes).

Body names match ``^[a-z][a-z0-9]*(_[a-z0-9]+)*$`` (lower case, digits,
single inner underscores), and ``core`` is the core's. Under those rules
every name above parses back uniquely, and :func:`c_identifier` is
one-to-one.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

CORE = "core"
RESERVED = frozenset({CORE})
BODY_NAME = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
MAX_BODY_NAME = 32
CLEARANCE = "clearance"


def body_name_problem(name: object) -> str | None:
    """Why ``name`` cannot name a strap-on (None if it can)."""
    if not isinstance(name, str):
        return f"strap-on names are strings, got {type(name).__name__}"
    if name in RESERVED:
        return f"{name!r} is reserved for the core"
    if len(name) > MAX_BODY_NAME or not BODY_NAME.match(name):
        return (f"{name[:40]!r} is not a valid strap-on name (lower-case letters, digits and"
                f" single inner underscores, starting with a letter, at most {MAX_BODY_NAME})")
    return None


def state(body: str, quantity: str) -> str:
    """Name of one state of one body: ``<body>.<quantity>``."""
    return f"{body}.{quantity}"


def output(body: str, quantity: str) -> str:
    """Name of one per-body output: ``<body>.<quantity>``."""
    return f"{body}.{quantity}"


def system(quantity: str) -> str:
    """Name of a whole-system output: the bare ``quantity`` (it may not hold a dot)."""
    if "." in quantity:
        raise ValueError(f"system output {quantity!r} may not contain a dot")
    return quantity


def clearance(strapon: str, other: str = CORE) -> str:
    """Name of the clearance output between ``strapon`` and ``other`` [m]."""
    return f"{strapon}.{CLEARANCE}.{other}"


def clearance_parts(strapon: str, other: str = CORE) -> str:
    """Name of the output naming the parts at the minimum of ``clearance(strapon, other)``."""
    return f"{strapon}.clearance_parts" + ("" if other == CORE else f"_{other}")


@dataclass(frozen=True)
class Name:
    """A parsed name: ``body`` (None for a system output), ``quantity``, ``other``."""

    body: str | None
    quantity: str
    other: str | None = None


def parse(name: str) -> Name:
    """Read a state or output name back into its parts (ValueError if it is not one)."""
    parts = name.split(".")
    if len(parts) == 1:
        return Name(None, parts[0])
    if len(parts) == 2:
        return Name(parts[0], parts[1])
    if len(parts) == 3 and parts[1] == CLEARANCE:
        return Name(parts[0], CLEARANCE, parts[2])
    raise ValueError(f"{name!r} is not a state or output name")


def check_unique(names: Iterable[str], what: str) -> None:
    """Raise ValueError naming the first duplicate among ``names``."""
    seen: set[str] = set()
    for n in names:
        if n in seen:
            raise ValueError(f"two {what} are named {n!r}")
        seen.add(n)


def c_identifier(name: str) -> str:
    """Upper-case C identifier of a name (one-to-one under the rules above).

    ``.`` becomes ``__`` and any other character outside ``[A-Za-z0-9_]``
    is rejected, so a data file can never put text of its own into C.
    """
    if not re.fullmatch(r"[A-Za-z0-9_.]+", name) or "__" in name:
        raise ValueError(f"{name[:40]!r} cannot become a C identifier")
    return name.replace(".", "__").upper()

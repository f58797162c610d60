"""A problem with some of its entries replaced, validated again.

Used where a study compares the problem with a variant of it (the assumption
ledger of ``heuristic``): the variant is what the problem file would be with
those entries edited, so it is checked exactly as a loaded file is.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from pydantic import ValidationError

from sepcasadi.errors import ProblemError
from sepcasadi.problem.schema import Problem


def _set(data: dict[str, Any], key: str, value: Any) -> None:
    node: Any = data
    parts = key.split(".")
    for part in parts[:-1]:
        node = node[int(part)] if isinstance(node, list) else node[part]
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def with_entries(problem: Problem, entries: Mapping[str, Any]) -> Problem:
    """``problem`` with each dotted key of ``entries`` set to its value.

    Parameters
    ----------
    problem
        The validated problem.
    entries
        Dotted problem-file paths (``core.surface.aft_length``,
        ``strapons.leeward.aero.damping.C_mq``) and their new values (in the
        file's units).

    Raises
    ------
    ProblemError
        A key that does not exist, or a variant that does not validate.
    """
    data = problem.model_dump(mode="json")
    for key, value in entries.items():
        try:
            _set(data, key, value)
        except (KeyError, IndexError, ValueError, TypeError):
            raise ProblemError(f"variant of {problem.name}: no entry {key!r}") from None
    try:
        return Problem.model_validate_json(json.dumps(data), strict=True)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"])
        raise ProblemError(f"variant of {problem.name}: {where}: {err['msg']}") from None

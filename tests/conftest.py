"""Shared fixtures; ``--runslow`` turns on the slow NLP / Monte Carlo tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from sepcasadi.problem.loader import load_problem
from sepcasadi.problem.schema import Problem

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run tests marked slow (full NLP set)")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def paper_problem() -> Problem:
    """The paper's 4-deg configuration (its inferred aero reading)."""
    return load_problem(PROBLEMS / "paper_4deg.yaml")


@pytest.fixture(scope="session")
def estimate_problem() -> Problem:
    """The paper's 4-deg configuration with the estimate aero reading (its
    nominal run collides: the windward strap-on noses into the core's nozzle)."""
    return load_problem(PROBLEMS / "paper_4deg_estimate.yaml")

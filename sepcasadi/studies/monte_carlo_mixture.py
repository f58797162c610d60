"""The importance-sampling proposal: shifted normals around the design points, and a
defensive share of the nominal density, in the standard normal space.

With ``K`` design points ``c_k`` (one per reachable failure mode,
:mod:`sepcasadi.studies.monte_carlo_form`) and the defensive share ``a_0``
the proposal over the random entries' ``z`` is::

    q(z) = a_0 phi(z) + sum_k a_k phi(z - c_k),    a_k = (1 - a_0) / K

(``phi`` the standard normal density). The defensive part bounds every
weight, ``w = phi(z) / q(z) <= 1 / a_0``, so no sample can dominate the
estimate however poor the design points are. Sample ``i`` draws its normal
numbers from stream 2 of :meth:`~sepcasadi.studies.dispersion.DispersionPlan.uniforms`
and its component from stream 3 (so a sample depends only on ``(seed, i)``).
``log w`` is computed in log space (``scipy.special.logsumexp``): with
``|c_k|`` of 6 or more the densities themselves underflow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import logsumexp, ndtr, ndtri

from sepcasadi.studies.dispersion import DispersionPlan

DEFENSIVE = 0.1  # share of the nominal density (a_0)


@dataclass(frozen=True)
class Mixture:
    """The proposal (module docstring): centres over the random entries, shares, labels."""

    centres: np.ndarray  # (K, k)
    labels: tuple[str, ...]  # per centre, its failure mode
    defensive: float = DEFENSIVE

    @property
    def shares(self) -> np.ndarray:
        """``[a_0, a_1 .. a_K]``."""
        k = len(self.centres)
        if k == 0:
            return np.array([1.0])
        return np.array([self.defensive] + [(1.0 - self.defensive) / k] * k)

    def log_weight(self, z: np.ndarray) -> np.ndarray:
        """``log phi(z) - log q(z)`` of rows ``z`` (n, k)."""
        z = np.atleast_2d(z)
        sq0 = 0.5 * np.einsum("ij,ij->i", z, z)
        terms = [-sq0]  # log phi(z) up to the common constant
        for c in self.centres:
            d = z - c
            terms.append(-0.5 * np.einsum("ij,ij->i", d, d))
        log_q = logsumexp(np.column_stack(terms), axis=1, b=self.shares[None, :])
        return -sq0 - log_q

    def draw(self, plan: DispersionPlan, seed: int, start: int, stop: int
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Samples ``start .. stop-1``: ``z`` over the random entries, component (0:
        nominal), log weight."""
        mask = plan.random_entries
        z = ndtri(plan.uniforms(seed, start, stop, stream=2))[:, mask]
        pick = plan.uniforms(seed, start, stop, stream=3)[:, 0]
        comp = np.searchsorted(np.cumsum(self.shares), pick, side="right")
        comp = np.minimum(comp, len(self.shares) - 1)
        for k, c in enumerate(self.centres, start=1):
            z[comp == k] += c
        return z, comp, self.log_weight(z)


def values_of_z(plan: DispersionPlan, z: np.ndarray) -> np.ndarray:
    """Parameter values (n, len(names)) of ``z`` (n, k) over the random entries."""
    full = np.zeros((len(z), len(plan.entries)))
    full[:, plan.random_entries] = z
    return plan.values(plan.deviations_of(ndtr(full)))

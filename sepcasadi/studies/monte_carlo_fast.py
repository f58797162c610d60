"""The hazard metric of a whole chunk of samples at once: compiled RK4, vectorised refinement.

Backend ``rk4`` of the Monte Carlo study. Per chunk (no Python per sample):

1. one compiled, mapped call (:mod:`sepcasadi.runtime.batch_rk`) integrates
   every sample with fixed-step RK4 on :data:`GRID` and returns states and
   rates on the grid, each strap-on's stroke left and clear margin on every
   grid point and the clearances (to the core, with its parts code, and
   between strap-ons) every :attr:`FastGrid.h_heavy`;
2. numpy finds, per sample and strap-on, the brackets of the events (end of
   stroke, clear, first contact) and of the smallest clearance inside the
   hazard interval, as :func:`~sepcasadi.runtime.hazard.hazard_metric` does;
3. mapped calls of the rows at the cubic Hermite state between grid samples
   refine them: events by regula falsi (Illinois), the minimum by
   :data:`N_SUB` samples over its two bracketing intervals and the vertex of
   the parabola through the best three.

The definition is :mod:`sepcasadi.runtime.hazard`'s. What differs is the
integration (RK4 on a fixed grid, not CVODES at 1e-10) and the sampling of
the clearance (every ``h_heavy``, refined around the minimum and events):
both effects are measured against the accurate path, never assumed
(``tests/studies/test_monte_carlo_fast.py`` on dispersed samples, the
benchmark on 200, and each run's ``accuracy_check``). A sample whose states
are not finite is reported failed.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.errors import CompileError, IntegrationError
from sepcasadi.model.clearance import FEATURES, N_FEATURES
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime.batch_rk import RKBatch, rk_batch, rk_grid
from sepcasadi.runtime.hazard import HazardEvaluator

N_SUB = 9  # samples of the clearance over the minimum's bracket, per round
N_ROUNDS = 3  # rounds, each over the two sub-intervals around the last round's best
N_ROOT = 8  # Illinois iterations of an event time (from a one-interval bracket)


@dataclass(frozen=True)
class FastGrid:
    """RK4 grid: steps ``h`` [s], ``h_band`` in ``band`` [s]; clearances every ``h_heavy``."""

    h: float = 0.01
    band: tuple[float, float] = (0.0, 0.07)
    h_band: float = 0.0005
    h_heavy: float = 0.01

    def times(self, t_final: float) -> tuple[np.ndarray, np.ndarray]:
        """(grid, indices of the heavy rows: every ``h_heavy`` and the last point)."""
        g = rk_grid(t_final, self.h, self.band, self.h_band)
        marks = np.arange(0.0, t_final + 1e-12, self.h_heavy)
        at = np.unique(np.r_[np.searchsorted(g, marks - 1e-12), len(g) - 1])
        return g, at[at < len(g)]


#: Measured (benchmarks/bench_monte_carlo.py, tests): see the module.
GRID = FastGrid()


@dataclass(frozen=True)
class ChunkMetric:
    """Per sample (rows) and strap-on (columns); NaN where none / failed."""

    clearance: np.ndarray
    t_clearance: np.ndarray
    t_release: np.ndarray
    t_clear: np.ndarray  # NaN: not clear by t_final
    t_contact: np.ndarray
    collision: np.ndarray
    parts: tuple[tuple[str, ...], ...]
    failed: tuple[str | None, ...]


class _Chunk:
    """States of one chunk on the grid, and rows between its samples (vectorised)."""

    def __init__(self, batch: RKBatch, P: np.ndarray) -> None:
        self.b, self.P = batch, P
        self.X, self.F, self.L, self.H = batch.run(P)
        self.t = batch.grid[batch.keep]
        self._maps: dict[tuple[int, int], ca.Function] = {}

    def rows(self, fun: ca.Function, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Rows of ``fun`` at times ``t`` of samples ``s`` (both (q,)) -> (q, rows)."""
        if not len(s):
            return np.zeros((0, fun.size1_out(0)))
        t = np.clip(t, self.t[0], self.t[-1])
        j = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        args = [t[None, :], np.vstack([self.t[j], self.t[j + 1]]), self.X[s, j].T,
                self.X[s, j + 1].T, self.F[s, j].T, self.F[s, j + 1].T, self.P[s].T]
        key = (id(fun), len(s))
        if key not in self._maps:
            self._maps[key] = fun.map(len(s))
        return self._maps[key].call([ca.DM(np.ascontiguousarray(a)) for a in args])[0].full().T

    def root(self, fun: ca.Function, k: int, sign: float, s: np.ndarray, a: np.ndarray,
             b: np.ndarray, va: np.ndarray, vb: np.ndarray) -> np.ndarray:
        """Time in [a, b] where ``sign * row k`` falls to zero (va > 0 >= vb), Illinois."""
        side = np.zeros(len(s))
        t = b
        for _ in range(N_ROOT):
            t = b - vb * (b - a) / np.where(vb != va, vb - va, -1.0)
            v = sign * self.rows(fun, s, t)[:, k]
            down = v <= 0
            va = np.where(down & (side < 0), 0.5 * va, va)  # same end twice: halve the other
            vb = np.where(~down & (side > 0), 0.5 * vb, vb)
            a, va = np.where(down, a, t), np.where(down, va, v)
            b, vb = np.where(down, t, b), np.where(down, v, vb)
            side = np.where(down, -1.0, 1.0)
        return t

    def first_down(self, fun: ca.Function, k: int, sign: float, t: np.ndarray,
                   v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First time ``sign * v`` (m, len(t)) falls to zero or below, refined; found."""
        w = sign * v
        nonpos = w <= 0
        found = nonpos.any(axis=1)
        j = np.argmax(nonpos, axis=1)
        out = np.where(found, t[0], t[-1]).astype(float)
        s = np.flatnonzero(found & (j > 0))
        if s.size:
            out[s] = self.root(fun, k, sign, s, t[j[s] - 1], t[j[s]],
                               w[s, j[s] - 1], w[s, j[s]])
        return out, found


def _minimum(ch: _Chunk, k: int, c: np.ndarray, th: np.ndarray, t_rel: np.ndarray,
             t_end: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, time, heavy rows there) of the minimum of heavy row k over [t_rel, t_end]."""
    m = len(c)
    s_all = np.arange(m)
    cand_t = [t_rel, t_end]
    fun = ch.b.between_heavy
    cand_rows = [ch.rows(fun, s_all, t_rel), ch.rows(fun, s_all, t_end)]
    inside = (th[None, :] > t_rel[:, None]) & (th[None, :] < t_end[:, None])
    s = np.flatnonzero(inside.any(axis=1))
    if s.size:
        j = np.argmin(np.where(inside[s], c[s], np.inf), axis=1)
        lo = np.maximum(th[np.maximum(j - 1, 0)], t_rel[s])
        hi = np.minimum(th[np.minimum(j + 1, len(th) - 1)], t_end[s])
        u = np.linspace(0.0, 1.0, N_SUB)
        r = np.arange(len(s))
        for _ in range(N_ROUNDS):
            tq = lo[:, None] + (hi - lo)[:, None] * u[None, :]
            rq = ch.rows(ch.b.between_heavy, np.repeat(s, N_SUB), tq.ravel()).reshape(
                len(s), N_SUB, -1)
            best = np.argmin(rq[:, :, k], axis=1)
            full_t, full_r = np.full(m, np.inf), np.full((m, rq.shape[2]), np.inf)
            full_t[s], full_r[s] = tq[r, best], rq[r, best]
            cand_t.append(full_t)
            cand_rows.append(full_r)
            lo, hi = tq[r, np.maximum(best - 1, 0)], tq[r, np.minimum(best + 1, N_SUB - 1)]
    vals = np.stack([r[:, k] for r in cand_rows], axis=1)
    pick = np.argmin(vals, axis=1)
    rows = np.stack(cand_rows, axis=1)[s_all, pick]
    return vals[s_all, pick], np.stack(cand_t, axis=1)[s_all, pick], rows


def _label(model: Model, feature: int, prefix: str) -> str:
    """As in :mod:`sepcasadi.runtime.hazard`: without aft frustum the aft rim is the base corner."""
    key = f"{prefix}.surface.aft_length"
    if feature == 1 and key in model.params.names and model.params.nominal()[
            model.params.index(key)] == 0.0:
        return FEATURES[3]
    return FEATURES[feature]


@dataclass(frozen=True)
class _RKSettings:
    grid: FastGrid

    def as_dict(self) -> dict:
        g = self.grid
        return {"method": "rk4 fixed step", "h_s": g.h, "band_s": list(g.band),
                "h_band_s": g.h_band, "h_clearance_s": g.h_heavy}


@dataclass(frozen=True)
class FastRunner:
    """Chunks of parameter vectors -> :class:`ChunkMetric` (built once per process)."""

    model: Model
    batch: RKBatch
    layout: tuple[dict, ...]  # per strap-on: light s, m; heavy c, parts, pairs (list)
    grid_spec: FastGrid
    backend: str = "rk4"

    @property
    def settings(self) -> _RKSettings:
        """What summary.json records of the integration (``integrator``)."""
        return _RKSettings(self.grid_spec)

    def chunk(self, P: np.ndarray) -> ChunkMetric:
        """The hazard metric of each row of ``P`` (module)."""
        ch = _Chunk(self.batch, P)
        m, ns = len(P), len(self.layout)
        ok = np.isfinite(ch.X).all(axis=(1, 2)) & np.isfinite(ch.H).all(axis=(1, 2))
        tg, th = self.batch.grid, self.batch.grid[self.batch.heavy_at]
        lt, ht = self.batch.between_light, self.batch.between_heavy
        out = {k: np.full((m, ns), np.nan) for k in
               ("clearance", "t_clearance", "t_release", "t_clear", "t_contact")}
        out["collision"] = np.zeros((m, ns), dtype=bool)
        codes = np.zeros((m, ns), dtype=int)
        for i, lay in enumerate(self.layout):
            if lay["s"] is None:
                t_rel = np.zeros(m)
            else:
                t_rel, _ = ch.first_down(lt, lay["s"], 1.0, tg, ch.L[:, lay["s"]])
            t_clr, cleared = ch.first_down(lt, lay["m"], -1.0, tg, ch.L[:, lay["m"]])
            t_end = np.maximum(t_rel, t_clr)
            c = ch.H[:, lay["c"]]
            val, t_min, rows = _minimum(ch, lay["c"], c, th, t_rel, t_end)
            hits = [ch.first_down(ht, lay["c"], 1.0, th, c)]
            hits += [ch.first_down(ht, k, 1.0, th, ch.H[:, k]) for k in lay["pairs"]]
            t_hit = np.min([np.where(f, t, np.inf) for t, f in hits], axis=0)
            dip = (val <= 0) & ~np.isfinite(t_hit)  # a dip below zero between heavy samples
            t_hit = np.where(dip, t_min, t_hit)
            out["clearance"][:, i], out["t_clearance"][:, i] = val, t_min
            out["t_release"][:, i], out["t_clear"][:, i] = t_rel, np.where(cleared, t_clr, np.nan)
            out["t_contact"][:, i] = np.where(np.isfinite(t_hit), t_hit, np.nan)
            out["collision"][:, i] = np.isfinite(t_hit)
            codes[:, i] = np.round(rows[:, lay["parts"]]).astype(int)
        parts = tuple(tuple(self._parts(int(codes[r, i]), i) if ok[r] else ""
                            for i in range(ns)) for r in range(m))
        for k in out:
            out[k][~ok] = np.nan if k != "collision" else False
        failed = tuple(None if g else "RK4 integration: states not finite" for g in ok)
        return ChunkMetric(parts=parts, failed=failed, **out)

    def _parts(self, code: int, i: int) -> str:
        fa, fb = divmod(code, N_FEATURES)
        s = self.model.strapon_names[i]
        return f"{_label(self.model, fa, f'strapons.{s}')}/{_label(self.model, fb, 'core')}"


def _pairs(model: Model, strapon: str) -> list[int]:
    """Output rows of the clearances between ``strapon`` and another strap-on."""
    out = []
    for r, key in enumerate(model.output_table.names):
        try:
            q = names.parse(key)
        except ValueError:
            continue
        if q.quantity == names.CLEARANCE and q.other not in (None, names.CORE) and \
                strapon in (q.body, q.other):
            out.append(r)
    return out


def fast_runner(model: Model, sim: Simulation, grid: FastGrid = GRID) -> FastRunner:
    """Build and compile (cached) the ``rk4`` runner of ``model``.

    Raises
    ------
    IntegrationError
        No compiler, or compiling failed.
    """
    plain = HazardEvaluator.of(model, 2)
    rows = plain.rows.rows
    light: list[int] = []
    heavy: list[int] = []

    def slot(lst: list[int], row: int) -> int:
        if row not in lst:
            lst.append(row)
        return lst.index(row)

    layout = []
    for s, lay in zip(model.strapon_names, plain.layout, strict=True):
        layout.append({
            "s": None if lay["s"] is None else slot(light, rows[lay["s"]]),
            "m": slot(light, rows[lay["m"]]), "c": slot(heavy, rows[lay["c"]]),
            "parts": slot(heavy, rows[lay["parts"]]),
            "pairs": [slot(heavy, r) for r in _pairs(model, s)]})
    g, at = grid.times(sim.t_final)
    try:
        batch = rk_batch(model, g, light, heavy, at, np.arange(len(g)))
    except CompileError as exc:
        raise IntegrationError(f"Monte Carlo, rk4 backend: {exc}") from None
    return FastRunner(model, batch, tuple(layout), grid)

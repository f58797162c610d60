"""The hazard metric of a whole chunk of samples at once: compiled RK4, vectorised refinement.

Backend ``rk4`` of the Monte Carlo study. Per chunk (no Python per sample):

1. one compiled call integrates every sample with fixed-step RK4 on
   :data:`GRID` (:mod:`sepcasadi.runtime.batch_simd`: lane kernels, 8
   samples per SIMD instruction where the compiler allows, the same numbers
   as :mod:`sepcasadi.runtime.batch_rk`'s CasADi map, which is the fallback
   if the lane rewriter does not know the model's C) and returns states and
   rates on the grid, each strap-on's stroke left and clear margin on every
   grid point and the clearances (to the core, with its parts code, and
   between strap-ons) every :attr:`FastGrid.h_heavy`;
2. numpy finds, per sample and strap-on, the brackets of the events (end of
   stroke, clear, first sign change of each clearance), of the local minima
   to refine for the smallest clearance inside the hazard interval and of
   the dips to refine for a contact between samples, as
   :func:`~sepcasadi.runtime.hazard.hazard_metric` does;
3. mapped calls of the rows at the cubic Hermite state between grid samples
   refine them (:mod:`sepcasadi.studies.monte_carlo_refine`): events by
   rounds of samples inside the bracket then the chord, minima by rounds of
   samples over the two intervals around each, then around the best;
4. the first contact with the core, each pair's first contact (the pair's
   clearance is held by the strap-on that comes first) and ``t_clear`` are
   classified by the one verdict
   (:func:`~sepcasadi.studies.monte_carlo_verdict.judge`, the functions of
   :mod:`sepcasadi.runtime.verdict`): ``collision`` is a failure-class
   contact, not any contact.

The definition is :mod:`sepcasadi.runtime.hazard`'s. What differs is the
integration (RK4 on a fixed grid, not CVODES at 1e-10) and the sampling of
the clearance (every ``h_heavy``, refined around the minimum and events):
both effects are measured against the accurate path, never assumed
(``tests/studies/test_monte_carlo_fast.py`` on dispersed samples, the
benchmark on 240, and each run's ``accuracy_check``). A sample released
outside :attr:`FastGrid.release_window` or whose states are not finite is
re-run on the CVODES batch path (:meth:`FastRunner.redo`).

Measured on the paper's dispersions (240 samples, 480 strap-ons; 2026-12-15,
``benchmarks/bench_monte_carlo.py``): every clearance within 0.11 mm of the
accurate path where it is positive and 0.64 mm against it on a 5x finer
output grid everywhere (deep inside the core the 5 ms grid's own refinement
misses by up to 3.4 mm, :mod:`~sepcasadi.studies.monte_carlo_check`);
release and clear times within 3e-6 s; the same collision flags. The grid:
0.5 ms steps up to 0.07 s (the springs' stroke: 1 ms steps there err by
0.46 mm, from the stroke phase itself, not only its end), 10 ms after; the
clearances every 10 ms (20 ms lost contacts). Time per sample (one core):
~1.1 ms the RK4 steps (283, four right-hand sides of ~1 us each), ~1.6 ms
the three clearances on the 151 heavy points (~6,400 operations, ~3.5 us,
each), ~0.2 ms the rest. The hazard interval cannot end the integration
early: first contacts after ``t_clear`` (a strap-on meeting the other one
at ~1.2-1.35 s) count.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from sepcasadi.errors import CompileError, IntegrationError
from sepcasadi.model.clearance import N_FEATURES
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime.batch_rk import (
    RKBatch,
    block_function,
    call_columns,
    compiled_many,
    hermite_states,
    rk_batch,
    rk_grid,
)
from sepcasadi.runtime.batch_simd import LaneBatch, lane_batch
from sepcasadi.runtime.compiled import require_compiler
from sepcasadi.runtime.hazard import HazardEvaluator, _label
from sepcasadi.runtime.simd import NATIVE_OPT, native_opt
from sepcasadi.studies.monte_carlo_refine import (
    K_USED,
    contact,
    contact_by_minimum,
    first_down,
    minimum,
)
from sepcasadi.studies.monte_carlo_verdict import judge, strapon_pairs

RK4_CHUNK = 256  # samples per call in the study (rate flat from ~64 on; memory ~25 MB)


@dataclass(frozen=True)
class FastGrid:
    """RK4 grid: ``pieces`` ``(t_k [s], h_k [s])`` then steps ``h`` [s]
    (:func:`~sepcasadi.runtime.batch_rk.rk_grid`); clearances every ``h_heavy``.

    ``release_window``: the springs' end of stroke must fall in it (the fine
    pieces); a sample released outside is re-run on the CVODES batch path.
    """

    h: float = 0.01
    pieces: tuple[tuple[float, float], ...] = ((0.07, 0.0005),)
    h_heavy: float = 0.01
    release_window: tuple[float, float] = (0.0, 0.058)

    def times(self, t_final: float) -> tuple[np.ndarray, np.ndarray]:
        """(grid, indices of the heavy rows: every ``h_heavy`` and the last point)."""
        g = rk_grid(t_final, self.h, self.pieces)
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
    t_contact: np.ndarray  # first contact, any partner
    collision: np.ndarray  # a failure-class contact (the one verdict)
    t_core_contact: np.ndarray  # first contact with the core
    t_pair_contact: np.ndarray  # (m, n_pairs): each pair's first contact (strapon_pairs)
    parts: tuple[tuple[str, ...], ...]
    failed: tuple[str | None, ...]


class _Chunk:
    """States of one chunk on the grid, and rows between its samples (vectorised)."""

    def __init__(self, batch: RKBatch | LaneBatch, P: np.ndarray,
                 maps: dict[tuple[int, int], ca.Function]) -> None:
        self.b, self.P = batch, P
        self.X, self.F, self.L, self.H = batch.run(P)
        self.t = batch.grid[batch.keep]
        self._maps = maps  # the runner's mapped block Functions, by (id, size)

    def rows(self, blocks: dict[int, ca.Function], s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Rows of ``blocks[k]`` at times ``t`` (q, k) of samples ``s`` (q,) -> (q, rows, k)."""
        q, k = t.shape
        fun = blocks[k]
        if not q:
            return np.zeros((0, fun.size1_out(0), k))
        size = max(8, 1 << (q - 1).bit_length())  # a few map sizes, built once (~ms each)
        key = (id(fun), size)
        if key not in self._maps:
            self._maps[key] = fun.map(size)
        pad = np.r_[np.arange(q), np.full(size - q, q - 1)]
        s, t = s[pad], t[pad]
        x = hermite_states(self.t, self.X, self.F, np.repeat(s, k), t.ravel())
        out = call_columns(self._maps[key], [t.ravel(), x, self.P[s]])[0]
        return out.reshape(size, k, -1).transpose(0, 2, 1)[:q]


@dataclass(frozen=True)
class _RKSettings:
    grid: FastGrid
    kernels: str

    def as_dict(self) -> dict:
        g = self.grid
        return {"method": "rk4 fixed step", "kernels": self.kernels, "h_s": g.h,
                "pieces_s": [list(p) for p in g.pieces], "h_clearance_s": g.h_heavy,
                "release_window_s": list(g.release_window)}


@dataclass(frozen=True)
class StraponBlocks:
    """Per strap-on: positions of its light rows, heavy grid rows, and row Functions by k."""

    stroke: int | None  # in the light rows (None: no springs)
    margin: int
    clearance: int  # in the heavy rows
    pairs: tuple[int, ...]  # in the heavy rows (the pairs this strap-on comes first in)
    partners: tuple[int, ...]  # the other strap-on of each of those pairs
    light: dict[int, ca.Function]  # all light rows
    core: dict[int, ca.Function]  # (clearance to the core, parts code)
    pair: tuple[dict[int, ca.Function], ...]  # one clearance to another strap-on each


@dataclass(frozen=True)
class FastRunner:
    """Chunks of parameter vectors -> :class:`ChunkMetric` (built once per process)."""

    model: Model
    batch: RKBatch | LaneBatch
    strapons: tuple[StraponBlocks, ...]
    grid_spec: FastGrid
    backend: str = "rk4"
    _maps: dict[tuple[int, int], ca.Function] = field(default_factory=dict, repr=False,
                                                      compare=False)

    @property
    def settings(self) -> _RKSettings:
        """What summary.json records of the integration (``integrator``)."""
        b = self.batch
        kernels = (f"{'simd' if b.simd else 'scalar'} lanes x8 ({b.opt})"
                   if isinstance(b, LaneBatch) else "casadi map")
        return _RKSettings(self.grid_spec, kernels)

    def _strapon(self, ch: _Chunk, sb: StraponBlocks) -> dict[str, np.ndarray]:
        m = len(ch.P)
        tg, th = self.batch.grid, self.batch.grid[self.batch.heavy_at]
        if sb.stroke is None:
            t_rel = np.zeros(m)
        else:
            t_rel, _ = first_down(ch, sb.light, sb.stroke, 1.0, tg, ch.L[:, sb.stroke])
        t_clr, cleared = first_down(ch, sb.light, sb.margin, -1.0, tg, ch.L[:, sb.margin])
        t_end = np.maximum(t_rel, t_clr)
        c = ch.H[:, sb.clearance]
        val, t_min, rows = minimum(ch, sb.core, c, th, t_rel, t_end)
        t_core = contact_by_minimum(ch, sb.core, th, c, val, t_min, contact(ch, sb.core, th, c))
        pairs = [contact(ch, f, th, ch.H[:, k]) for k, f in zip(sb.pairs, sb.pair, strict=True)]
        return {"clearance": val, "t_clearance": t_min, "t_release": t_rel,
                "t_clear": np.where(cleared, t_clr, np.nan),
                "t_core_contact": np.where(np.isfinite(t_core), t_core, np.nan),
                "t_pairs": [np.where(np.isfinite(t), t, np.nan) for t in pairs],
                "code": np.round(rows[:, 1]).astype(int)}

    def chunk(self, P: np.ndarray) -> ChunkMetric:
        """The hazard metric of each row of ``P`` (module)."""
        ch = _Chunk(self.batch, P, self._maps)
        per = [self._strapon(ch, sb) for sb in self.strapons]
        ok = np.isfinite(ch.X).all(axis=(1, 2)) & np.isfinite(ch.H).all(axis=(1, 2))
        out = {k: np.stack([d[k] for d in per], axis=1) for k in per[0]
               if k not in ("code", "t_pairs")}
        t_pair = [t for d in per for t in d["t_pairs"]]  # strapon_pairs order
        out["t_pair_contact"] = (np.stack(t_pair, axis=1) if t_pair
                                 else np.zeros((len(P), 0)))
        for v in out.values():
            v[~ok] = np.nan
        # collision and first contact by the one verdict (the requirement plays no part)
        v = judge(out["t_core_contact"], out["t_pair_contact"], out["t_clear"],
                  out["clearance"], ~ok, strapon_pairs(self.model), self.model.strapon_names,
                  self.model.rules, 0.0)
        out["collision"], out["t_contact"] = v.collision, v.t_contact
        parts = tuple(tuple(self._parts(P[r], int(d["code"][r]), i) if ok[r] else ""
                            for i, d in enumerate(per)) for r in range(len(P)))
        failed = tuple(None if g else "RK4 integration: states not finite" for g in ok)
        return ChunkMetric(parts=parts, failed=failed, **out)

    def redo(self, r: ChunkMetric) -> np.ndarray:
        """Samples this runner cannot vouch for: failed, or released outside the window."""
        lo, hi = self.grid_spec.release_window
        inside = (r.t_release >= lo) & (r.t_release <= hi)
        return ~inside.all(axis=1) | np.array([f is not None for f in r.failed], dtype=bool)

    def _parts(self, p: np.ndarray, code: int, i: int) -> str:
        fa, fb = divmod(code, N_FEATURES)
        s, m = self.model.strapon_names[i], self.model
        return f"{_label(m, p, fa, f'strapons.{s}')}/{_label(m, p, fb, 'core')}"


def _blocks(model: Model, stem: str, specs: dict[str, list[int]]) -> dict[str, dict]:
    """Compile (one library) the block Functions of each row set, for every k used."""
    ks = sorted(K_USED)
    funs = [block_function(model, rows, k, f"{name}_{k}") for name, rows in specs.items()
            for k in ks]
    lib = compiled_many(funs, stem, large=True)
    return {name: {k: lib[f"{name}_{k}"] for k in ks} for name in specs}


def _batch(model: Model, g: np.ndarray, light: list[int], heavy: list[int],
           at: np.ndarray, threads: int, lanes: bool) -> RKBatch | LaneBatch:
    """The lane kernels' native build (SIMD over 8 samples; the same numbers) unless
    ``lanes`` is False, the compiler refuses a native flag or the lane rewriter does
    not know the model's C; else CasADi's map (faster than the lanes' scalar build:
    ``benchmarks/README.md``)."""
    if lanes and native_opt(require_compiler()) == NATIVE_OPT:
        try:
            return lane_batch(model, g, light, heavy, at, np.arange(len(g)), threads,
                              NATIVE_OPT)
        except CompileError:
            pass
    return rk_batch(model, g, light, heavy, at, np.arange(len(g)), threads)


def fast_runner(model: Model, sim: Simulation, grid: FastGrid = GRID,
                threads: int = 1, lanes: bool = True) -> FastRunner:
    """Build and compile (cached) the ``rk4`` runner of ``model``.

    ``threads``: the integration over a chunk's samples runs on that many
    threads (the same numbers as serial). ``lanes``: integrate with the lane
    kernels of :mod:`~sepcasadi.runtime.batch_simd` if the compiler takes
    the native flags (SIMD over 8 samples; the same numbers as CasADi's
    scalar map, which is the fallback).

    Raises
    ------
    IntegrationError
        No compiler, or compiling failed.
    """
    plain = HazardEvaluator.of(model, 2)
    rows = plain.rows.rows
    light = [rows[lay[k]] for lay in plain.layout for k in ("s", "m") if lay[k] is not None]
    heavy = [rows[lay["c"]] for lay in plain.layout]
    pairs = [[rows[k] for k, _ in lay["pairs"].values()] for lay in plain.layout]
    partners = [tuple(model.strapon_names.index(o) for o in lay["pairs"])
                for lay in plain.layout]
    heavy += sorted({r for pr in pairs for r in pr})
    specs: dict[str, list[int]] = {"light": light}
    for i, lay in enumerate(plain.layout):
        specs[f"core{i}"] = [rows[lay["c"]], rows[lay["parts"]]]
    for r in heavy[len(plain.layout):]:
        specs[f"pair{r}"] = [r]
    g, at = grid.times(sim.t_final)
    try:
        batch = _batch(model, g, light, heavy, at, threads, lanes)
        blocks = _blocks(model, "rk_blocks", specs)
    except CompileError as exc:
        raise IntegrationError(f"Monte Carlo, rk4 backend: {exc}") from None
    strapons = []
    for i, (lay, pr) in enumerate(zip(plain.layout, pairs, strict=True)):
        strapons.append(StraponBlocks(
            None if lay["s"] is None else light.index(rows[lay["s"]]),
            light.index(rows[lay["m"]]), i, tuple(heavy.index(r) for r in pr), partners[i],
            blocks["light"], blocks[f"core{i}"], tuple(blocks[f"pair{r}"] for r in pr)))
    return FastRunner(model, batch, tuple(strapons), grid)

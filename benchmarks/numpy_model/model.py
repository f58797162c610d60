"""The baseline right-hand side: one core and N strap-ons (see the package docstring)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .algebra import (
    N_STATE,
    X_S,
    ParamReader,
    cross,
    cross_rows_sum,
    dcm_quaternion,
    skew,
    table_factor,
)
from .parts import AeroNp, RigidBody, SpringsNp, StrapOnNp, _free_body


class NumpyModel:
    """Hand-written numpy right-hand side of one core and N strap-ons.

    Parameters
    ----------
    problem
        The validated problem (structure: force switches, spring count,
        interference law, tables).
    names, values
        The parameter vector by name (``model.params.names`` and a ``p``).

    Notes
    -----
    Build with :meth:`from_model` for the nominal numbers of a CasADi model.
    """

    def __init__(self, problem, names: Sequence[str], values: Sequence[float]) -> None:
        r = ParamReader(names, values)
        self.forces = problem.forces
        self.core = self._body(r, "core")
        self.core_force_B = np.zeros(3)
        self.core_moment_B = np.zeros(3)
        self.core_table = None
        if self.forces.thrust:
            self.core_force_B = r.vector("core.thrust.force_B")
            self.core_moment_B = r.vector("core.thrust.moment_B")
            self.core_table = self._table(r, "core.thrust", problem.core.thrust.table)
        self.gravity_L = (r.vector("environment.gravity_L") if self.forces.gravity
                          else np.zeros(3))
        self.omega0_B = r.vector("stack_rates")
        self.quaternion_gain = r.scalar("simulation.quaternion_gain")
        self.width = (r.scalar("simulation.contact_smoothing") if self.forces.springs
                      else 1.0)
        self.v_air_L = np.zeros(3)
        if self.forces.aero:
            speed = r.scalar("environment.mach") * r.scalar("environment.speed_of_sound")
            a = r.scalar("environment.angle_of_attack")
            b = r.scalar("environment.sideslip")
            self.v_air_L = speed * np.array([math.cos(a) * math.cos(b), math.sin(b),
                                             math.sin(a) * math.cos(b)])
        self.strapons = tuple(self._strapon(r, problem, n) for n in problem.strapons)
        self.bodies = (self.core, *(s.body for s in self.strapons))

    @classmethod
    def from_model(cls, problem, model, p: np.ndarray | None = None) -> NumpyModel:
        """Numpy model at ``p`` (default: the nominal values) of a CasADi model."""
        values = model.params.values if p is None else p
        return cls(problem, model.params.names, values)

    # -- assembly -------------------------------------------------------------

    @staticmethod
    def _body(r: ParamReader, pre: str) -> RigidBody:
        inertia = r.symmetric(f"{pre}.inertia_B")
        return RigidBody(mass=r.scalar(f"{pre}.mass"), inertia_B=inertia,
                         inertia_inv_B=np.linalg.inv(inertia), cg_L0=r.vector(f"{pre}.cg_L"))

    @staticmethod
    def _table(r: ParamReader, pre: str, table) -> tuple[np.ndarray, np.ndarray] | None:
        if table is None:
            return None
        n = len(table.time)
        return r.vector(f"{pre}.table.time", n), r.vector(f"{pre}.table.factor", n)

    def _strapon(self, r: ParamReader, problem, name: str) -> StrapOnNp:
        cfg = problem.strapons[name]
        pre = f"strapons.{name}"
        body = self._body(r, pre)
        e = r.vector(f"{pre}.outward_C")
        tail_f, tail_m, tail_table = np.zeros(3), np.zeros(3), None
        if self.forces.thrust:
            axial = r.scalar(f"{pre}.tail_off.axial")
            side = r.scalar(f"{pre}.tail_off.side")
            yaw = r.scalar(f"{pre}.tail_off.yawing_moment")
            tail_f = axial * X_S + side * e
            tail_m = yaw * cross(X_S, e)
            tail_table = self._table(r, f"{pre}.tail_off", cfg.tail_off.table)
        springs = None
        if self.forces.springs and cfg.springs:
            rows = {"k": [], "d0": [], "c": [], "s": [], "n": [], "off": [], "pad": [],
                    "slip0": []}
            for j, sp in enumerate(cfg.springs):
                sp_pre = f"{pre}.springs.{j}"
                n_C = e if sp.direction_C is None else r.vector(f"{sp_pre}.direction_C")
                c = r.vector(f"{sp_pre}.core_point_C")
                s = r.vector(f"{sp_pre}.strapon_point_S")
                rows["k"].append(r.scalar(f"{sp_pre}.stiffness"))
                rows["d0"].append(r.scalar(f"{sp_pre}.compression"))
                rows["c"].append(c)
                rows["s"].append(s)
                rows["n"].append(n_C)
                gap0 = (body.cg_L0 + s) - (self.core.cg_L0 + c)
                rows["off"].append(float(gap0 @ n_C))
                rows["slip0"].append(gap0 - (gap0 @ n_C) * n_C)
                rows["pad"].append(r.scalar(f"{sp_pre}.pad_radius"))
            springs = SpringsNp(
                *(np.array(rows[k]) for k in ("k", "d0", "c", "s", "n", "off")),
                strapon_arm_S=np.hstack([skew(s) for s in rows["s"]]),
                pad_radius=np.array(rows["pad"]),
                slip0_C=np.array(rows["slip0"]),
            )
        aero = None
        if self.forces.aero:
            aero = self._aero(r, problem, name)
        return StrapOnNp(name=name, body=body, outward=e, tail_force_S=tail_f,
                         tail_moment_S=tail_m, tail_table=tail_table,
                         springs=springs, aero=aero)

    @staticmethod
    def _aero(r: ParamReader, problem, name: str) -> AeroNp:
        cfg = problem.strapons[name].aero
        ap = f"strapons.{name}.aero"
        form = "estimate" if cfg.free_body.form == "estimate" else "linear"
        if cfg.free_body.form not in ("estimate", "linear", "two_column_fit"):
            raise NotImplementedError(f"free-body form {cfg.free_body.form!r}")
        keys = (("nose_normal_slope", "nose_cp_x", "fin_normal_slope", "fin_cp_x")
                if form == "estimate" else
                ("C_S.intercept", "C_S.slope", "C_YM.intercept", "C_YM.slope"))
        fb = {k: r.scalar(f"{ap}.free_body.{k}")
              for k in (*keys, "crossflow_coefficient", "crossflow_cp_x")}
        env = problem.environment
        speed = env.mach * env.speed_of_sound
        e = np.array(problem.strapons[name].outward_C)

        def beta_at(incidence_deg: float) -> float:
            al, b = math.radians(incidence_deg), math.radians(env.sideslip_deg)
            u = speed * np.array([math.cos(al) * math.cos(b), math.sin(b),
                                  math.sin(al) * math.cos(b)])
            return math.atan2(float(u @ e), float(u[0]))

        tc = cfg.free_body.two_column_fit
        if cfg.free_body.form == "linear":
            edges = tuple(math.radians(v) for v in cfg.free_body.linear.fitted_range_deg)
        elif (cfg.free_body.form == "two_column_fit" and tc is not None
              and tc.fitted_range_deg is not None):
            edges = tuple(math.radians(v) for v in tc.fitted_range_deg)
        else:
            edges = tuple(sorted(beta_at(tp.incidence_deg) for tp in cfg.tests))
        return AeroNp(
            q_inf=r.scalar("environment.dynamic_pressure"),
            speed_inf=r.scalar("environment.mach") * r.scalar("environment.speed_of_sound"),
            area=r.scalar(f"{ap}.reference_area"),
            reference_length=r.scalar(f"{ap}.reference_length"),
            x_ref=r.scalar(f"{ap}.moment_reference_x"),
            form=form, fb=fb, edges=edges,
            tests={c: r.scalar(f"{ap}.{c}.calibration_test") for c in ("C_S", "C_YM")},
            beta_cal=beta_at(cfg.calibration_incidence_deg),
            decay_length=r.scalar(f"{ap}.interference.decay_length"),
            law=cfg.interference.law,
            C_A_zero_gap=r.scalar(f"{ap}.axial.C_A_zero_gap"),
            C_A_free=r.scalar(f"{ap}.axial.C_A_free"),
            axial_decay_length=r.scalar(f"{ap}.axial.decay_length"),
            C_mq=r.scalar(f"{ap}.damping.C_mq"),
            k={m: r.scalar(f"{ap}.multipliers.{m}")
               for m in ("C_SF", "C_SI", "C_YMF", "C_YMI", "C_A")},
            constant_q=env.dynamic_pressure_model == "constant",
        )

    # -- numerics -------------------------------------------------------------

    @property
    def n_state(self) -> int:
        """Length of the state vector."""
        return N_STATE * len(self.bodies)

    def x0(self) -> np.ndarray:
        """Initial state, paper Eqs. (4), (8): frames aligned with L, rates W0, v = W0 x d0."""
        parts = []
        for b in self.bodies:
            parts += [b.cg_L0, cross(self.omega0_B, b.cg_L0), np.array([1.0, 0, 0, 0]),
                      self.omega0_B]
        return np.concatenate(parts)

    def aero_loads(self, s: StrapOnNp, C_SL: np.ndarray, v_S: np.ndarray,
                   rel_C: np.ndarray, rel0_C: np.ndarray,
                   omega_S: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
        """Aero force and moment on a strap-on (its axes) and the coefficients.

        Parameters
        ----------
        s
            The strap-on.
        C_SL
            Its direction-cosine matrix (L to S).
        v_S
            Its CG velocity relative to L, own axes [m/s].
        rel_C, rel0_C
            Its CG relative to the core CG in core axes, now and at t = 0 [m].
        omega_S
            Its body rates (rate damping; None: no damping term).
        """
        ae = s.aero
        e = s.outward
        u_S = C_SL @ self.v_air_L + v_S
        beta = math.atan2(float(u_S @ e), float(u_S[0]))
        d = math.hypot(rel_C[1], rel_C[2]) - math.hypot(rel0_C[1], rel0_C[2])
        dx = -(rel_C[0] - rel0_C[0])
        if ae.law == "exponential":
            decay = math.exp(-max(d, 0.0) / ae.decay_length)
        else:
            decay = 1.0 / (1.0 + max(d, 0.0) / ae.decay_length) ** 2
        k = ae.k
        c_sf, c_ymf = _free_body(ae, beta)
        cal_s, cal_ym = _free_body(ae, ae.beta_cal)
        C_S = k["C_SF"] * c_sf + k["C_SI"] * (ae.tests["C_S"] - cal_s) * decay
        C_YM = k["C_YMF"] * c_ymf + k["C_YMI"] * (ae.tests["C_YM"] - cal_ym) * decay
        C_A = k["C_A"] * (ae.C_A_free + (ae.C_A_zero_gap - ae.C_A_free)
                          * math.exp(-max(dx, 0.0) / ae.axial_decay_length))
        speed = float(np.linalg.norm(u_S))
        if ae.constant_q:  # Table 2's q and speed throughout
            speed = ae.speed_inf
        qS = ae.q_inf * speed**2 / ae.speed_inf**2 * ae.area
        force_S = qS * (C_S * e - C_A * X_S)
        moment_S = (qS * ae.reference_length * C_YM * cross(X_S, e)
                    + cross(np.array([ae.x_ref, 0.0, 0.0]), force_S))
        if omega_S is not None:
            w_perp = omega_S - omega_S[0] * X_S
            moment_S = moment_S + (qS * ae.reference_length * ae.C_mq * ae.reference_length
                                   / (2 * speed) * w_perp)
        return force_S, moment_S, {"beta": beta, "C_S": C_S, "C_YM": C_YM, "C_A": C_A,
                                   "d": d, "dx": dx}

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """Time derivative of the state at time ``t`` [s].

        Parameters
        ----------
        t
            Time since separation initiation [s].
        x
            State, ``13 * (1 + number of strap-ons)`` entries.

        Returns
        -------
        numpy.ndarray
            dx/dt, same layout as ``x``.
        """
        nb = len(self.bodies)
        n = N_STATE
        r_L = [x[n * i:n * i + 3] for i in range(nb)]
        v_B = [x[n * i + 3:n * i + 6] for i in range(nb)]
        quat = [x[n * i + 6:n * i + 10] for i in range(nb)]
        omega_B = [x[n * i + 10:n * i + 13] for i in range(nb)]
        C_BL = [dcm_quaternion(q) for q in quat]
        force_B = [C_BL[i] @ (self.bodies[i].mass * self.gravity_L) for i in range(nb)]
        moment_B = [np.zeros(3) for _ in range(nb)]

        if self.forces.thrust:
            f = table_factor(t, self.core_table)
            force_B[0] = force_B[0] + f * self.core_force_B
            moment_B[0] = moment_B[0] + f * self.core_moment_B
        C_CL = C_BL[0]
        for i, s in enumerate(self.strapons, start=1):
            C_SL = C_BL[i]
            if self.forces.thrust:
                f = table_factor(t, s.tail_table)
                force_B[i] = force_B[i] + f * s.tail_force_S
                moment_B[i] = moment_B[i] + f * s.tail_moment_S
            sp = s.springs
            if sp is not None:
                # One row per spring; row-vector forms of C^T a are a @ C.
                n_L = sp.direction_C @ C_CL
                P_S = r_L[i] + sp.strapon_point_S @ C_SL
                P_C = r_L[0] + sp.core_point_C @ C_CL
                extension = ((P_S - P_C) * n_L).sum(axis=1) - sp.extension_offset
                gap_C = (P_S - P_C) @ C_CL.T
                slip_C = (gap_C - (gap_C * sp.direction_C).sum(axis=1)[:, None]
                          * sp.direction_C) - sp.slip0_C
                pad2 = sp.pad_radius**2
                on_pad = 0.5 * (1.0 + np.tanh(100.0 * (pad2 - (slip_C**2).sum(axis=1)) / pad2))
                magnitude = on_pad * sp.stiffness * self.width * np.logaddexp(
                    0.0, (sp.compression - extension) / self.width)
                f_on_S_L = magnitude[:, None] * n_L
                F_S = f_on_S_L @ C_SL.T
                F_C = -(f_on_S_L @ C_CL.T)
                force_B[i] = force_B[i] + F_S.sum(axis=0)
                moment_B[i] = moment_B[i] + sp.strapon_arm_S @ F_S.ravel()
                force_B[0] = force_B[0] + F_C.sum(axis=0)
                # The reaction on the core acts at the contact point P_S (the
                # spring is guided by the core and presses on the strap-on).
                moment_B[0] = moment_B[0] + cross_rows_sum((P_S - r_L[0]) @ C_CL.T, F_C)
            if s.aero is not None:
                rel_C = C_CL @ (r_L[i] - r_L[0])
                rel0_C = s.body.cg_L0 - self.core.cg_L0
                F_A, M_A, _ = self.aero_loads(s, C_SL, v_B[i], rel_C, rel0_C, omega_B[i])
                force_B[i] = force_B[i] + F_A
                moment_B[i] = moment_B[i] + M_A

        xdot = np.empty(n * nb)
        for i, b in enumerate(self.bodies):
            w = omega_B[i]
            q0, qv = quat[i][0], quat[i][1:4]
            xdot[n * i:n * i + 3] = C_BL[i].T @ v_B[i]
            xdot[n * i + 3:n * i + 6] = force_B[i] / b.mass - cross(w, v_B[i])
            pull = self.quaternion_gain * (1.0 - float(quat[i] @ quat[i]))
            xdot[n * i + 6] = -0.5 * float(qv @ w) + pull * q0
            xdot[n * i + 7:n * i + 10] = 0.5 * (q0 * w + cross(qv, w)) + pull * qv
            xdot[n * i + 10:n * i + 13] = b.inertia_inv_B @ (
                moment_B[i] - cross(w, b.inertia_B @ w))
        return xdot

"""The energy-optimal Crouch-to-Stand motion: direct transcription on the Pinocchio model, solved by IPOPT."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy import sparse
from scipy.interpolate import BSpline

from standup.io.exceptions import InputError
from standup.model.envelope import TorqueSpeedEnvelope
from standup.model.minimum_jerk import minimum_jerk_profile
from standup.model.route import Route

#: Degree of the B-spline that carries the ankle and knee trajectories: quintic, so that the
#: acceleration (and hence the torque) is continuous and both ends can be put at rest.
SPLINE_DEGREE = 5
#: Control points fixed at each end: the value, and zero velocity and acceleration there.
FIXED_PER_END = 3


# ------------------------------------------------------------------------------- time profiles
def torso_blend(model) -> tuple[float, float]:
    """The learner's torso rule (``[sim] torso_pitch = "blend"``, standup/sim/step.py ``hip_command``) as
    pitch = p0 + slope * (knee_crouch - knee): the torso pitch runs linearly with the knee's progress
    from Crouch's pitch (-0.053 rad for NAO) to Stand's, so the hip starts exactly at Crouch and ends
    exactly at Stand. Returns (p0 rad, slope rad/rad)."""
    crouch, stand = model.posture("crouch"), model.posture("stand")
    p0, p1 = model.torso_pitch(crouch), model.torso_pitch(stand)
    span = crouch[1] - stand[1]
    return p0, (p1 - p0) / span if abs(span) > 1e-12 else 0.0


def sample_times(duration_s: float, dt_s: float, source="optimal") -> np.ndarray:
    """Times 0, dt, ..., T (s); T must be a whole number of steps."""
    steps = duration_s / dt_s
    if duration_s <= 0 or abs(steps - round(steps)) > 1e-6 or round(steps) < 2:
        raise InputError(source, f"duration {duration_s} s must be a positive whole number (>= 2) of {dt_s} s steps")
    n = int(round(steps))
    return np.linspace(0.0, duration_s, n + 1)


# ---------------------------------------------------------------------------------- problem
def spline_basis(duration_s: float, intervals: int, t: np.ndarray) -> np.ndarray:
    """(3, len(t), K) values, first and second derivatives of the K clamped uniform quintic B-spline bases."""
    p = SPLINE_DEGREE
    knots = np.concatenate([np.zeros(p), np.linspace(0.0, duration_s, intervals + 1), np.full(p, duration_s)])
    k = len(knots) - p - 1
    out = np.empty((3, len(t), k))
    for i in range(k):
        c = np.zeros(k)
        c[i] = 1.0
        b = BSpline(knots, c, p)
        for d in range(3):
            out[d, :, i] = b.derivative(d)(t) if d else b(t)
    return out


@dataclass
class Trajectory:
    """Joint angles, velocities and accelerations (N, 3) at times t (N,), order (ankle, knee, hip)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


class StandUpProblem:
    """The transcription: ankle and knee are quintic B-splines whose end control points fix Crouch and
    Stand at rest; the hip follows the torso rule; torques and ground wrench come from Pinocchio's RNEA
    at every sample of a time grid, with analytical derivatives (``pin.computeRNEADerivatives``).

    Decision vector x: the free control points, ankle's then knee's (2 (K - 6) values, rad).
    """

    def __init__(self, model, duration_s: float, intervals: int, sample_dt_s: float, route_dt_s: float | None = None):
        if intervals < 2:
            raise InputError("optimal.intervals", f"needs at least 2 spline intervals, got {intervals}")
        self.model = model
        self.duration_s = float(duration_s)
        self.intervals = int(intervals)
        self.t = sample_times(self.duration_s, sample_dt_s)
        self.n = len(self.t)
        self.weights = np.full(self.n, sample_dt_s)  # trapezoid rule
        self.weights[[0, -1]] *= 0.5
        self.start, self.goal = model.posture("crouch"), model.posture("stand")
        self._basis_cache: dict[int, np.ndarray] = {}
        basis = self._basis(self.t)
        k = basis.shape[2]
        self.n_ctrl = k
        self.free = np.arange(FIXED_PER_END, k - FIXED_PER_END)
        self.n_free_joint = len(self.free)
        self.nx = 2 * self.n_free_joint
        self.lin, self.off = self._affine_maps(self.t)
        self.jac_pattern = self._jacobian_pattern()
        # sample-to-sample (chord) velocities on the route grid: what standup check limits
        self.t_route = sample_times(self.duration_s, route_dt_s or sample_dt_s, "optimal.route_dt_s")
        lin_r, off_r = self._affine_maps(self.t_route)
        step = np.diff(self.t_route)[:, None]
        self.chord_lin = (lin_r[0, 1:] - lin_r[0, :-1]) / step[:, :, None]  # (M - 1, 3, nx)
        self.chord_off = (off_r[0, 1:] - off_r[0, :-1]) / step
        self.ff = model.ff_model
        self.ff_data = self.ff.createData()
        self._cache_key = None

    # ---------------------------------------------------------------- affine maps x -> q, qd, qdd
    def _basis(self, t):
        return spline_basis(self.duration_s, self.intervals, t)

    def _affine_maps(self, t):
        """(lin (3, N, 3, nx), off (3, N, 3)): q^(d)[k, j] = lin[d, k, j] @ x + off[d, k, j] for d = 0, 1, 2."""
        basis = self._basis(t)
        k, fixed = basis.shape[2], np.setdiff1d(np.arange(basis.shape[2]), self.free)
        fixed_values = {
            j: np.where(fixed < k // 2, self.start[j], self.goal[j]) for j in (0, 1)}
        n = len(t)
        lin = np.zeros((3, n, 3, self.nx))
        off = np.zeros((3, n, 3))
        p0, slope = torso_blend(self.model)
        knee_crouch = self.start[1]
        for d in range(3):
            b_free, b_fixed = basis[d][:, self.free], basis[d][:, fixed]
            for j in (0, 1):
                cols = slice(j * self.n_free_joint, (j + 1) * self.n_free_joint)
                lin[d, :, j, cols] = b_free
                off[d, :, j] = b_fixed @ fixed_values[j]
            # hip = upright_hip(ankle, knee, pitch) with pitch = p0 + slope (knee_crouch - knee): affine in
            # (ankle, knee), and so are its derivatives
            lin[d, :, 2] = -lin[d, :, 0] - (1.0 - slope) * lin[d, :, 1]
            off[d, :, 2] = -off[d, :, 0] - (1.0 - slope) * off[d, :, 1] - (p0 + slope * knee_crouch if d == 0 else 0.0)
        return lin, off

    def _jacobian_pattern(self) -> sparse.csc_matrix:
        """Structural non-zeros of d[tau (3N); fz (N); ty (N)]/dx: sample k depends only on the control
        points whose B-splines cover it."""
        n = self.n
        touches = np.any(self.lin != 0, axis=(0, 2))  # (N, nx)
        ks, cols = np.nonzero(touches)
        rows = np.concatenate([3 * ks, 3 * ks + 1, 3 * ks + 2, 3 * n + ks, 4 * n + ks])
        cols = np.tile(cols, 5)
        pattern = sparse.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(5 * n, self.nx))
        pattern.sum_duplicates()
        pattern.sort_indices()
        return pattern

    def linear_map(self, order: int, joint: int) -> sparse.csc_matrix:
        """Sparse (N, nx) matrix A with q^(order)[:, joint] = A x + off[order, :, joint]."""
        return sparse.csc_matrix(self.lin[order, :, joint])

    def trajectory(self, x, t=None) -> Trajectory:
        """Joint trajectory of decision vector x at the grid's samples (or at times t, s)."""
        x = np.asarray(x, dtype=float)
        if t is None:
            lin, off, t = self.lin, self.off, self.t
        else:
            t = np.asarray(t, dtype=float)
            lin, off = self._affine_maps(t)
        q = lin @ x + off
        return Trajectory(t, q[0], q[1], q[2])

    def initial_guess(self) -> np.ndarray:
        """x that fits the stock minimum-jerk interpolation of ankle and knee (exact for a quintic)."""
        s = minimum_jerk_profile(self.t, self.duration_s)[0]
        target = self.start[None, :2] + s[:, None] * (self.goal - self.start)[None, :2]
        lin0 = self.lin[0]
        a = np.concatenate([lin0[:, 0], lin0[:, 1]])
        b = np.concatenate([target[:, 0] - self.off[0, :, 0], target[:, 1] - self.off[0, :, 1]])
        return np.linalg.lstsq(a, b, rcond=None)[0]

    # --------------------------------------------------------------------------------- dynamics
    def dynamics(self, x, jacobian: bool = False):
        """Joint torques tau (N, 3) in N m and ground wrench (fz, ty) (N, 2) in N and N m at every sample;
        with ``jacobian``, also their derivatives with respect to x: (N, 3, nx) and (N, 2, nx)."""
        x = np.asarray(x, dtype=float)
        cached = self._cache_key
        if cached is not None and cached[0] == x.tobytes() and (cached[1] or not jacobian):
            return self._cache_value if jacobian else self._cache_value[:2]
        traj = self.trajectory(x)
        n = self.n
        out = np.empty((n, 9))
        d_q = np.empty((n, 9, 3)) if jacobian else None
        d_v = np.empty((n, 9, 3)) if jacobian else None
        d_a = np.empty((n, 9, 3)) if jacobian else None
        base = np.array([0, 0, 0, 0, 0, 0, 1.0])
        zeros6 = np.zeros(6)
        for k in range(n):
            qf = np.concatenate([base, traj.q[k]])
            vf = np.concatenate([zeros6, traj.qd[k]])
            af = np.concatenate([zeros6, traj.qdd[k]])
            if jacobian:
                dq, dv, da = pin.computeRNEADerivatives(self.ff, self.ff_data, qf, vf, af)
                out[k] = self.ff_data.tau
                d_q[k], d_v[k], d_a[k] = dq[:, 6:], dv[:, 6:], da[:, 6:]
            else:
                out[k] = pin.rnea(self.ff, self.ff_data, qf, vf, af)
        rows = [6, 7, 8, 2, 4]  # ankle, knee, hip torques; fz, ty of the ground wrench
        tau, wrench = out[:, 6:], out[:, [2, 4]]
        if not jacobian:
            self._cache_key, self._cache_value = (x.tobytes(), False), (tau, wrench)
            return tau, wrench
        full = (np.einsum("nij,njx->nix", d_q[:, rows], self.lin[0])
                + np.einsum("nij,njx->nix", d_v[:, rows], self.lin[1])
                + np.einsum("nij,njx->nix", d_a[:, rows], self.lin[2]))
        value = (tau, wrench, full[:, :3], full[:, 3:])
        self._cache_key, self._cache_value = (x.tobytes(), True), value
        return value

    def lost_energy(self, tau) -> np.ndarray:
        """Eq. 8 per joint, (1/T) integral of tau_j^2 dt (trapezoid rule on the grid)."""
        return self.weights @ (np.asarray(tau) ** 2) / self.duration_s


# ------------------------------------------------------------------------------ constraints
@dataclass(frozen=True)
class Bounds:
    """The feasible set's numbers, all from the URDF and the configuration."""

    lower: np.ndarray  # rad, position limits widened by the tolerance
    upper: np.ndarray
    velocity: np.ndarray  # rad/s
    effort: np.ndarray  # N m
    zmp_lo: float  # m, heel edge + margin
    zmp_hi: float  # m, toe edge - margin
    stall_torque_nm: float = math.inf  # the motors' torque-speed line (standup.model.envelope) at the joint:
    no_load_speed_rad_s: float = math.inf  # |tau| / stall + |qd| / no_load <= usage_max
    usage_max: float = 1.0


def problem_bounds(model, config: dict) -> Bounds:
    """The limits of ``standup check`` (``[checks]``: position range, velocity and effort fractions, ZMP
    margin, and the motors' torque-speed line of ``standup.model.envelope``), tightened by the ``[optimal]``
    headroom so that the optimum passes the check, which judges the cubic spline through the route's
    10 ms samples rather than the solver's quintic (see ``CONSTRAINTS``)."""
    from standup.model.bounds import position_bounds

    c, o, lim = config["checks"], config["optimal"], model.limits
    if not o["headroom"] < 1.0:
        raise InputError("optimal.headroom", f"must be below 1 (a share of each limit), not {o['headroom']}")
    lower, upper = position_bounds(model, config)
    shrink = o["position_headroom_rad"]
    margin = c["zmp_margin_m"] + o["zmp_headroom_m"]
    lo, hi = model.heel_x + margin, model.toe_x - margin
    if lo >= hi:
        raise InputError("checks.zmp_margin_m", f"margin {margin} m leaves no room on a {model.toe_x - model.heel_x} m sole")
    keep = 1.0 - o["headroom"]
    envelope = TorqueSpeedEnvelope.from_config(config)
    return Bounds(lower + shrink, upper - shrink, keep * c["velocity_limit_fraction"] * np.asarray(lim.velocity, float),
                  keep * c["effort_limit_fraction"] * np.asarray(lim.effort, float), lo, hi,
                  envelope.stall_torque_nm, envelope.no_load_speed_rad_s, keep)


def constraint_violation(traj: Trajectory, tau, zmp_x, bounds: Bounds) -> dict[str, float]:
    """Largest violation (>= 0) of each constraint over the samples: position (rad), velocity (rad/s),
    torque (N m), ZMP (m)."""
    pos = np.maximum(bounds.lower - traj.q, traj.q - bounds.upper).max()
    vel = (np.abs(traj.qd) - bounds.velocity).max()
    eff = (np.abs(tau) - bounds.effort).max()
    zmp = np.maximum(bounds.zmp_lo - zmp_x, zmp_x - bounds.zmp_hi).max()
    usage = (np.abs(tau) / bounds.stall_torque_nm + np.abs(traj.qd) / bounds.no_load_speed_rad_s - bounds.usage_max).max()
    return {k: float(max(v, 0.0)) for k, v in (("position_rad", pos), ("velocity_rad_s", vel), ("torque_nm", eff),
                                                ("zmp_m", zmp), ("torque_speed_usage", usage))}


# ------------------------------------------------------------------------------------ solver
@dataclass
class OptimalResult:
    """The solved optimum: the route, its trajectory on the grid, costs and the solver's log."""

    route: Route
    trajectory: Trajectory
    torques: np.ndarray  # (N, 3) N m on the grid
    zmp_x: np.ndarray  # (N,) m
    lost_energy: np.ndarray  # (3,) Eq. 8 per joint
    objective: str
    objective_value: float
    status: str
    success: bool
    iterations: list[dict] = field(default_factory=list)
    violation: dict = field(default_factory=dict)
    x: np.ndarray | None = None
    problem: StandUpProblem | None = None
    bounds: Bounds | None = None
    electrical_power_w: float | None = None  # mean electrical input power (W), DC motor model, on the grid


def _dynamics_function(problem: StandUpProblem, on_eval=None):
    """A casadi Function x -> [tau (3N); fz (N); ty (N)] backed by Pinocchio, with its exact Jacobian."""
    import casadi as ca

    ny = 5 * problem.n
    pattern = problem.jac_pattern
    jac_sparsity = _casadi_sparsity(pattern)
    nz_rows = pattern.indices
    nz_cols = np.repeat(np.arange(pattern.shape[1]), np.diff(pattern.indptr))

    def stack(x, jac):
        res = problem.dynamics(x, jacobian=jac)
        if on_eval is not None:
            on_eval()
        if not jac:
            tau, w = res
            return np.concatenate([tau.ravel(), w[:, 0], w[:, 1]])
        _, _, dtau, dw = res
        dense = np.concatenate([dtau.reshape(-1, problem.nx), dw[:, 0], dw[:, 1]])
        return ca.DM(jac_sparsity, dense[nz_rows, nz_cols])

    class Jacobian(ca.Callback):
        def __init__(self, name, opts):
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self):
            return 2

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(problem.nx if i == 0 else ny, 1)

        def get_sparsity_out(self, i):
            return jac_sparsity

        def eval(self, arg):
            return [stack(np.asarray(arg[0]).ravel(), True)]

    class Dynamics(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.jac = None
            self.construct("pinocchio_dynamics", {"enable_fd": False})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(problem.nx, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(ny, 1)

        def eval(self, arg):
            return [stack(np.asarray(arg[0]).ravel(), False)]

        def has_jac_sparsity(self, oind, iind):
            return True

        def get_jac_sparsity(self, oind, iind, symmetric):
            return jac_sparsity

        def has_jacobian(self):
            return True

        def get_jacobian(self, name, inames, onames, opts):
            self.jac = Jacobian(name, opts)
            return self.jac

    return Dynamics()


def _casadi_sparsity(pattern):
    """casadi Sparsity of a scipy CSC matrix's structure."""
    import casadi as ca

    pattern = sparse.csc_matrix(pattern)
    pattern.sort_indices()
    return ca.Sparsity(pattern.shape[0], pattern.shape[1], pattern.indptr.tolist(), pattern.indices.tolist())


def _to_casadi(matrix):
    """A scipy sparse matrix as a casadi DM with the same structure."""
    import casadi as ca

    m = sparse.csc_matrix(matrix)
    m.eliminate_zeros()
    m.sort_indices()
    return ca.DM(_casadi_sparsity(m), m.data)


def _gauss_newton_hessian(problem: StandUpProblem, curvature=None):
    """A casadi Function x -> sum_k w_k J_k^T diag(c_k) J_k / T (nx, nx), J_k = d tau_k / dx and c_k the
    second derivative of the cost integrand in the torques (``curvature(tau)`` (N, 3); Eq. 8: 2): the
    (generalized) Gauss-Newton Hessian, which leaves out only the torques' own curvature."""
    import casadi as ca

    n = problem.n
    tau_pattern = problem.jac_pattern[: 3 * n].tocsr()
    structure = sparse.csc_matrix((tau_pattern.T @ tau_pattern) != 0, dtype=float)
    structure.sort_indices()
    hess_sparsity = _casadi_sparsity(structure)
    nz_rows = structure.indices
    nz_cols = np.repeat(np.arange(structure.shape[1]), np.diff(structure.indptr))
    rows_nz, cols_nz = tau_pattern.nonzero()

    class Hessian(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("gauss_newton_hessian", {"enable_fd": False})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(problem.nx, 1)

        def get_sparsity_out(self, i):
            return hess_sparsity

        def eval(self, arg):
            tau, _, dtau, _ = problem.dynamics(np.asarray(arg[0]).ravel(), jacobian=True)
            w = problem.weights / problem.duration_s
            c = np.full_like(tau, 2.0) if curvature is None else curvature(tau)
            flat = (dtau * np.sqrt(w[:, None] * c)[:, :, None]).reshape(-1, problem.nx)
            jac = sparse.csr_matrix((flat[rows_nz, cols_nz], (rows_nz, cols_nz)), shape=flat.shape)
            hess = sparse.csc_matrix(jac.T @ jac)
            return [ca.DM(hess_sparsity, np.asarray(hess[nz_rows, nz_cols]).ravel())]

    return Hessian()


def solve(problem: StandUpProblem, bounds: Bounds, section: dict, objective: str = "lost-energy",
          electrical=None, log_path: str | Path | None = None, progress: bool = False, x0=None) -> OptimalResult:
    """Minimise Eq. 8 (or electrical energy) subject to the limits and the ZMP, with IPOPT (casadi ``nlpsol``).

    ``electrical``: an ``ElectricalObjective``, needed for ``objective="electrical"``.
    """
    import casadi as ca
    from tqdm import tqdm

    bar = tqdm(desc="optimal: model evaluations", unit="eval", disable=not progress, leave=False, mininterval=1.0)
    dyn = _dynamics_function(problem, on_eval=lambda: bar.update(1))
    n, nx = problem.n, problem.nx
    x = ca.MX.sym("x", nx)
    y = dyn(x)
    tau = ca.reshape(y[: 3 * n], 3, n).T  # (N, 3)
    fz, ty = y[3 * n: 4 * n], y[4 * n:]
    mats = [[_to_casadi(problem.linear_map(d, j)) for j in range(3)] for d in range(3)]
    q = [mats[0][j] @ x + problem.off[0, :, j] for j in range(3)]
    qd = [mats[1][j] @ x + problem.off[1, :, j] for j in range(3)]
    w = ca.DM(problem.weights / problem.duration_s)
    if objective == "lost-energy":
        cost = ca.dot(w, ca.sum2(tau**2))
    elif objective == "electrical":
        if electrical is None:
            raise InputError("--objective", "electrical needs the DC motor model (standup.model.electrical)")
        torque_part, speed_part = electrical.power(tau, ca.horzcat(*qd))
        cost = ca.dot(w, torque_part) + ca.dot(w, speed_part)
    else:
        raise InputError("--objective", f"unknown objective '{objective}'")
    inf = np.inf
    chord = [_to_casadi(sparse.csc_matrix(problem.chord_lin[:, j])) @ x + problem.chord_off[:, j] for j in range(3)]
    m = len(problem.chord_off)
    # the torque-speed diamond |tau| / S + |qd| / W <= u as its four faces: |tau / S + qd / W| <= u and
    # |tau / S - qd / W| <= u (exact, and linear in (tau, qd), so smooth for IPOPT)
    diamond = [tau[:, j] / bounds.stall_torque_nm + sign * qd[j] / bounds.no_load_speed_rad_s
               for j in range(3) for sign in (1.0, -1.0)]
    g = [*q, *qd, *chord, tau[:, 0], tau[:, 1], tau[:, 2],
         -ty - bounds.zmp_lo * fz,  # ZMP = -ty / fz >= heel edge + margin (fz > 0)
         ty + bounds.zmp_hi * fz, *diamond]  # ZMP <= toe edge - margin
    lbg = [np.full(n, bounds.lower[j]) for j in range(3)] + [np.full(n, -bounds.velocity[j]) for j in range(3)] \
        + [np.full(m, -bounds.velocity[j]) for j in range(3)] \
        + [np.full(n, -bounds.effort[j]) for j in range(3)] + [np.zeros(n), np.zeros(n)] \
        + [np.full(n, -bounds.usage_max) for _ in diamond]
    ubg = [np.full(n, bounds.upper[j]) for j in range(3)] + [np.full(n, bounds.velocity[j]) for j in range(3)] \
        + [np.full(m, bounds.velocity[j]) for j in range(3)] \
        + [np.full(n, bounds.effort[j]) for j in range(3)] + [np.full(n, inf), np.full(n, inf)] \
        + [np.full(n, bounds.usage_max) for _ in diamond]
    hessian = None
    opts = {
        "ipopt.tol": section["tolerance"],
        "ipopt.constr_viol_tol": section["constraint_tolerance"],
        "ipopt.max_iter": section["max_iterations"],
        "ipopt.mu_strategy": "adaptive",
        "ipopt.bound_relax_factor": 0.0,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
    }
    if log_path is not None:
        opts["ipopt.output_file"] = str(log_path)
        opts["ipopt.file_print_level"] = 5
    if objective == "lost-energy":
        # Eq. 8 is a sum of squares of the torques: give IPOPT its Gauss-Newton Hessian
        hessian = _gauss_newton_hessian(problem)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", sum(len(b) for b in lbg))
        opts["hess_lag"] = ca.Function("nlp_hess_l", [x, ca.MX.sym("p", 0), lam_f, lam_g],
                                       [ca.triu(lam_f * hessian(x))],
                                       ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    else:
        # generalized Gauss-Newton for the torque term, casadi's exact Hessian for the speed term
        hessian = _gauss_newton_hessian(problem, electrical.curvature)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", sum(len(b) for b in lbg))
        speed_hessian = ca.hessian(ca.dot(w, speed_part), x)[0]
        opts["hess_lag"] = ca.Function("nlp_hess_l", [x, ca.MX.sym("p", 0), lam_f, lam_g],
                                       [ca.triu(lam_f * (hessian(x) + speed_hessian))],
                                       ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    if objective == "electrical":  # L-BFGS on a nearly non-smooth cost: stop at IPOPT's acceptable level
        opts["ipopt.acceptable_tol"] = section["acceptable_tolerance"]
        opts["ipopt.acceptable_obj_change_tol"] = section["acceptable_cost_change"]
        opts["ipopt.acceptable_iter"] = 5
    if x0 is not None:  # a warm start: keep the barrier small so the first steps stay near it
        opts["ipopt.mu_init"] = section["warm_start_mu"]
        opts["ipopt.mu_strategy"] = "monotone"
        opts["ipopt.warm_start_init_point"] = "yes"
    solver = ca.nlpsol("standup_optimal", "ipopt", {"x": x, "f": cost, "g": ca.vertcat(*g)}, opts)
    x0 = problem.initial_guess() if x0 is None else np.asarray(x0, dtype=float)
    try:
        sol = solver(x0=x0, lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
    finally:
        bar.close()
    stats = solver.stats()
    x_opt = np.asarray(sol["x"]).ravel()
    it = stats.get("iterations", {})
    iterations = [{"iteration": i, "cost": float(c), "constraint_violation": float(p), "dual_infeasibility": float(d)}
                  for i, (c, p, d) in enumerate(zip(it.get("obj", []), it.get("inf_pr", []), it.get("inf_du", [])))]
    traj = problem.trajectory(x_opt)
    tau_opt, wrench = problem.dynamics(x_opt)
    zmp_x = -wrench[:, 1] / wrench[:, 0]
    return OptimalResult(
        route=Route(traj.t, traj.q), trajectory=traj, torques=tau_opt, zmp_x=zmp_x,
        lost_energy=problem.lost_energy(tau_opt), objective=objective, objective_value=float(sol["f"]),
        status=str(stats.get("return_status")), success=bool(stats.get("success")), iterations=iterations,
        violation=constraint_violation(traj, tau_opt, zmp_x, bounds), x=x_opt, problem=problem, bounds=bounds)


# ------------------------------------------------------------------------------------ public
@dataclass
class ElectricalObjective:
    """Mean electrical input power V * sum_j I_j with the DC motor model of ``standup.model.electrical``
    (``[electrical]``): I_j = |tau_j| c + motors i0 min(1, |w_j| / still_speed). |tau| is smoothed as
    sqrt(tau^2 + e^2) and min(1, s) with a rounded corner (``[optimal] smoothing_*``), so that IPOPT
    sees a smooth problem."""

    voltage_v: float
    amps_per_nm: float  # c, A per N m of joint torque (both motors)
    no_load_a: float  # motors * i0, A while the joint moves
    still_speed_rad_s: float
    eps_torque_nm: float
    eps_speed_rad_s: float

    @classmethod
    def from_config(cls, config: dict) -> "ElectricalObjective":
        from standup.model.electrical import DCMotorModel

        motor = DCMotorModel.from_config(config)
        o = config["optimal"]
        return cls(config["electrical"]["voltage_v"], motor.amps_per_joint_nm(),
                   motor.motors_per_joint * motor.no_load_current_a, motor.still_speed_rad_s,
                   o["smoothing_torque_nm"], o["smoothing_speed_rad_s"])

    def power(self, tau, qd):
        """casadi (torque part, speed part) of the power (N,) in W for tau, qd (N, 3)."""
        import casadi as ca

        torque_part = self.voltage_v * self.amps_per_nm * ca.sum2(ca.sqrt(tau**2 + self.eps_torque_nm**2))
        s = ca.sqrt(qd**2 + self.eps_speed_rad_s**2) / self.still_speed_rad_s
        corner = self.eps_speed_rad_s / self.still_speed_rad_s
        moving = 0.5 * (1 + s - ca.sqrt((1 - s) ** 2 + corner**2))  # smooth min(1, s)
        return torque_part, self.voltage_v * self.no_load_a * ca.sum2(moving)

    def curvature(self, tau) -> np.ndarray:
        """d^2 (torque part) / d tau_j^2 (N, 3), W / (N m)^2."""
        e2 = self.eps_torque_nm**2
        return self.voltage_v * self.amps_per_nm * e2 / (np.asarray(tau) ** 2 + e2) ** 1.5


def electrical_power_of(config: dict, tau, qd) -> np.ndarray:
    """Electrical power (W) per sample of joint torques and speeds (N, 3), unsmoothed DC motor model."""
    from standup.model.electrical import DCMotorModel

    motor = DCMotorModel.from_config(config)
    return config["electrical"]["voltage_v"] * motor.joint_current(tau, qd).sum(axis=1)


def optimal_route(model, config: dict, duration_s: float | None = None, objective: str | None = None,
                  log_path: str | Path | None = None, progress: bool = False) -> OptimalResult:
    """Solve the optimal Crouch-to-Stand motion of ``duration_s`` (default ``[optimal] duration_s``) on
    ``model`` with the ``[optimal]`` settings of ``config``; the route is sampled every ``route_dt_s``.
    ``objective`` "lost-energy" (Eq. 8) or "electrical" (mean electrical power through the DC motor
    model, started from the lost-energy optimum)."""
    section = config["optimal"]
    duration_s = float(section["duration_s"] if duration_s is None else duration_s)
    objective = section["objective"] if objective is None else objective
    if objective not in ("lost-energy", "electrical"):
        raise InputError("--objective", f"unknown objective '{objective}'")
    if config.get("sim", {}).get("torso_pitch", "blend") != "blend":
        raise InputError("sim.torso_pitch", "the optimum needs the 'blend' torso rule: NAO's Crouch and Stand are not "
                                            "upright, so a torso held at pitch 0 cannot start and end at rest in them")
    intervals = max(2, int(round(duration_s / section["knot_spacing_s"])))
    problem = StandUpProblem(model, duration_s, intervals, section["sample_dt_s"], section["route_dt_s"])
    bounds = problem_bounds(model, config)
    x0 = None
    if objective == "electrical":
        first = solve(problem, bounds, section, "lost-energy", progress=progress)
        x0 = first.x
    electrical = ElectricalObjective.from_config(config) if objective == "electrical" else None
    result = solve(problem, bounds, section, objective, electrical=electrical, log_path=log_path, progress=progress, x0=x0)
    result.route = Route(problem.t_route, problem.trajectory(result.x, problem.t_route).q)
    result.electrical_power_w = float(problem.weights @ electrical_power_of(config, result.torques, result.trajectory.qd)
                                      / problem.duration_s)
    return result


def stock_trajectory(model, t, duration_s: float) -> Trajectory:
    """The stock minimum-jerk routine (``standup.evaluate.routines.stock_routine``) with its exact derivatives."""
    start, goal = model.posture("crouch"), model.posture("stand")
    s, ds, dds = minimum_jerk_profile(t, duration_s)
    d = goal - start
    return Trajectory(np.asarray(t, float), start + s[:, None] * d, ds[:, None] * d, dds[:, None] * d)


#: Every constraint of the transcription and where its numbers come from (written into summary.json).
CONSTRAINTS = (
    ("ends", "Crouch at rest at t = 0, Stand at rest at t = T (value, velocity and acceleration fixed)",
     "the model's postures (urdf/*.postures.toml)"),
    ("hip", "the learner's torso rule (blend)", "standup/sim/step.py hip_command, [sim] torso_pitch"),
    ("position", "every joint inside the range of standup check, less [optimal] position_headroom_rad",
     "URDF limits, [checks] joint_limit_margin_rad / posture_tolerance_rad / limit_tolerance_rad"),
    ("velocity", "|qd| and the sample-to-sample speed within (1 - [optimal] headroom) x the check's limit",
     "URDF velocity limit x [checks] velocity_limit_fraction"),
    ("effort", "|RNEA torque| within (1 - [optimal] headroom) x the check's limit",
     "URDF effort limit x [checks] effort_limit_fraction"),
    ("zmp", "ZMP inside the sole by the check's margin plus [optimal] zmp_headroom_m",
     "URDF sole (heel and toe edges), [checks] zmp_margin_m"),
    ("torque_speed", "|tau| / stall + |qd| / no-load <= 1 - [optimal] headroom at every sample, as the "
                     "four faces |tau / S +- qd / W| <= 1 of the diamond",
     "the motors' line, standup/model/envelope.py from [electrical] (stall torque, no-load speed, gear ratio, gear "
     "efficiency, motors per joint)"),
)


def route_usage(route: Route, model, config: dict, efficiency: float | None = None) -> np.ndarray:
    """(N, 3) torque-speed usage of a route as sent (its samples' exact derivatives, RNEA torques)."""
    from standup.evaluate.differentiate import spline_derivatives

    q, qd, qdd = spline_derivatives(route.t, route.q)
    tau = np.array([model.rnea(a, b, c) for a, b, c in zip(q, qd, qdd)])
    return TorqueSpeedEnvelope.from_config(config, efficiency).usage(tau, qd)


def summarize(result: OptimalResult, model, stock_tau, config: dict | None = None, **extra) -> dict:
    """Plain-data summary of an optimum (SI units), with the stock routine's lost energy on the same grid;
    with ``config``, also the route's torque-speed usage (as sent, at the configured efficiency and at 1)."""
    joints = ("ankle", "knee", "hip")
    problem, traj = result.problem, result.trajectory

    def per_joint(values):
        d = {j: float(v) for j, v in zip(joints, values)}
        d["total"] = float(np.sum(values))
        return d

    if config is not None:
        def peak(usage):
            d = {j: float(v) for j, v in zip(joints, usage.max(axis=0))}
            d["total"] = float(usage.max())  # the worst joint (a usage does not add up)
            return d

        extra["torque_speed"] = {
            "stall_torque_nm": result.bounds.stall_torque_nm, "no_load_speed_rad_s": result.bounds.no_load_speed_rad_s,
            "usage_max": result.bounds.usage_max,
            "peak_usage": peak(route_usage(result.route, model, config)),
            "peak_usage_efficiency_1": peak(route_usage(result.route, model, config, 1.0)),
            "definition": "usage = |tau| / stall + |qd| / no-load of the route as sent (not-a-knot cubic through its "
                          "samples, RNEA torque); total = the worst joint"}
        extra["constraints"] = [{"name": n, "constraint": c, "source": src} for n, c, src in CONSTRAINTS]

    stock = problem.lost_energy(stock_tau)
    margin = model.zmp_margin(result.zmp_x)
    return {
        "objective": result.objective,
        "objective_value": result.objective_value,
        "duration_s": problem.duration_s,
        "solver": "IPOPT through casadi nlpsol; torques and ground wrench from Pinocchio RNEA with analytical "
                  "derivatives (computeRNEADerivatives); Gauss-Newton Hessian (generalized for electrical)",
        "status": result.status,
        "success": result.success,
        "iterations": max(len(result.iterations) - 1, 0),
        "final_cost": result.iterations[-1]["cost"] if result.iterations else None,
        "final_constraint_violation": result.iterations[-1]["constraint_violation"] if result.iterations else None,
        "grid": {"intervals": problem.intervals, "knot_spacing_s": problem.duration_s / problem.intervals,
                 "spline_degree": SPLINE_DEGREE, "sample_dt_s": float(problem.t[1] - problem.t[0]),
                 "samples": problem.n, "decision_variables": problem.nx, "route_samples": len(result.route)},
        "torso_rule": "the learner's blend: hip = upright_hip(ankle, knee, pitch), pitch linear in the knee's "
                      "progress from Crouch's torso pitch to Stand's",
        "lost_energy": per_joint(result.lost_energy),
        "stock_lost_energy": per_joint(stock),
        "saving_vs_stock_pct": float(100.0 * (1.0 - result.lost_energy.sum() / stock.sum())),
        "electrical_power_w": result.electrical_power_w,
        "peak_abs_torque_nm": per_joint(np.abs(result.torques).max(axis=0)),
        "peak_abs_velocity_rad_s": per_joint(np.abs(traj.qd).max(axis=0)),
        "min_zmp_margin_m": float(margin.min()),
        "constraint_violation": result.violation,
        **extra,
    }

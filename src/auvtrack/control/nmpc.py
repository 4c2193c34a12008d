"""Nonlinear model predictive control (controller ``nmpc``, issue #14 item 3; docs/nmpc.md).

Multiple shooting on the controller's own model, solved by real-time iteration (Diehl, Bock,
Schloeder et al., J. Process Control 12(4), 2002): per control step one Gauss-Newton QP,
linearised at the shifted previous solution, condensed onto the inputs (Bock & Plitt 1984) and
solved by a dense dual active-set QP solver (DAQP, Arnstroem, Bemporad & Axehill, IEEE TAC 67(8),
2022, through CasADi's ``conic``).  The prediction model is the full npsauv.m model (default) or
model (6) with servos (:mod:`.nmpc_model`), with the controller's own coefficients.

Optimal control problem at time t_k, nodes j = 0..N at t_k + o_j h (h = control period, intervals
T_j = (o_{j+1} - o_j) h: ``fine_steps`` of h, then ``coarse_steps`` of ``coarse_step_periods`` h)::

    min  sum_j T_j / h |W_eta (eta_{j+1} - eta_ref)|^2 + sum_j T_j / h |W_rate (u_j - u_{j-1}) / T_j|^2
    s.t. x_0 = x(t_k),  x_{j+1} = F_j(x_j, u_j, d)          (RK4 over T_j, multiple shooting)
         n_min <= n_cmd <= n_max, |delta_r cmd|, |delta_s cmd| <= delta_max (bow planes: -delta_s)
         |delta_cmd,j - delta_cmd,j-1| <= rate T_j          (u_{-1}: the command applied last step)

eta = (x, y, z, phi, theta, psi); W = diag(1 / tolerance) (Bryson's rule, ``control/data/nmpc.toml``).
``d`` is the acceleration disturbance estimate of :meth:`NmpcController.update_disturbance`
(offset-free MPC); with ``[estimator] current_time_constant_s`` > 0 it also carries an estimated
constant NED current V_c (3,) that the prediction model uses like the plant (water-relative velocity;
:func:`auvtrack.control.nmpc_current.current_transfer`).  CasADi is imported lazily (extra ``nmpc``).
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import ConfigError, ControlError
from ..models.npsauv_params import npsauv_params
from ..models.paper import paper_params
from ..vehicles import Environment, Vehicle
from .nmpc_current import current_transfer
from .nmpc_model import (
    N_C,
    N_D,
    N_U,
    N_X,
    ActuatorModel,
    augmented_rhs_symbolic,
    current_estimate,
    npsauv_rhs_symbolic,
    shaft_rad_s,
    with_current,
)
from .nmpc_qp import BufferedMap, qp_options, runs
from .nmpc_settings import NmpcSettings, load_nmpc_settings

__all__ = [
    "NmpcController",
    "NmpcMemory",
    "NmpcSettings",
    "PredictionModel",
    "FULL_PREDICTION_MODELS",
    "full_prediction_model",
    "import_casadi",
    "load_nmpc_settings",
    "paper_prediction_model",
]


def import_casadi() -> Any:
    """CasADi, or a ConfigError saying how to install it (``pip install 'auvtrack[nmpc]'``)."""
    try:
        import casadi
    except ImportError as exc:
        raise ConfigError("controller 'nmpc' needs CasADi (>= 3.6): pip install 'auvtrack[nmpc]'") from exc
    return casadi


@dataclass(frozen=True, slots=True)
class PredictionModel:
    """What the NMPC predicts with: ``rhs(ca, x, u, d)`` with u = [n_rel, delta_r, delta_s] and d the
    acceleration disturbance (6,) (and the current estimate, :func:`~.nmpc_model.with_current`), and the
    maps from the full plant's 17 states."""

    name: str
    n_x: int
    params: dict[str, float]
    n_max_rpm: float
    advance_coefficient: float
    actuators: ActuatorModel | None

    def rhs(self, ca: Any, x: Any, u: Any, d: Any) -> Any:
        if self.name == "paper":
            assert self.actuators is not None
            return augmented_rhs_symbolic(ca, x, u, d, self.params, self.actuators)
        ui = ca.vertcat(u[1], u[2], -u[2], -u[2], u[0] * self.n_max_rpm)
        f = npsauv_rhs_symbolic(ca, x, ui, with_current(self.params, current_estimate(d)))
        return ca.vertcat(f[:N_D] + d[:N_D], f[N_D:])

    def measured_state(self, x17: np.ndarray) -> np.ndarray:
        """Model state from the plant's 17 states (servo and shaft feedback included)."""
        if self.name == "paper":
            return np.concatenate([x17[:12], [x17[12], x17[13], x17[16] / self.n_max_rpm]])
        return x17.copy()

    def inputs_from_state(self, x: np.ndarray) -> np.ndarray:
        """[n_rel, delta_r, delta_s] held by the servos in model state ``x`` (the command at rest)."""
        n_rel = x[14] if self.name == "paper" else x[16] / self.n_max_rpm
        return np.array([n_rel, x[12], x[13]])

    def cold_start_shaft(self, refs: np.ndarray) -> np.ndarray:
        """n_rel at the nodes' reference surge speeds ``refs[:, 0]``: the propeller balance n = u / k."""
        out: np.ndarray = refs[:, 0] / self.advance_coefficient / shaft_rad_s(self.n_max_rpm)
        return out


def full_prediction_model(vehicle: Vehicle, environment: Environment, variant: str = "mss") -> PredictionModel:
    """The full NPS AUV II (npsauv.m, 17 states) with ``vehicle``'s (e.g. perturbed) coefficients."""
    P = npsauv_params(vehicle, environment, variant=variant)._asdict()
    prop = vehicle.propulsion
    assert prop is not None  # npsauv_params checked it
    return PredictionModel("full", 17, P, float(prop.max_speed_rpm), float(prop.advance_coefficient), None)


FULL_PREDICTION_MODELS: dict[str, Any] = {"npsauv": full_prediction_model}
"""Model family -> ``builder(vehicle, environment, plant_variant)`` of its full-plant prediction model
(``prediction_model="full"`` picks it by ``vehicle.family``; other families pass a model object, e.g.
``control.nmpc_remus``)."""


def paper_prediction_model(
    vehicle: Vehicle, environment: Environment, actuator_vehicle: Vehicle | None
) -> PredictionModel:
    """Model (6) with first-order servos and the npsauv.m propeller (:mod:`.nmpc_model`, 15 states);
    servo and propeller data from ``actuator_vehicle`` (``nps-auv-ii-mss``)."""
    if (
        actuator_vehicle is None
        or actuator_vehicle.propulsion is None
        or actuator_vehicle.actuators.fin_time_constant_s <= 0.0
    ):
        raise ConfigError(
            "nmpc with model (6) needs an actuator_vehicle with [propulsion] and a fin time constant "
            "> 0 for the servo model; use load_vehicle('nps-auv-ii-mss')"
        )
    prop = actuator_vehicle.propulsion
    P = paper_params(vehicle, environment)._asdict()
    r2 = 0.5 * environment.density_kg_m3 * vehicle.rigid_body.length_m**2
    act = ActuatorModel(
        fin_time_constant_s=actuator_vehicle.actuators.fin_time_constant_s,
        shaft_time_constant_s=float(prop.time_constant_s),
        shaft_max_rad_s=shaft_rad_s(float(prop.max_speed_rpm)),
        thrust_per_rad2_s2=r2 * (-vehicle.hydro["Xuu"]) * prop.advance_coefficient**2,
    )
    return PredictionModel("paper", N_X, P, float(prop.max_speed_rpm), float(prop.advance_coefficient), act)


@dataclass(frozen=True, slots=True)
class NmpcMemory:
    """What the NMPC carries from one step to the next: the shifted solution, the last command, ``d``."""

    X: np.ndarray  # (N+1, n_x) shooting nodes (warm start, already shifted)
    U: np.ndarray  # (N, N_U) inputs (warm start, already shifted)
    u_prev: np.ndarray  # (N_U,) command applied during the last period
    x_prev: np.ndarray  # (n_x,) measured state at the last step (NaN at the start)
    d: np.ndarray  # (n_d,) acceleration disturbance estimate (N_D), then the NED current estimate (N_C) if modelled
    steps: int = 0


class NmpcController:
    """Real-time-iteration NMPC; see the module docstring.

    The horizon has ``fine_steps`` intervals of one control period h, then ``coarse_steps``
    intervals of ``coarse_step_periods`` h (move blocking: one input per interval).  Node j sits
    at t_k + :attr:`node_offsets`\\ [j] h.  Costs are integrals over time (each node weighted by
    its interval length), so the weights do not depend on the grid.

    Parameters
    ----------
    vehicle, environment
        The controller's own model data: the (perturbed) MSS vehicle for ``prediction_model="full"``,
        the (perturbed) paper vehicle and rho = 1000 for ``"paper"``.
    prediction_model : {"full", "paper"}
        npsauv.m (17 states) or model (6) with servos and the npsauv.m propeller (15 states).
        Or a model object with the interface of :class:`PredictionModel` (``rhs``, ``measured_state``,
        ``inputs_from_state``, ``cold_start_shaft``, ``n_x``, ``n_max_rpm``, ``name``), e.g. the REMUS 100
        design model of :mod:`auvtrack.control.nmpc_remus`.
    actuator_vehicle
        ``"paper"`` only: vehicle with ``[actuators]`` (fin time constant) and ``[propulsion]``
        (advance coefficient, shaft limit and time constant), ``nps-auv-ii-mss``.
    plant_variant
        ``"full"`` only: npsauv.m sign variant of the prediction model (``models.npsauv.VARIANTS``).
    settings
        Default :func:`load_nmpc_settings`.
    jit
        Compile the model Jacobian to C with CasADi's JIT (needs gcc; a few seconds at construction);
        otherwise CasADi's virtual machine evaluates it (about 3 times slower per step).
    """

    name = "nmpc"
    loop_kind = "sampled"
    """Closed-loop kind of ``simulation.plants``: sampled every ``h`` seconds (``start()``/``control()``)."""

    def __init__(
        self,
        vehicle: Vehicle,
        environment: Environment,
        *,
        prediction_model: str | Any = "full",
        actuator_vehicle: Vehicle | None = None,
        plant_variant: str = "mss",
        settings: NmpcSettings | None = None,
        jit: bool = False,
    ) -> None:
        ca = import_casadi()
        self.settings = s = settings or load_nmpc_settings()
        self.model: Any
        if not isinstance(prediction_model, str):  # a model object (e.g. control.nmpc_remus)
            self.model = prediction_model
        elif prediction_model == "full":
            family = getattr(vehicle, "family", None)
            if family not in FULL_PREDICTION_MODELS:
                raise ConfigError(
                    f"nmpc prediction_model 'full' exists for the families {', '.join(FULL_PREDICTION_MODELS)}, "
                    f"not {family!r}; pass a prediction model object (e.g. control.nmpc_remus) or 'paper'"
                )
            self.model = FULL_PREDICTION_MODELS[family](vehicle, environment, plant_variant)
        elif prediction_model == "paper":
            self.model = paper_prediction_model(vehicle, environment, actuator_vehicle)
        else:
            raise ConfigError(
                f"nmpc prediction_model must be 'full' (npsauv.m) or 'paper' (model (6)), got {prediction_model!r}"
            )
        self.n_x = self.model.n_x
        self.n_max_rpm = self.model.n_max_rpm
        self.h = h = s.control_period_s
        periods = np.array([1] * s.fine_steps + [s.coarse_step_periods] * s.coarse_steps)
        self.N = len(periods)
        self.node_offsets = np.concatenate([[0], np.cumsum(periods)]).astype(np.int64)
        self.interval_s = periods * h
        fin = math.radians(s.fin_limit_deg)
        self.lbu = np.array([s.shaft_min_fraction, -fin, -fin])
        self.ubu = np.array([1.0, fin, fin])
        fin_rate = math.radians(s.fin_rate_limit_deg_s)
        self.rate = np.array([np.inf, fin_rate * h, fin_rate * h])  # per control period
        w_eta = np.array([1.0 / s.position_tolerance_m] * 3 + [1.0 / math.radians(s.attitude_tolerance_deg)] * 3)
        w_rate = np.array(
            [self.n_max_rpm / s.shaft_rate_tolerance_rpm_s] + [1.0 / math.radians(s.fin_rate_tolerance_deg_s)] * 2
        )
        # integral cost: sum_j T_j |W e_j|^2 and sum_j T_j |W_rate du_j / T_j|^2, normalised by h
        self._w_nodes = w_eta[None, :] * np.sqrt(self.interval_s / h)[:, None]  # (N, 6)
        self._w_moves = w_rate[None, :] / np.sqrt(self.interval_s * h)[:, None]
        self.gain_d = min(1.0, h / s.disturbance_time_constant_s)
        tau_c = s.current_time_constant_s
        self.gain_c = min(1.0, h / tau_c) if tau_c > 0.0 else 0.0
        self.n_d = N_D + N_C if tau_c > 0.0 else N_D
        """Disturbance entries: the acceleration (6), then the NED current (3) when a current is modelled."""
        self._build(ca, jit)

    # -- CasADi functions ---------------------------------------------------------------------
    def _rk4(self, ca: Any, x: Any, u: Any, d: Any, T: float) -> Any:
        m = max(1, math.ceil(T / self.settings.max_rk4_step_s - 1e-9))
        dt = T / m
        for _ in range(m):
            k1 = self.rhs(x, u, d)
            k2 = self.rhs(x + 0.5 * dt * k1, u, d)
            k3 = self.rhs(x + 0.5 * dt * k2, u, d)
            k4 = self.rhs(x + dt * k3, u, d)
            x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x

    def _build(self, ca: Any, jit: bool) -> None:
        opts: dict[str, Any] = {}
        if jit:
            opts = {
                "jit": True,
                "compiler": "shell",
                "jit_cleanup": True,
                "jit_temp_suffix": True,
                "jit_options": {"flags": ["-O1"], "verbose": False, "directory": tempfile.gettempdir()},
            }
        x, u, d = ca.SX.sym("x", self.n_x), ca.SX.sym("u", N_U), ca.SX.sym("d", self.n_d)
        f = self.model.rhs(ca, x, u, d)
        self.rhs = ca.Function("rhs", [x, u, d], [f])
        if self.n_d > N_D:  # d(body accelerations)/d(current estimate), (N_D, N_C)
            self._dfdc = ca.Function("dfdc", [x, u, d], [ca.densify(ca.jacobian(f[:N_D], d[N_D:]))])
        try:
            f_jac = ca.Function(
                "f_jac", [x, u, d], [f, ca.densify(ca.jacobian(f, x)), ca.densify(ca.jacobian(f, u))], opts
            )
        except RuntimeError as exc:  # CasADi's JIT could not run the C compiler
            raise ConfigError(
                f"nmpc: compiling the model Jacobian failed ({str(exc).splitlines()[-1][:120]}); "
                "install a C compiler (gcc) or pass jit=False"
            ) from exc
        # (f, df/dx, df/du over the intervals of one length, length, count)
        self._lin = [(BufferedMap(f_jac.map(cnt), cnt, self.n_x), T, cnt) for T, cnt in runs(self.interval_s)]
        self._F = {
            T: ca.Function("F", [x, u, d], [self._rk4(ca, x, u, d, T)])
            for T in sorted(set(self.interval_s.tolist()) | {self.h})
        }
        self.F = self._F[self.h]
        n = N_U * self.N
        self._fin_rows = np.array([N_U * j + i for j in range(self.N) for i in (1, 2)])
        self._D = np.eye(n) - np.eye(n, k=-N_U)  # (D z)_j = u_j - u_{j-1} (u_{-1} added separately)
        self._Dfin = self._D[self._fin_rows]
        self._rate_fin = (np.tile(self.rate, self.N) * np.repeat(self.interval_s / self.h, N_U))[self._fin_rows]
        self._qp = ca.conic(
            "nmpc_qp",
            self.settings.qp_solver,
            {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity.dense(len(self._fin_rows), n)},
            qp_options(self.settings.qp_solver),
        )

    def predict(self, x: np.ndarray, u: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Prediction model over one control period: RK4 of the augmented model (n_x,)."""
        out: np.ndarray = self.F(x, u, d).full().ravel()
        return out

    # -- one step -----------------------------------------------------------------------------
    def initial_memory(self, x_meas: np.ndarray, refs: np.ndarray, ff_fins: np.ndarray) -> NmpcMemory:
        """Cold start: inputs from the reference (shaft at the propeller balance n = u_ref / k, fins
        at the feedforward ``ff_fins (N+1, 2)``), nodes by forward simulation of the model."""
        N = self.N
        U = np.empty((N, N_U))
        U[:, 0] = self.model.cold_start_shaft(refs[:N])
        U[:, 1:] = ff_fins[:N]
        U = np.clip(U, self.lbu, self.ubu)
        X = np.empty((N + 1, self.n_x))
        X[0] = x_meas
        d = np.zeros(self.n_d)
        for j in range(N):
            X[j + 1] = self._F[float(self.interval_s[j])](X[j], U[j], d).full().ravel()
        u_prev = self.model.inputs_from_state(x_meas)
        return NmpcMemory(X=X, U=U, u_prev=u_prev, x_prev=np.full(self.n_x, np.nan), d=d)

    def update_disturbance(self, x_meas: np.ndarray, memory: NmpcMemory) -> np.ndarray:
        """d_k = d_{k-1} + (h / tau_d) e / h with e the velocity part of x(t_k) - F(x(t_{k-1}), u_{k-1}, d_{k-1});
        with a current model, then the current-shaped part of d moves into the current estimate
        (:func:`~auvtrack.control.nmpc_current.current_transfer`, time constant tau_c)."""
        if not np.all(np.isfinite(memory.x_prev)):
            return memory.d
        pred = self.predict(memory.x_prev, memory.u_prev, memory.d)
        d: np.ndarray = memory.d.copy()
        d[:N_D] += self.gain_d * (x_meas[:N_D] - pred[:N_D]) / self.h
        if self.n_d > N_D:
            S = self._dfdc(x_meas, memory.u_prev, d).full()
            d[:N_D], d[N_D:] = current_transfer(S, d[:N_D], d[N_D:], self.gain_c)
        return d

    def solve(
        self, x_meas: np.ndarray, refs: np.ndarray, memory: NmpcMemory, iterations: int = 1
    ) -> tuple[np.ndarray, NmpcMemory, dict[str, float]]:
        """One control step: ``iterations`` Gauss-Newton QPs (1 = real-time iteration).

        x_meas (self.n_x,), refs (N+1, 12) reference states at the nodes t_k + node_offsets h.  Returns the
        command ``[n_rel, delta_r, delta_s]``, the shifted memory for the next step, and info
        (``qp_ok`` 1/0, ``step_norm``; ``current_n``, ``current_e``, ``current_d`` the NED current estimate
        when one is modelled).
        """
        d = self.update_disturbance(x_meas, memory)
        X, U = memory.X.copy(), memory.U.copy()
        info: dict[str, float] = {}
        for _ in range(iterations):
            X, U, info = self._gauss_newton(x_meas, refs, X, U, d, memory.u_prev)
        if not np.all(np.isfinite(U[0])):
            raise ControlError("nmpc: the QP returned a non-finite command")
        u0 = np.clip(np.clip(U[0], self.lbu, self.ubu), memory.u_prev - self.rate, memory.u_prev + self.rate)
        if self.n_d > N_D:  # the current estimate, for the record
            info.update(current_n=float(d[N_D]), current_e=float(d[N_D + 1]), current_d=float(d[N_D + 2]))
        Xs, Us = self._shift(X, U, d)
        nxt = replace(memory, X=Xs, U=Us, u_prev=u0, x_prev=x_meas.copy(), d=d, steps=memory.steps + 1)
        return u0, nxt, info

    def _shift(self, X: np.ndarray, U: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Warm start for t_{k+1}: the solution read at the node times shifted by one control period
        (states linear between nodes, inputs held per interval); beyond the horizon the last
        input is held and the state integrated."""
        tn = self.node_offsets.astype(float)
        x_end = self._F[float(self.interval_s[-1])](X[-1], U[-1], d).full().ravel()
        Xe = np.vstack([X, x_end])
        te = np.concatenate([tn, [tn[-1] + self.interval_s[-1] / self.h]])
        tq = tn + 1.0
        Xs = np.column_stack([np.interp(tq, te, Xe[:, i]) for i in range(self.n_x)])
        idx = np.minimum(np.searchsorted(tn, tq[:-1], side="right") - 1, self.N - 1)
        return Xs, U[idx].copy()

    def _gauss_newton(
        self, x_meas: np.ndarray, refs: np.ndarray, X: np.ndarray, U: np.ndarray, d: np.ndarray, u_prev: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
        """One condensed Gauss-Newton QP at (X, U); returns the new nodes, inputs and QP info."""
        N, nz = self.N, N_U * self.N
        A, B, gaps = self._linearise(X, U, d)
        # x_j = X_j + s_j + G_j (z - U): condensing of the linearised shooting constraints
        s = np.zeros((N + 1, self.n_x))
        G = np.zeros((N + 1, self.n_x, nz))
        s[0] = x_meas - X[0]
        for j in range(N):
            s[j + 1] = A[j] @ s[j] + gaps[j]
            G[j + 1, :, : N_U * j] = A[j] @ G[j, :, : N_U * j]  # columns >= N_U j are still zero
            G[j + 1, :, N_U * j : N_U * (j + 1)] = B[j]
        zbar = U.ravel()
        c = (X[1:] + s[1:])[:, 6:12] - refs[1:, 6:12] - G[1:, 6:12] @ zbar
        Gw = (G[1:, 6:12] * self._w_nodes[:, :, None]).reshape(6 * N, nz)
        cw = (c * self._w_nodes).ravel()
        wdu = self._w_moves.ravel()
        Dw = self._D * wdu[:, None]
        e0 = np.zeros(nz)
        e0[:N_U] = u_prev
        H = Gw.T @ Gw + Dw.T @ Dw
        g = Gw.T @ cw - Dw.T @ (wdu * e0)
        e0f = e0[self._fin_rows]
        sol = self._qp(
            h=H,
            g=g,
            a=self._Dfin,
            lba=e0f - self._rate_fin,
            uba=e0f + self._rate_fin,
            lbx=np.tile(self.lbu, N),
            ubx=np.tile(self.ubu, N),
            x0=zbar,
        )  # symmetric fins: bow inside too
        z = np.asarray(sol["x"]).ravel()
        ok = bool(self._qp.stats()["success"]) and bool(np.all(np.isfinite(z)))
        if not ok:  # keep the warm start (feasible: it only holds commands within the limits)
            z = zbar.copy()
        Xn = X + s + G @ (z - zbar)
        return Xn, z.reshape(N, N_U), dict(qp_ok=float(ok), step_norm=float(np.max(np.abs(z - zbar))))

    def _linearise(self, X: np.ndarray, U: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A_j (N, n_x, n_x), B_j (N, n_x, N_U) and the shooting defects F(X_j, U_j) - X_{j+1} (N, n_x)."""
        As, Bs, Fs = [], [], []
        j = 0
        for fmap, T, cnt in self._lin:
            xT, A, B = self._rk4_sensitivities(fmap, X[j : j + cnt], U[j : j + cnt], d, T)
            Fs.append(xT)
            As.append(A)
            Bs.append(B)
            j += cnt
        return np.concatenate(As), np.concatenate(Bs), np.concatenate(Fs) - X[1:]

    def _rk4_sensitivities(
        self, fmap: BufferedMap, X: np.ndarray, U: np.ndarray, d: np.ndarray, T: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """RK4 over T (as :meth:`_rk4`) of ``len(X)`` intervals at once, with its exact derivatives
        dF/dx (cnt, n_x, n_x) and dF/du (cnt, n_x, N_U) by the chain rule through the stages."""
        cnt, n = X.shape
        m = max(1, math.ceil(T / self.settings.max_rk4_step_s - 1e-9))
        dt = T / m
        Uc, dc = np.ascontiguousarray(U), np.ascontiguousarray(np.tile(d, (cnt, 1)))
        x = X.copy()
        Sx = np.broadcast_to(np.eye(n), (cnt, n, n)).copy()
        Su = np.zeros((cnt, n, N_U))
        for _ in range(m):
            ax, aSx, aSu = np.zeros_like(x), np.zeros_like(Sx), np.zeros_like(Su)
            k, kx, ku = np.zeros_like(x), np.zeros_like(Sx), np.zeros_like(Su)  # stage 1 has c = 0
            for c, wgt in ((0.0, 1.0), (0.5, 2.0), (0.5, 2.0), (1.0, 1.0)):
                xs, Sxs, Sus = x + c * dt * k, Sx + c * dt * kx, Su + c * dt * ku
                fo, Jx, Ju = fmap(np.ascontiguousarray(xs), Uc, dc)
                k, kx, ku = fo.copy(), Jx @ Sxs, Jx @ Sus + Ju
                ax += wgt * k
                aSx += wgt * kx
                aSu += wgt * ku
            x = x + dt / 6.0 * ax
            Sx = Sx + dt / 6.0 * aSx
            Su = Su + dt / 6.0 * aSu
        return x, Sx, Su

    # -- plant interface (full NPS AUV II state and commands) ------------------------------------
    def measured_state(self, x17: np.ndarray) -> np.ndarray:
        """NMPC state (self.n_x,) from the full plant's 17 states (rigid body, rudder, stern plane, shaft rpm)."""
        out: np.ndarray = self.model.measured_state(np.asarray(x17, dtype=float))
        return out

    def plant_commands(self, u: np.ndarray) -> np.ndarray:
        """Full-plant commands ``[delta_r, delta_s, delta_bp, delta_bs, n_rpm]`` of an NMPC input
        ``[n_rel, delta_r, delta_s]``; both bow planes get -delta_s (the paper's delta_b = -delta_s)."""
        return np.array([u[1], u[2], -u[2], -u[2], u[0] * self.n_max_rpm])

    def start(self, x17: np.ndarray, refs: np.ndarray, feedforward: np.ndarray) -> NmpcMemory:
        """Memory for the first step: :meth:`initial_memory` refined by ``cold_start_iterations``
        Gauss-Newton iterations (no previous solution to shift).  refs (N+1, 12), feedforward (N+1, 4)."""
        xm = self.measured_state(x17)
        mem = self.initial_memory(xm, refs, feedforward[:, 1:3])
        X, U = mem.X, mem.U
        for _ in range(self.settings.cold_start_iterations):
            X, U, _ = self._gauss_newton(xm, refs, X, U, mem.d, mem.u_prev)
        return replace(mem, X=X, U=U)

    def control(
        self, x17: np.ndarray, refs: np.ndarray, memory: NmpcMemory
    ) -> tuple[np.ndarray, NmpcMemory, dict[str, float]]:
        """One real-time iteration from the plant state: (plant commands (5,), next memory, info)."""
        u, memory, info = self.solve(self.measured_state(x17), refs, memory)
        return self.plant_commands(u), memory, info

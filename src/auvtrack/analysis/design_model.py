"""A model-(6) design model derived from any plant by least squares (issue #12 item 3).

The planner and the backstepping law need model (6)'s coefficient set.  For a vehicle whose plant
is another model (the NPS AUV II of MSS ``npsauv.m``, the REMUS 100 of ``remus100.m``) the set is
derived from the plant's generalized force F = M nu_dot (M the plant's mass matrix, nu_dot its
accelerations, zero current) at states and inputs sampled over the operating envelope.  Each
equation (6a)-(6f) of ``models.paper.paper_body_rates`` in force form reads, with the added mass
moved to the left,

    (6a)  F_X + m w q - m v r - T            = Xwq w q + Xvr v r + Xuu u^2 + Xvv v^2
    (6b)  F_Y + m u r - m w p                = Yr u r + Ywp w p + Yv u v
    (6c)  F_Z - m u q + m v p                = Zq u q + Zvp v p + Zw u w
    (6d)  F_K - (Iy - Iz) q r - zB B ct sf   = Kqr q r + Kp u p
    (6e)  F_M - (Iz - Ix) p r - zB B st      = Mpr p r + Muq u q + Muw u w + Mds u^2 ds + Mdb 2 u^2 db
    (6f)  F_N - (Ix - Iy) p q                = Npq p q + Nv u v + Nr u r + Ndr u^2 dr

(every coefficient times its r_K = (rho/2) L^K of eq. (7)): one linear least-squares problem per
equation.  The added masses (Xudot ... Nrdot) multiply accelerations, which a force sample at a
state does not excite independently (nu_dot is a function of the same regressors), so they are
taken from the diagonal of the plant's mass matrix, -r_K Xudot = M_11 - m, and so on; the
off-diagonal entries (Z_qdot, M_wdot, the CG offset of M_RB, ...) are what model (6) lacks and
show in the per-DOF acceleration residuals.  The left sides use the plant's mass, inertia,
weight = buoyancy and CB-CG offset; T is the plant's propeller force in the form of the design
model's surge input (NPS: r2 Cd0 u^2 |prop| prop, inverted by ``shaft_rpm_from_thrust``; REMUS:
(1 - t) X_prop).  The fit uses ``1 - holdout_fraction`` of the samples; the report gives the
residuals on the held-back rest per equation (force) and per DOF (the fitted model's nu_dot
against the plant's).  A fit of model (6) to itself is exact (``tests/unit/test_design_model.py``).

Pure: no I/O except ``write_design_vehicle`` (atomic, ``auvtrack._io``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write_text
from ..errors import ConfigError
from ..models.kinematics import J1_trig
from ..models.paper import paper_body_rates, paper_params
from ..vehicles import DESIGN_FAMILY, Actuators, Environment, RigidBody, Vehicle, vehicle_from_dict
from ..vehicles.coefficients import PAPER_MODEL_COEFFICIENTS
from ._design_plants import plant_adapter, vehicle_family

__all__ = [
    "ADDED_MASS",
    "EQUATIONS",
    "DesignEnvelope",
    "DesignFit",
    "fit_design_model",
    "coefficient_comparison",
    "design_vehicle_toml",
    "write_design_vehicle",
]

EQUATIONS: tuple[tuple[str, str, str, tuple[tuple[str, int, str], ...]], ...] = (
    ("6a", "surge", "u", (("Xwq", 3, "wq"), ("Xvr", 3, "vr"), ("Xuu", 2, "uu"), ("Xvv", 2, "vv"))),
    ("6b", "sway", "v", (("Yr", 3, "ur"), ("Ywp", 3, "wp"), ("Yv", 2, "uv"))),
    ("6c", "heave", "w", (("Zq", 3, "uq"), ("Zvp", 3, "vp"), ("Zw", 2, "uw"))),
    ("6d", "roll", "p", (("Kqr", 5, "qr"), ("Kp", 4, "up"))),
    (
        "6e",
        "pitch",
        "q",
        (("Mpr", 5, "pr"), ("Muq", 4, "uq"), ("Muw", 3, "uw"), ("Mds", 3, "uu_ds"), ("Mdb", 3, "uu_2db")),
    ),
    ("6f", "yaw", "r", (("Npq", 5, "pq"), ("Nv", 3, "uv"), ("Nr", 4, "ur"), ("Ndr", 3, "uu_dr"))),
)
"""(equation, DOF, velocity, ((coefficient, K of r_K, regressor), ...)) of (6a)-(6f) in force form."""

ADDED_MASS: tuple[tuple[str, int], ...] = (
    ("Xudot", 3),
    ("Yvdot", 3),
    ("Zwdot", 3),
    ("Kpdot", 5),
    ("Mqdot", 5),
    ("Nrdot", 5),
)
"""Added-mass coefficient of each DOF (in order u..r) and its K: -r_K X_udot = M_ii - M_RB,ii."""

_UNITS = {"6a": "N", "6b": "N", "6c": "N", "6d": "N m", "6e": "N m", "6f": "N m"}


@dataclass(frozen=True, slots=True, kw_only=True)
class DesignEnvelope:
    """The operating envelope sampled by the fit (uniform, independent draws).

    speed_m_s : surge speed range [m/s]; sway_heave_ratio : |v|, |w| <= ratio * u;
    rate_rad_s : |p|, |q|, |r|; roll_pitch_rad : |phi|, |theta|; fin_fraction : |delta| <=
    fraction * the vehicle's fin limit (each fin drawn independently, bow planes too);
    shaft_fraction : shaft speed (model (6): T) as a fraction of the self-propelled value at the
    sample's speed (NPS: prop = 1; REMUS: zero surge acceleration), clipped to the shaft limit;
    n_samples, holdout_fraction : sample count and the held-back share for the report.
    """

    speed_m_s: tuple[float, float] = (1.0, 2.0)
    sway_heave_ratio: float = 0.1
    rate_rad_s: float = 0.1
    roll_pitch_rad: float = math.radians(15.0)
    fin_fraction: float = 1.0
    shaft_fraction: tuple[float, float] = (0.7, 1.3)
    n_samples: int = 4000
    holdout_fraction: float = 0.25

    def __post_init__(self) -> None:
        lo, hi = self.speed_m_s
        if not (0.0 < lo < hi and math.isfinite(hi)):
            raise ConfigError(f"envelope speed_m_s must be 0 < lo < hi, got {self.speed_m_s}")
        slo, shi = self.shaft_fraction
        if not (0.0 < slo <= shi and math.isfinite(shi)):
            raise ConfigError(f"envelope shaft_fraction must be 0 < lo <= hi, got {self.shaft_fraction}")
        for name in ("sway_heave_ratio", "rate_rad_s", "roll_pitch_rad", "fin_fraction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"envelope {name} must be a finite number > 0, got {value!r}")
        if self.roll_pitch_rad >= math.pi / 2 or self.fin_fraction > 1.0:
            raise ConfigError("envelope roll_pitch_rad must be < 90 deg and fin_fraction <= 1")
        if self.n_samples < 100 or not (0.05 <= self.holdout_fraction <= 0.5):
            raise ConfigError("envelope needs n_samples >= 100 and holdout_fraction in [0.05, 0.5]")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields (angles also in degrees)."""
        d = asdict(self)
        d["roll_pitch_deg"] = math.degrees(self.roll_pitch_rad)
        return d


@dataclass(frozen=True, slots=True)
class DesignFit:
    """Result of ``fit_design_model``: the model-(6) ``vehicle``, its ``environment`` and the ``report``."""

    vehicle: Vehicle
    environment: Environment
    report: Mapping[str, Any] = field(repr=False)


def _sample(adapter: Any, env: DesignEnvelope, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    n = env.n_samples
    u = rng.uniform(*env.speed_m_s, n)
    x = np.zeros((n, 12))
    x[:, 0] = u
    x[:, 1:3] = rng.uniform(-1.0, 1.0, (n, 2)) * env.sway_heave_ratio * u[:, None]
    x[:, 3:6] = rng.uniform(-env.rate_rad_s, env.rate_rad_s, (n, 3))
    x[:, 9:11] = rng.uniform(-env.roll_pitch_rad, env.roll_pitch_rad, (n, 2))
    x[:, 11] = rng.uniform(-math.pi, math.pi, n)
    lim = env.fin_fraction * adapter.fin_limit_rad
    fins = rng.uniform(-lim, lim, (n, 3))
    if not adapter.has_bow_planes:
        fins[:, 2] = 0.0
    grid = np.linspace(*env.speed_m_s, 41)
    trim = np.interp(u, grid, adapter.self_propelled(grid))
    shaft = np.minimum(trim * rng.uniform(*env.shaft_fraction, n), adapter.shaft_limit)
    nudot, T = adapter.evaluate(x, fins, shaft)
    return x, fins, nudot, T


def _features(x: np.ndarray, fins: np.ndarray) -> dict[str, np.ndarray]:
    u, v, w, p, q, r = (x[:, i] for i in range(6))
    return dict(
        wq=w * q, vr=v * r, uu=u * u, vv=v * v, ur=u * r, wp=w * p, uv=u * v, uq=u * q, vp=v * p, uw=u * w,
        qr=q * r, up=u * p, pr=p * r, pq=p * q,
        uu_ds=u * u * fins[:, 1], uu_2db=2.0 * u * u * fins[:, 2], uu_dr=u * u * fins[:, 0],
    )  # fmt: skip


def _left_sides(x: np.ndarray, F: np.ndarray, T: np.ndarray, rb: Any) -> dict[str, np.ndarray]:
    """Plant force minus the known (rigid-body, restoring, thrust) terms of (6a)-(6f): the hydrodynamic part."""
    u, v, w, p, q, r = (x[:, i] for i in range(6))
    m, Ix, Iy, Iz, zB_B = rb.mass_kg, rb.Ix, rb.Iy, rb.Iz, rb.zB_B
    phi, theta = x[:, 9], x[:, 10]
    return {
        "6a": F[:, 0] + m * w * q - m * v * r - T,
        "6b": F[:, 1] + m * u * r - m * w * p,
        "6c": F[:, 2] - m * u * q + m * v * p,
        "6d": F[:, 3] - (Iy - Iz) * q * r - zB_B * np.cos(theta) * np.sin(phi),
        "6e": F[:, 4] - (Iz - Ix) * p * r - zB_B * np.sin(theta),
        "6f": F[:, 5] - (Ix - Iy) * p * q,
    }


def _added_mass(adapter: Any, r: dict[int, float]) -> dict[str, float]:
    """Added-mass coefficients from the diagonal of the plant's mass matrix (not identifiable from forces)."""
    rb = adapter.rigid_body
    rigid = (rb.mass_kg, rb.mass_kg, rb.mass_kg, rb.Ix, rb.Iy, rb.Iz)
    M = adapter.mass_matrix
    return {name: -(float(M[i, i]) - rigid[i]) / r[power] for i, (name, power) in enumerate(ADDED_MASS)}


def _equation_report(
    eq: str, dof: str, res: np.ndarray, target: np.ndarray, dropped: list[str], cond: float
) -> dict[str, Any]:
    return {
        "dof": dof,
        "unit": _UNITS[eq],
        "not_excited": dropped,
        "condition_number": cond,
        "rms_residual": _rms(res),
        "rms_hydrodynamic_force": _rms(target),
        "relative_residual": _rms(res) / max(_rms(target), 1e-300),
        "max_abs_residual": float(np.max(np.abs(res))),
    }


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a))))


def _solve(
    feats: dict[str, np.ndarray], y: np.ndarray, terms: tuple[tuple[str, int, str], ...], r: dict[int, float], fit: Any
) -> tuple[dict[str, float], list[str], float]:
    """Least squares on column-normalised regressors; unexcited regressors (all zero) give 0, listed."""
    cols, names, dropped = [], [], []
    for name, power, feat in terms:
        col = r[power] * feats[feat]
        if not np.any(col[fit] != 0.0):
            dropped.append(name)
            continue
        cols.append(col)
        names.append(name)
    A = np.column_stack(cols)
    scale = np.linalg.norm(A[fit], axis=0)
    sol, *_ = np.linalg.lstsq(A[fit] / scale, y[fit], rcond=None)
    cond = float(np.linalg.cond(A[fit] / scale))
    coef = dict(zip(names, (float(c) for c in sol / scale)))
    coef.update({name: 0.0 for name in dropped})
    return coef, dropped, cond


def _design_vehicle(adapter: Any, hydro: dict[str, float], report_source: str) -> Vehicle:
    rb = adapter.rigid_body
    return Vehicle(
        name=f"{adapter.name}-design",
        family=DESIGN_FAMILY,
        rigid_body=RigidBody(
            length_m=rb.length_m,
            mass_kg=rb.mass_kg,
            weight_N=rb.weight_N,
            buoyancy_N=rb.weight_N,
            Ix_kg_m2=rb.Ix,
            Iy_kg_m2=rb.Iy,
            Iz_kg_m2=rb.Iz,
            r_g_m=np.array(rb.r_g_m),
            r_b_m=np.array(rb.r_b_m),
            source=f"{adapter.name} ({adapter.source}): mass, principal inertia, W = B, CG and CB of the plant",
        ),
        hydro={name: hydro[name] for name in PAPER_MODEL_COEFFICIENTS},
        actuators=Actuators(fin_limit_rad=adapter.fin_limit_rad, source=f"{adapter.name}: fin amplitude limit"),
        default_environment=adapter.environment.name or "paper",
        description=f"Model (6) design model fitted to the {adapter.family} plant of {adapter.name}",
        source=report_source,
    )


def _holdout_accelerations(
    vehicle: Vehicle, environment: Environment, x: np.ndarray, fins: np.ndarray, nudot: np.ndarray, T: np.ndarray
) -> dict[str, dict[str, float]]:
    P = paper_params(vehicle, environment)
    cf, sf, ct, st = np.cos(x[:, 9]), np.sin(x[:, 9]), np.cos(x[:, 10]), np.sin(x[:, 10])
    R = J1_trig(cf, sf, ct, st, np.cos(x[:, 11]), np.sin(x[:, 11]))
    u, v, w, p, q, r = (x[:, i] for i in range(6))
    pred = paper_body_rates(P, u, v, w, p, q, r, R, ct, sf, st, T, fins[:, 0], fins[:, 1], fins[:, 2])[:6]
    out = {}
    for i, dof in enumerate(("u", "v", "w", "p", "q", "r")):
        err = np.asarray(pred[i]) - nudot[:, i]
        out[dof] = {
            "rms_error": _rms(err),
            "rms_plant": _rms(nudot[:, i]),
            "relative": _rms(err) / max(_rms(nudot[:, i]), 1e-300),
            "max_abs_error": float(np.max(np.abs(err))),
        }
    return out


def fit_design_model(
    plant_vehicle: Any,
    environment: Environment | None = None,
    *,
    envelope: DesignEnvelope | None = None,
    seed: int = 0,
    variant: str = "mss",
) -> DesignFit:
    """Fit model (6) to a vehicle's own plant over its operating envelope (module docstring).

    Parameters
    ----------
    plant_vehicle
        A loaded vehicle of family "paper6" (a fit of model (6) to itself), "npsauv" (MSS
        ``npsauv.m``) or "fossen-matrix" (MSS ``remus100.m``).
    environment
        Water of the NPS/paper plants (default the vehicle's ``default_environment``); the
        Fossen matrix family carries its own density and latitude.
    envelope
        Sampled envelope, default ``DesignEnvelope()``.
    seed
        Seed of the sampling (``numpy.random.default_rng``).
    variant
        NPS plant variant ("mss" = npsauv.m, "corrected").

    Returns
    -------
    DesignFit
        ``.vehicle`` a model-(6) ``Vehicle`` (family "paper6"), ``.environment`` its water (the
        density its nondimensional coefficients are scaled with), ``.report`` a JSON-ready dict.
    """
    env = envelope or DesignEnvelope()
    adapter = plant_adapter(plant_vehicle, environment, variant)
    rng = np.random.default_rng(seed)
    x, fins, nudot, T = _sample(adapter, env, rng)
    n_hold = int(round(env.holdout_fraction * env.n_samples))
    fit = np.arange(env.n_samples) >= n_hold
    hold = ~fit
    rho, L = adapter.environment.density_kg_m3, adapter.rigid_body.length_m
    r = {k: 0.5 * rho * L**k for k in (2, 3, 4, 5)}
    feats = _features(x, fins)
    lhs = _left_sides(x, nudot @ adapter.mass_matrix.T, T, adapter.rigid_body)
    hydro = _added_mass(adapter, r)
    equations: dict[str, Any] = {}
    for i, (eq, dof, _vel, terms) in enumerate(EQUATIONS):
        coef, dropped, cond = _solve(feats, lhs[eq], terms, r, fit)
        hydro.update(coef)
        pred = sum(r[power] * coef[name] * feats[feat] for name, power, feat in terms)
        equations[eq] = _equation_report(eq, dof, (lhs[eq] - pred)[hold], lhs[eq][hold], dropped, cond)
        equations[eq]["added_mass"] = {ADDED_MASS[i][0]: hydro[ADDED_MASS[i][0]]}
        equations[eq]["coefficients"] = {name: coef[name] for name, _, _ in terms}
    source = (
        f"auvtrack design-model: least-squares fit of model (6) to the {adapter.family} plant of "
        f"{adapter.name} (seed {seed}, {env.n_samples} samples, {n_hold} held back)"
    )
    vehicle = _design_vehicle(adapter, hydro, source)
    accel = _holdout_accelerations(vehicle, adapter.environment, x[hold], fins[hold], nudot[hold], T[hold])
    report = {
        "plant": adapter.name,
        "family": vehicle_family(plant_vehicle),
        "plant_variant": variant if adapter.has_variants else None,
        "environment": {"name": adapter.environment.name, "density_kg_m3": rho},
        "envelope": env.as_dict(),
        "seed": seed,
        "n_fit": int(fit.sum()),
        "n_holdout": int(hold.sum()),
        "thrust_input": adapter.thrust_note,
        "equations": equations,
        "accelerations": accel,
        "coefficients": dict(vehicle.hydro),
    }
    return DesignFit(vehicle=vehicle, environment=adapter.environment, report=report)


def coefficient_comparison(fit: DesignFit, reference: Vehicle) -> list[dict[str, Any]]:
    """Rows (coefficient, fitted, reference, relative difference) of the fitted set against a known one."""
    rows = []
    for name in PAPER_MODEL_COEFFICIENTS:
        fitted, ref = fit.vehicle.hydro[name], reference.hydro[name]
        rel = abs(fitted - ref) / abs(ref) if ref != 0.0 else math.inf
        rows.append({"coefficient": name, "fitted": fitted, "reference": ref, "relative_difference": rel})
    return rows


def _toml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'


def design_vehicle_toml(fit: DesignFit, *, name: str | None = None) -> str:
    """The fitted vehicle as a vehicle TOML file (family "paper6"), with the fit report's residuals."""
    v = fit.vehicle
    rb = v.rigid_body
    rep = fit.report
    lines = [
        f"# Model (6) design model fitted by auvtrack design-model to the plant {rep['plant']}.",
        f"# Envelope: {json.dumps(rep['envelope'])}",
        f"# Surge input: {rep['thrust_input']}",
        "# Held-back relative force residual per equation: "
        + ", ".join(f"({eq}) {e['relative_residual']:.3g}" for eq, e in rep["equations"].items()),
        "",
        "[vehicle]",
        f"name = {_toml_str(name or v.name)}",
        'family = "paper6"',
        f"description = {_toml_str(v.description)}",
        f"source = {_toml_str(v.source)}",
        f"default_environment = {_toml_str(v.default_environment)}",
        "",
        "[rigid_body]",
        f"source = {_toml_str(rb.source)}",
    ]
    for key in ("length_m", "mass_kg", "weight_N", "buoyancy_N", "Ix_kg_m2", "Iy_kg_m2", "Iz_kg_m2"):
        lines.append(f"{key} = {float(getattr(rb, key))!r}")
    lines.append(f"r_g_m = [{', '.join(repr(float(a)) for a in rb.r_g_m)}]")
    lines.append(f"r_b_m = [{', '.join(repr(float(a)) for a in rb.r_b_m)}]")
    lines += ["", "[hydrodynamics]", f"source = {_toml_str(v.source)}"]
    lines.append('units = "nondimensional; scaled with r_i = (rho/2) L^i of the default environment, eq. (7)"')
    for eq, e in rep["equations"].items():
        lines.append(f"# ({eq}) {e['dof']}: held-back rms residual {e['rms_residual']:.4g} {e['unit']}")
        if e["not_excited"]:
            lines.append(f"# not excited by this plant (set to 0): {', '.join(e['not_excited'])}")
        lines += [f"{k} = {float(c)!r}" for k, c in {**e["added_mass"], **e["coefficients"]}.items()]
    lines += ["", "[actuators]", f"source = {_toml_str(v.actuators.source)}"]
    lines.append(f"fin_limit_deg = {math.degrees(v.actuators.fin_limit_rad)!r}")
    text = "\n".join(lines) + "\n"
    import tomllib

    vehicle_from_dict(tomllib.loads(text), "design-model output")  # the file must load as written
    return text


def write_design_vehicle(fit: DesignFit, path: str | Path, *, name: str | None = None) -> None:
    """Write ``design_vehicle_toml(fit)`` to ``path`` atomically (``auvtrack._io``)."""
    atomic_write_text(Path(path), design_vehicle_toml(fit, name=name))

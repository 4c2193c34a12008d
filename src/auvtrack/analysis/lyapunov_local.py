"""A local quadratic Lyapunov function for the backstepping law about a trim, and a sampled
estimate of the region on which it decreases for the nonlinear closed loop.

The paper's V3 (45) is not a Lyapunov function of the ``corrected`` law (the reversed z_v
cross term of (48) no longer cancels in V3').  What can be offered instead is local:

1. **Linear certificate (proven).**  Let A = dG/dz at the steady motion z* of the co-moving closed
   loop (``auvtrack.analysis.linearize.linearise()``; for a straight line or a steady helix the
   co-moving loop is autonomous and A's eigenvalues are exact Floquet exponents).  In scaled error
   coordinates s = D^-1 (z - z*), A_s = D^-1 A D, the Lyapunov equation

       A_s^T P_s + P_s A_s = -Q,   Q = I,

   has a symmetric positive-definite solution iff A is Hurwitz (Lyapunov's theorem; if A has an
   eigenvalue with positive real part, P_s has a negative eigenvalue, by the inertia theorem).
   V = s^T P_s s = e^T P e, P = D^-1 P_s D^-1, then satisfies V' = -|s|^2 <= -V / lambda_max(P_s)
   along the linearisation, and, by Lyapunov's indirect method, V' < 0 on *some* neighbourhood of
   z* for the nonlinear loop: local exponential stability.  The size of that neighbourhood is not
   given by the theorem.

2. **Region estimate (sampled, not a proof).**  The nonlinear V' = 2 e^T P G(z* + e) is evaluated
   with the same right-hand side G as the linearisation (model (6) plant, the law, no fin
   saturation).  The level c_guard beyond which {V <= c} leaves the law's domain (surge and pitch
   guards) is exact (``guard_level()``).  Below it, seeded points on the level set V = c
   (e = sqrt(c) L^-T w / |w|, P = L L^T) are sampled, V' is maximised locally over the level set from
   the worst samples, and c is lowered by bisection until the maximum is negative: c_dV.  The
   reported level is c = margin * min(c_guard, c_dV), and {V <= c} is re-sampled (boundary and
   interior, fresh stream) for the decay rate min(-V'/V).  Uniform sampling alone misses the
   worst direction badly in 12 dimensions (it overestimated c by ~7x here), hence the local
   maximisation; a worse local maximum elsewhere could still be missed: this estimates the largest
   sublevel set, it does not certify it.

Scaling (default ``ERROR_SCALE``): the Sec. IV initial-error magnitudes of every state that has
one (u 0.1 m/s, v 0.01 m/s, w 1e-3 m/s, x, y 0.3 m, z 0.2 m, Euler angles 2 deg) and 2 deg/s for the
body rates p, q, r (zero in Sec. IV).  The Sec. IV initial error is then s = (1, 1, 1, 0, 0, 0, 1, 1,
0.67, 1, 1, 1).

Everything here is pure computation (no I/O); error coordinates are those of the co-moving frame
(NED position errors rotated back by the reference's turn angle), in ``STATE_LABELS`` order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .linearize import comoving_rhs, linearise
from .lyapunov_run import RunLyapunov, comoving_errors, lyapunov_along_run

__all__ = [
    "ERROR_SCALE",
    "LocalLyapunov",
    "RegionEstimate",
    "RunLyapunov",
    "local_lyapunov",
    "lyapunov_solution",
    "lyapunov_derivative",
    "guard_level",
    "level_set_maximum",
    "estimate_region",
    "sample_sublevel_set",
    "comoving_errors",
    "lyapunov_along_run",
]

#: Error scale D [m/s, m/s, m/s, rad/s, rad/s, rad/s, m, m, m, rad, rad, rad]: the Sec. IV initial-error
#: magnitudes, and 2 deg/s for p, q, r (their Sec. IV error is 0).
ERROR_SCALE = np.array(
    [
        0.1,
        0.01,
        1e-3,
        math.radians(2),
        math.radians(2),
        math.radians(2),
        0.3,
        0.3,
        0.2,
        math.radians(2),
        math.radians(2),
        math.radians(2),
    ]
)


def lyapunov_solution(A, Q=None):
    """P solving A^T P + P A = -Q (scipy ``solve_continuous_lyapunov``), symmetrised.

    Parameters
    ----------
    A : (n, n) array
    Q : (n, n) array, optional
        Default the identity.

    Returns
    -------
    P : (n, n) array (positive definite iff A is Hurwitz, for Q > 0)
    """
    from scipy.linalg import solve_continuous_lyapunov

    A = np.asarray(A, dtype=float)
    Q = np.eye(A.shape[0]) if Q is None else np.asarray(Q, dtype=float)
    P = solve_continuous_lyapunov(A.T, -Q)
    return 0.5 * (P + P.T)


@dataclass(frozen=True)
class LocalLyapunov:
    """Quadratic Lyapunov function V(e) = e^T P e of the linearised co-moving closed loop.

    Attributes
    ----------
    steady_state : (12,) array
        z*, the equilibrium of the co-moving loop (ref(0) plus the steady offset).
    A : (12, 12) array
        dG/dz at z*, physical coordinates.
    scale : (12,) array
        D (``ERROR_SCALE`` by default); s = e / scale.
    A_scaled, P_scaled, Q_scaled : (12, 12) arrays
        D^-1 A D, the solution of A_s^T P_s + P_s A_s = -Q_s, and Q_s (identity by default).
    P : (12, 12) array
        D^-1 P_s D^-1: V(e) = e^T P e with e = z - z* in physical units.
    eigenvalues : (12,) complex array
        Of A, by decreasing real part.
    positive_definite : bool
        min eig(P_s) > 0 (iff A is Hurwitz).
    linear_decay_rate : float [1/s]
        lambda_min(Q_s) / lambda_max(P_s): V' <= -rate V for the linearisation (nan if not PD).
    residual : float
        max |A_s^T P_s + P_s A_s + Q_s|.
    """

    steady_state: np.ndarray
    A: np.ndarray
    scale: np.ndarray
    A_scaled: np.ndarray
    P_scaled: np.ndarray
    Q_scaled: np.ndarray
    P: np.ndarray
    eigenvalues: np.ndarray
    positive_definite: bool
    linear_decay_rate: float
    residual: float

    def value(self, e) -> float:
        """V(e) = e^T P e for an error e = z - z* (12,)."""
        e = np.asarray(e, dtype=float)
        return float(e @ self.P @ e)

    def values(self, E) -> np.ndarray:
        """V of each row of E (N, 12)."""
        E = np.asarray(E, dtype=float)
        return np.einsum("ni,ij,nj->n", E, self.P, E)


def local_lyapunov(reference, plant_params, cparams, gains, variant, *, scale=None, Q=None) -> LocalLyapunov:
    """Linearise about the steady motion (``linearise()``) and solve the scaled Lyapunov equation.

    Parameters
    ----------
    reference : ScrewReference
        ``auvtrack.analysis.trim.steady_helix()`` or ``auvtrack.analysis.trim.straight_line()``.
    plant_params, cparams : (35,) array
        Plant's and controller's ``auvtrack.models.paper.paper_params()``.
    gains : (16,) array
    variant : int
        Kernel code (0 ``printed``, 1 ``corrected``).
    scale : (12,) array, optional
        Error scale D (default ``ERROR_SCALE``).
    Q : (12, 12) array, optional
        Q_s in scaled coordinates (default the identity).

    Returns
    -------
    LocalLyapunov
    """
    lin = linearise(reference, plant_params, cparams, gains, variant)
    D = ERROR_SCALE.copy() if scale is None else np.asarray(scale, dtype=float)
    Q = np.eye(12) if Q is None else np.asarray(Q, dtype=float)
    As = lin.A * D[None, :] / D[:, None]
    Ps = lyapunov_solution(As, Q)
    pe = np.linalg.eigvalsh(Ps)
    pd = bool(pe[0] > 0)
    rate = float(np.linalg.eigvalsh(Q)[0] / pe[-1]) if pd else math.nan
    res = float(np.max(np.abs(As.T @ Ps + Ps @ As + Q)))
    P = Ps / D[:, None] / D[None, :]
    return LocalLyapunov(lin.steady_state, lin.A, D, As, Ps, Q, P, lin.eigenvalues, pd, rate, res)


def lyapunov_derivative(lf: LocalLyapunov, E, reference, plant_params, cparams, gains, variant) -> np.ndarray:
    """V'(e) = 2 e^T P G(z* + e) of the *nonlinear* co-moving closed loop, for each row of E (N, 12).

    G is ``auvtrack.analysis.linearize.comoving_rhs()`` (model (6) plant, the law (13)-(15), no fin
    saturation).  States the law refuses (surge guard, pitch guard) give nan.
    """
    E = np.atleast_2d(np.asarray(E, dtype=float))
    out = np.empty(len(E))
    for k, e in enumerate(E):
        g = comoving_rhs(lf.steady_state + e, reference, plant_params, cparams, gains, variant)
        out[k] = 2.0 * float(e @ lf.P @ g)
    return out


def _unit_directions(rng, n):
    W = rng.standard_normal((n, 12))
    return W / np.linalg.norm(W, axis=1, keepdims=True)


def _ray_matrix(lf):
    """M with e = M w giving V(e) = |w|^2 (M = L^-T, P = L L^T)."""
    L = np.linalg.cholesky(lf.P)
    return np.linalg.inv(L).T


@dataclass(frozen=True)
class RegionEstimate:
    """Sampled estimate of the largest sublevel set {V <= c} with V' < 0 (nonlinear loop).

    Attributes
    ----------
    c_cross : float
        min(c_guard, c_dV).
    c_guard : float
        Exact: the largest level whose set stays where the law is defined (u >= ``min_surge_m_s``,
        |theta| <= 90 deg - pitch margin), min over the guard hyperplanes a^T e = b of b^2 / (a^T P^-1 a).
    c_dV : float
        Smallest level found whose boundary carries a point with V' >= 0 (inf if none below c_guard).
    c : float
        Reported level, ``margin * c_cross``.
    margin : float
    limited_by : {"dV", "guard"}
    decay_rate : float [1/s]
        min(-V'/V) over the re-sampled set {V <= c} and the linear bound ``linear_decay_rate``:
        on the samples V decays at least like exp(-decay_rate t), |e| like exp(-decay_rate t / 2).
    max_dV_on_set : float
        Largest sampled V' on {V <= c} (negative when the estimate holds on the samples).
    worst_error : (12,) array
        e [physical units] with V(e) = c_dV and V'(e) >= 0 (nan when limited by the guards).
    n_boundary, n_set_samples, n_evaluations : int
    seed : int
    """

    c_cross: float
    c_guard: float
    c_dV: float
    c: float
    margin: float
    limited_by: str
    decay_rate: float
    max_dV_on_set: float
    worst_error: np.ndarray
    n_boundary: int
    n_set_samples: int
    n_evaluations: int
    seed: int


def guard_level(lf: LocalLyapunov, gains) -> float:
    """Largest c with {V <= c} inside the law's domain (surge and pitch guards), exact.

    The guards are hyperplanes in e: u = min_surge (``gains.min_surge_m_s``) and
    |theta| = arccos(``gains.cos_theta_min``); min V on a^T e = b is b^2 / (a^T P^-1 a).
    """
    Pinv = np.linalg.inv(lf.P)
    z = lf.steady_state
    th_max = math.acos(float(gains.cos_theta_min))
    b_u = abs(z[0]) - float(gains.min_surge_m_s)
    b_th = th_max - abs(z[10])
    return float(min(b_u**2 / Pinv[0, 0], b_th**2 / Pinv[10, 10]))


class _LevelSearch:
    """V'/c on the level set V = c, parametrised by w in R^12: e = sqrt(c) M w / |w|."""

    def __init__(self, lf, args):
        self.lf, self.args, self.n = lf, args, 0
        self.M = _ray_matrix(lf)

    def dv(self, E):
        E = np.atleast_2d(E)
        self.n += len(E)
        return lyapunov_derivative(self.lf, E, *self.args)

    def point(self, c, w):
        return math.sqrt(c) * (self.M @ (w / np.linalg.norm(w)))

    def h(self, c, w):
        vd = self.dv(self.point(c, w))[0]
        return vd / c if np.isfinite(vd) else math.inf

    def maximise(self, c, w0, maxiter):
        """Local max of h on V = c from w0 (L-BFGS-B, forward differences); (h_max, w)."""
        from scipy.optimize import minimize

        w0 = w0 / np.linalg.norm(w0)
        h0 = self.h(c, w0)
        if not h0 < 0.0:
            return h0, w0
        best = [h0, w0]

        def f(w):
            v = self.h(c, w)
            if v > best[0]:
                best[0], best[1] = v, w / np.linalg.norm(w)
            return -v if np.isfinite(v) else -1e3

        minimize(f, w0, method="L-BFGS-B", options=dict(maxiter=maxiter, eps=1e-6))
        return best[0], best[1]


def level_set_maximum(
    lf: LocalLyapunov,
    c: float,
    reference,
    plant_params,
    cparams,
    gains,
    variant,
    *,
    seed: int,
    n_samples: int = 300,
    n_starts: int = 3,
    maxiter: int = 15,
):
    """Largest V' found on the level set V = c: seeded samples, then local maximisation from the best.

    An independent check of a reported level (sampled; a larger maximum elsewhere may be missed).

    Returns
    -------
    (max_dV, e) : float, (12,) array
        V' [1/s x V] and the error where it was found (V(e) = c); max_dV is +inf if the law refuses e.
    """
    rng = np.random.default_rng(seed)
    ls = _LevelSearch(lf, (reference, plant_params, cparams, gains, variant))
    W = _unit_directions(rng, n_samples)
    vd = ls.dv(math.sqrt(c) * (W @ ls.M.T))
    vd = np.where(np.isfinite(vd), vd, np.inf)
    best, e_best = -math.inf, None
    for k in np.argsort(-vd)[:n_starts]:
        g, w = ls.maximise(c, W[k], maxiter)
        if g > best:
            best, e_best = g, ls.point(c, w)
    return float(best * c), e_best


def _lowest_positive_level(ls, c_top: float, W, vd, *, n_starts: int, maxiter: int, bisections: int):
    """Step 2 of ``estimate_region()``: from the ``n_starts`` boundary samples ``W`` with the largest V'
    ``vd`` on V = c_top, maximise V' locally; where the maximum is >= 0, lower the level by geometric
    bisection.  Returns (c_dV, e at c_dV) (inf and NaN when no level below c_top has V' >= 0)."""
    c_dV, worst = math.inf, np.full(12, np.nan)
    for k in np.argsort(-vd)[:n_starts]:
        g, w = ls.maximise(c_top, W[k], maxiter)
        if not g >= 0.0:
            continue
        lo, hi = c_top * 1e-6, c_top
        for _ in range(bisections):
            mid = math.sqrt(lo * hi)
            gm, wm = ls.maximise(mid, w, maxiter)
            if gm >= 0.0:
                hi, w = mid, wm
            else:
                lo = mid
        if hi < c_dV:
            c_dV, worst = hi, ls.point(hi, w)
    return c_dV, worst


def _decay_on_set(lf: LocalLyapunov, ls, c: float, n_set_samples: int, *, seed: int):
    """Step 3 of ``estimate_region()``: re-sample {V <= c} (plus the slowest linear direction at five
    levels); returns (number of samples, largest V', decay rate min(-V'/V) and the linear bound)."""
    E = sample_sublevel_set(lf, c, n_set_samples, seed=seed)
    wP, U = np.linalg.eigh(lf.P_scaled)
    slow = U[:, -1] * lf.scale / math.sqrt(wP[-1])  # V(slow) = 1, slowest linear decay direction
    lev = np.sqrt(c * np.array([0.01, 0.25, 0.5, 0.75, 1.0]))
    E = np.vstack([E, lev[:, None] * slow, -lev[:, None] * slow])
    vd = ls.dv(E)
    V = lf.values(E)
    finite = bool(np.all(np.isfinite(vd)))
    rate = min(float(np.min(-vd / V)), lf.linear_decay_rate) if finite else math.nan
    return len(E), float(np.max(vd)) if finite else math.nan, rate


def estimate_region(
    lf: LocalLyapunov,
    reference,
    plant_params,
    cparams,
    gains,
    variant,
    *,
    seed: int = 0,
    n_boundary: int = 500,
    n_starts: int = 2,
    maxiter: int = 15,
    bisections: int = 12,
    margin: float = 0.9,
    n_set_samples: int = 600,
) -> RegionEstimate:
    """Sampled largest sublevel set of V on which V' < 0 for the nonlinear loop (see the module docstring).

    1. c_guard (exact, ``guard_level()``): beyond it the law is undefined.
    2. ``n_boundary`` seeded points on V = c_guard; from the ``n_starts`` with the largest V', V' is
       maximised locally over the level set (L-BFGS-B); if the maximum is >= 0, the level is lowered by
       geometric bisection (``bisections`` steps, warm-started maximiser), giving c_dV; c_cross = min.
    3. The reported set {V <= margin c_cross} is re-sampled with a fresh stream (``n_set_samples``
       points, half on its boundary, half inside, plus the slowest linear direction at five levels)
       for V' and the decay rate.

    Parameters
    ----------
    lf : LocalLyapunov (positive definite)
    reference, plant_params, cparams, gains, variant
        As for ``local_lyapunov()`` (the same closed loop).
    seed : int
        One ``numpy.random.default_rng(seed)`` stream for all samples.
    n_boundary, n_starts, maxiter, bisections, margin, n_set_samples
        See above; 0 < margin <= 1.

    Returns
    -------
    RegionEstimate
    """
    if not lf.positive_definite:
        raise ConfigError(
            "V is not positive definite (A is not Hurwitz, max Re "
            f"{lf.eigenvalues[0].real:+.4g} 1/s): no sublevel set to estimate; use a stable variant"
        )
    if not 0.0 < margin <= 1.0:
        raise ConfigError(f"margin must be in (0, 1], got {margin!r}")
    rng = np.random.default_rng(seed)
    ls = _LevelSearch(lf, (reference, plant_params, cparams, gains, variant))
    c_guard = guard_level(lf, gains)
    c_top = c_guard * (1.0 - 1e-9)
    W = _unit_directions(rng, n_boundary)
    vd = ls.dv(math.sqrt(c_top) * (W @ ls.M.T))
    vd = np.where(np.isfinite(vd), vd, np.inf)
    c_dV, worst = _lowest_positive_level(ls, c_top, W, vd, n_starts=n_starts, maxiter=maxiter, bisections=bisections)
    c_cross = min(c_guard, c_dV)
    limited_by = "dV" if c_dV < c_guard else "guard"
    c = margin * c_cross
    n_set, max_dV, rate = _decay_on_set(lf, ls, c, n_set_samples, seed=int(rng.integers(2**31)))
    return RegionEstimate(
        c_cross,
        c_guard,
        c_dV,
        c,
        margin,
        limited_by,
        rate,
        max_dV,
        worst,
        n_boundary,
        n_set,
        ls.n,
        seed,
    )


def sample_sublevel_set(lf: LocalLyapunov, c: float, n: int, *, seed: int) -> np.ndarray:
    """n seeded points e (n, 12) of {V <= c}: the first half on V = c, the rest at V = c U(0, 1)."""
    rng = np.random.default_rng(seed)
    W = _unit_directions(rng, n)
    nb = n // 2
    level = np.r_[np.ones(nb), rng.uniform(0.0, 1.0, n - nb)] * c
    return (W * np.sqrt(level)[:, None]) @ _ray_matrix(lf).T

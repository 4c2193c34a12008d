"""Generic building blocks of Fossen's matrix-form vehicle model (one source, compiled both ways).

Every function is a plain Python function decorated with ``numba.extending.register_jitable``:
called from Python it runs as numpy code, called from an ``@njit`` kernel it is compiled.

The equations are those of T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
Control* (Wiley, 2nd ed. 2021, 3rd ed. 2027), as implemented in the MSS toolbox (GitHub
``cybergalactic/MSS``, commit 736a3d128ccd5ecb3736eba231bbf046de7bdafa). Each docstring names the
MSS function whose facts it carries over (``LIBRARY/modeling/*.m``, ``LIBRARY/kinematics/*.m``,
``HYDRO/cylinderDrag.m``, ``INS/functions/gravity.m``); the code is written independently.

Conventions: SNAME notation, SI units, radians; 6-vectors ordered (surge, sway, heave, roll,
pitch, yaw); 6x6 matrices as ``numpy`` arrays. Matrices are returned freshly allocated.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from .kinematics import J1_rows

__all__ = [
    "CYLINDER_CD",
    "CYLINDER_REYNOLDS",
    "INVERSE_KINEMATIC_VISCOSITY_S_M2",
    "KAPPA_ASPECT_RATIO",
    "KAPPA_SUBCRITICAL",
    "KAPPA_SUPERCRITICAL",
    "REYNOLDS_CRITICAL",
    "coriolis_from_mass",
    "cross_flow_drag",
    "cylinder_drag_2d",
    "gravity_wgs84",
    "imlay_added_mass",
    "imlay_factors",
    "interp_clamped",
    "lift_drag_coefficients",
    "lift_drag_force",
    "linear_damping_submerged",
    "matmul",
    "matvec",
    "restoring_forces",
    "rigid_body_coriolis_co",
    "rigid_body_mass_co",
    "rzyx",
    "smtrx",
    "solve_linear",
    "spheroid_inertia",
    "spheroid_mass",
]

# --- Circular-cylinder cross-flow drag data (MSS HYDRO/cylinderDrag.m, M. Seidl, 2025) -----------
# Two-dimensional drag coefficient of an infinite circular cylinder against Reynolds number
# (subcritical plateau, drag crisis near Re = 3e5 to 6e5, supercritical recovery).
CYLINDER_REYNOLDS = np.array(
    [
        10211.0405297256,
        15543.5423211490,
        24434.8681540938,
        35719.8807222993,
        60880.7508493947,
        86174.7436190610,
        118086.431856986,
        149262.255516420,
        214708.876786124,
        230940.445891927,
        271581.385758833,
        297098.185911873,
        325252.018159382,
        361942.848517458,
        409798.156149477,
        475302.392082697,
        524734.960427919,
        578921.928291835,
        638292.879987135,
        744046.366191920,
        853237.628592033,
        1068685.70450627,
        1393381.37138896,
        1831850.38455424,
        2258395.50114555,
        2899011.91287642,
        3663279.03082383,
        4937305.49552761,
    ]
)
CYLINDER_CD = np.array(
    [
        1.20769,
        1.20369,
        1.20823,
        1.21060,
        1.21093,
        1.20901,
        1.21134,
        1.21148,
        1.21171,
        1.20109,
        1.16918,
        1.11163,
        1.00926,
        0.89411,
        0.70855,
        0.53155,
        0.40785,
        0.32683,
        0.28422,
        0.29711,
        0.32280,
        0.38909,
        0.47033,
        0.53878,
        0.58372,
        0.62868,
        0.64803,
        0.67808,
    ]
)
# Finite-length (aspect ratio L/B) reduction factor kappa, sub- and supercritical flow.
KAPPA_ASPECT_RATIO = np.array([2.0, 5.0, 10.0, 20.0, 40.0, 50.0, 100.0])
KAPPA_SUBCRITICAL = np.array([0.58, 0.62, 0.68, 0.74, 0.82, 0.87, 0.98])
KAPPA_SUPERCRITICAL = np.array([0.80, 0.80, 0.82, 0.90, 0.98, 0.99, 1.00])
REYNOLDS_CRITICAL = 2.0e5
"""Reynolds number below which the subcritical kappa table applies (cylinderDrag.m)."""
INVERSE_KINEMATIC_VISCOSITY_S_M2 = 1.0e6
"""1 / nu_water: cylinderDrag.m writes Re = U_cf * L * 1e6 (length L of the vehicle)."""


@register_jitable
def smtrx(a: np.ndarray) -> np.ndarray:
    """Cross-product (skew-symmetric) matrix S(a), S(a) b = a x b (MSS Smtrx.m)."""
    S = np.zeros((3, 3))
    S[0, 1] = -a[2]
    S[0, 2] = a[1]
    S[1, 0] = a[2]
    S[1, 2] = -a[0]
    S[2, 0] = -a[1]
    S[2, 1] = a[0]
    return S


@register_jitable
def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Matrix product A B by explicit loops (small matrices: no BLAS call overhead when compiled)."""
    n, k = A.shape
    m = B.shape[1]
    out = np.zeros((n, m))
    for i in range(n):
        for j in range(m):
            acc = 0.0
            for s in range(k):
                acc += A[i, s] * B[s, j]
            out[i, j] = acc
    return out


@register_jitable
def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Matrix-vector product A x by explicit loops."""
    n, k = A.shape
    out = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for s in range(k):
            acc += A[i, s] * x[s]
        out[i] = acc
    return out


@register_jitable
def solve_linear(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A x = b by Gaussian elimination with partial pivoting (small dense systems)."""
    n = b.shape[0]
    M = A.copy()
    x = b.copy()
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(M[r, c]) > abs(M[piv, c]):
                piv = r
        if piv != c:
            for j in range(n):
                M[c, j], M[piv, j] = M[piv, j], M[c, j]
            x[c], x[piv] = x[piv], x[c]
        for r in range(c + 1, n):
            f = M[r, c] / M[c, c]
            for j in range(c, n):
                M[r, j] -= f * M[c, j]
            x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        acc = x[c]
        for j in range(c + 1, n):
            acc -= M[c, j] * x[j]
        x[c] = acc / M[c, c]
    return x


@register_jitable
def gravity_wgs84(mu: float) -> float:
    """Acceleration of gravity [m/s^2] at geodetic latitude mu [rad], WGS-84 (Somigliana) formula.

    g = 9.7803253359 (1 + 0.0019318504 sin^2 mu) / sqrt(1 - 0.006694384442 sin^2 mu)
    (MSS INS/functions/gravity.m).
    """
    s2 = math.sin(mu) ** 2
    return 9.7803253359 * (1.0 + 0.001931850400 * s2) / math.sqrt(1.0 - 0.006694384442 * s2)


@register_jitable
def spheroid_mass(rho: float, a: float, b: float) -> float:
    """Mass of a neutrally buoyant prolate spheroid, m = 4/3 pi rho a b^2 (semi-axes a > b)."""
    return 4.0 / 3.0 * math.pi * rho * a * b * b


@register_jitable
def spheroid_inertia(m: float, a: float, b: float) -> tuple[float, float, float]:
    """Principal moments of inertia of a solid prolate spheroid about its CG (MSS spheroid.m).

    Ix = 2/5 m b^2, Iy = Iz = 1/5 m (a^2 + b^2).
    """
    Ix = 2.0 / 5.0 * m * b * b
    Iy = 1.0 / 5.0 * m * (a * a + b * b)
    return Ix, Iy, Iy


@register_jitable
def _congruence_h(A: np.ndarray, r: np.ndarray) -> np.ndarray:
    """H(r)^T A H(r) with H(r) = [[I, S(r)^T], [0, I]] (MSS Hmtrx.m)."""
    H = np.eye(6)
    H[0:3, 3:6] = smtrx(r).T
    return matmul(matmul(H.T.copy(), A), H)


@register_jitable
def rigid_body_mass_co(m: float, Ix: float, Iy: float, Iz: float, r_g: np.ndarray) -> np.ndarray:
    """Rigid-body mass matrix M_RB about the CO, M_RB = H^T(r_g) diag(m, m, m, Ix, Iy, Iz) H(r_g).

    MSS spheroid.m (principal axes at the CG, moved to the CO).
    """
    M = np.zeros((6, 6))
    M[0, 0] = m
    M[1, 1] = m
    M[2, 2] = m
    M[3, 3] = Ix
    M[4, 4] = Iy
    M[5, 5] = Iz
    return _congruence_h(M, r_g)


@register_jitable
def rigid_body_coriolis_co(m: float, Ix: float, Iy: float, Iz: float, r_g: np.ndarray, nu2: np.ndarray) -> np.ndarray:
    """Rigid-body Coriolis matrix about the CO (velocity-independent form, MSS spheroid.m).

    C_RB = H^T(r_g) [[m S(nu2), 0], [0, -S(I_g nu2)]] H(r_g), nu2 = (p, q, r).
    Skew-symmetric for every nu2.
    """
    C = np.zeros((6, 6))
    C[0:3, 0:3] = m * smtrx(nu2)
    Ig_nu2 = np.array([Ix * nu2[0], Iy * nu2[1], Iz * nu2[2]])
    C[3:6, 3:6] = -smtrx(Ig_nu2)
    return _congruence_h(C, r_g)


@register_jitable
def imlay_factors(a: float, b: float) -> tuple[float, float, float]:
    """Lamb's k-factors (k1, k2, k') of a prolate spheroid with semi-axes a > b (Imlay 1961).

    e = sqrt(1 - (b/a)^2),
    alpha_0 = 2 (1 - e^2)/e^3 (1/2 ln((1+e)/(1-e)) - e),
    beta_0 = 1/e^2 - (1 - e^2)/(2 e^3) ln((1+e)/(1-e)),
    k1 = alpha_0/(2 - alpha_0), k2 = beta_0/(2 - beta_0),
    k' = e^4 (beta_0 - alpha_0) / ((2 - e^2)(2 e^2 - (2 - e^2)(beta_0 - alpha_0)))
    ("Imlay's formulas", Fossen's handbook; MSS imlay61.m).
    """
    e = math.sqrt(1.0 - (b / a) ** 2)
    log_term = math.log((1.0 + e) / (1.0 - e))
    alpha_0 = (2.0 * (1.0 - e * e) / e**3) * (0.5 * log_term - e)
    beta_0 = 1.0 / e**2 - (1.0 - e * e) / (2.0 * e**3) * log_term
    k1 = alpha_0 / (2.0 - alpha_0)
    k2 = beta_0 / (2.0 - beta_0)
    d = beta_0 - alpha_0
    k_prime = e**4 * d / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * d))
    return k1, k2, k_prime


@register_jitable
def imlay_added_mass(rho: float, a: float, b: float, r44: float) -> np.ndarray:
    """Added-mass matrix of a prolate spheroid, M_A = diag(m k1, m k2, m k2, r44 Ix, k' Iy, k' Iy).

    m, Ix, Iy are the spheroid's mass and moments for density ``rho``; r44 sets the roll added
    inertia as a fraction of Ix (MSS imlay61.m).
    """
    m = spheroid_mass(rho, a, b)
    Ix, Iy, _ = spheroid_inertia(m, a, b)
    k1, k2, k_prime = imlay_factors(a, b)
    MA = np.zeros((6, 6))
    MA[0, 0] = m * k1
    MA[1, 1] = m * k2
    MA[2, 2] = m * k2
    MA[3, 3] = r44 * Ix
    MA[4, 4] = k_prime * Iy
    MA[5, 5] = k_prime * Iy
    return MA


@register_jitable
def coriolis_from_mass(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Coriolis-centripetal matrix of a 6x6 mass matrix (MSS m2c.m).

    With M symmetrised, [a1; a2] = M nu:  C = [[0, -S(a1)], [-S(a1), -S(a2)]].  Skew-symmetric.
    """
    Ms = 0.5 * (M + M.T)
    a = matvec(Ms, nu)
    S1 = smtrx(a[0:3])
    C = np.zeros((6, 6))
    C[0:3, 3:6] = -S1
    C[3:6, 0:3] = -S1
    C[3:6, 3:6] = -smtrx(a[3:6])
    return C


@register_jitable
def linear_damping_submerged(
    M: np.ndarray, T1: float, T2: float, T6: float, zeta4: float, zeta5: float, W: float, BG_z: float
) -> np.ndarray:
    """Diagonal linear damping of a submerged vehicle from time constants and damping ratios.

    D = diag(M11/T1, M22/T2, M33/T3, 2 zeta4 w4 M44, 2 zeta5 w5 M55, M66/T6), T3 = T2,
    w_i = sqrt(W BG_z / M_ii) (i = 4, 5), BG_z = z_g - z_b (MSS Dmtrx.m, submerged branch).
    """
    w4 = math.sqrt(W * BG_z / M[3, 3])
    w5 = math.sqrt(W * BG_z / M[4, 4])
    D = np.zeros((6, 6))
    D[0, 0] = M[0, 0] / T1
    D[1, 1] = M[1, 1] / T2
    D[2, 2] = M[2, 2] / T2
    D[3, 3] = M[3, 3] * 2.0 * zeta4 * w4
    D[4, 4] = M[4, 4] * 2.0 * zeta5 * w5
    D[5, 5] = M[5, 5] / T6
    return D


@register_jitable
def lift_drag_coefficients(span: float, S: float, CD_0: float, alpha: float, e: float) -> tuple[float, float]:
    """Lift and drag coefficients of a low-aspect-ratio lifting body (MSS coeffLiftDrag.m, sigma = 0).

    AR = span^2 / S, CL_alpha = pi AR / (1 + sqrt(1 + (AR/2)^2)) (Helmbold), CL = CL_alpha alpha,
    CD = CD_0 + CL^2 / (pi e AR) (e: Oswald efficiency).
    """
    AR = span * span / S
    CL_alpha = math.pi * AR / (1.0 + math.sqrt(1.0 + (AR / 2.0) ** 2))
    CL = CL_alpha * alpha
    CD = CD_0 + CL * CL / (math.pi * e * AR)
    return CL, CD


@register_jitable
def lift_drag_force(rho: float, span: float, S: float, CD_0: float, e: float, alpha: float, U_r: float) -> np.ndarray:
    """Hull lift and drag in BODY (MSS forceLiftDrag.m): drag along, lift across the flow.

    F_D = 1/2 rho U_r^2 S CD, F_L = 1/2 rho U_r^2 S CL;
    tau = [-cos(alpha) F_D + sin(alpha) F_L, 0, -sin(alpha) F_D - cos(alpha) F_L, 0, 0, 0].
    """
    CL, CD = lift_drag_coefficients(span, S, CD_0, alpha, e)
    F_drag = 0.5 * rho * U_r * U_r * S * CD
    F_lift = 0.5 * rho * U_r * U_r * S * CL
    tau = np.zeros(6)
    tau[0] = math.cos(alpha) * (-F_drag) - math.sin(alpha) * (-F_lift)
    tau[2] = math.sin(alpha) * (-F_drag) + math.cos(alpha) * (-F_lift)
    return tau


@register_jitable
def interp_clamped(x: float, xp: np.ndarray, fp: np.ndarray) -> float:
    """Piecewise-linear interpolation of the table (xp ascending, fp), clamped outside [xp0, xp-1]."""
    n = xp.shape[0]
    if x <= xp[0]:
        return float(fp[0])
    if x >= xp[n - 1]:
        return float(fp[n - 1])
    j = 0
    while xp[j + 1] < x:
        j += 1
    return float(fp[j] + (x - xp[j]) * ((fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])))


@register_jitable
def cylinder_drag_2d(L: float, B: float, v_r: float, w_r: float) -> float:
    """Sectional cross-flow drag coefficient Cd_2D = Cd(Re) kappa(L/B) (MSS HYDRO/cylinderDrag.m).

    Re = sqrt(v_r^2 + w_r^2) L / nu_water (nu_water = 1e-6 m^2/s; MSS uses the vehicle length L as
    the Reynolds length). Cd(Re) from :data:`CYLINDER_CD`, kappa from the subcritical table when
    Re < :data:`REYNOLDS_CRITICAL`, else the supercritical one; both clamped at the table ends.
    """
    U_cf = math.sqrt(v_r * v_r + w_r * w_r)
    Re = U_cf * L * INVERSE_KINEMATIC_VISCOSITY_S_M2
    Cd = interp_clamped(Re, CYLINDER_REYNOLDS, CYLINDER_CD)
    if Re < REYNOLDS_CRITICAL:
        kappa = interp_clamped(L / B, KAPPA_ASPECT_RATIO, KAPPA_SUBCRITICAL)
    else:
        kappa = interp_clamped(L / B, KAPPA_ASPECT_RATIO, KAPPA_SUPERCRITICAL)
    return Cd * kappa


@register_jitable
def cross_flow_drag(rho: float, L: float, T: float, Cd_2D: float, nu_r: np.ndarray, n_strips: int) -> np.ndarray:
    """Strip-theory cross-flow drag (MSS crossFlowDrag.m): n_strips + 1 nodes x_k on [-L/2, L/2].

    Each node weighs dx = L/n_strips; with U_h = |v_r + x r|(v_r + x r), U_v = |w_r + x q|(w_r + x q):
    Y = -sum 1/2 rho T Cd_2D U_h dx, Z = -sum ... U_v dx, M = -sum ... x U_v dx, N = -sum ... x U_h dx.
    (MSS's signs: the pitch moment of the heave forces is taken as -x U_v, with U_v built from
    w_r + x q.)  The last node is clipped to L/2 as Octave's range does.
    """
    dx = L / n_strips
    v_r = nu_r[1]
    w_r = nu_r[2]
    q = nu_r[4]
    r = nu_r[5]
    Yh = 0.0
    Zh = 0.0
    Mh = 0.0
    Nh = 0.0
    for k in range(n_strips + 1):
        xL = min(-L / 2.0 + k * dx, L / 2.0)
        a = v_r + xL * r
        b = w_r + xL * q
        U_h = abs(a) * a
        U_v = abs(b) * b
        Yh = Yh - 0.5 * rho * T * Cd_2D * U_h * dx
        Zh = Zh - 0.5 * rho * T * Cd_2D * U_v * dx
        Mh = Mh - 0.5 * rho * T * Cd_2D * xL * U_v * dx
        Nh = Nh - 0.5 * rho * T * Cd_2D * xL * U_h * dx
    tau = np.zeros(6)
    tau[1] = Yh
    tau[2] = Zh
    tau[4] = Mh
    tau[5] = Nh
    return tau


@register_jitable
def restoring_forces(W: float, B: float, R: np.ndarray, r_g: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    """Gravity and buoyancy g(eta) from the rotation matrix R = R_b^n (MSS gRvect.m).

    g = [-(W-B) R31, -(W-B) R32, -(W-B) R33,
         -(y_g W - y_b B) R33 + (z_g W - z_b B) R32,
         -(z_g W - z_b B) R31 + (x_g W - x_b B) R33,
         -(x_g W - x_b B) R32 + (y_g W - y_b B) R31].
    """
    gx = r_g[0] * W - r_b[0] * B
    gy = r_g[1] * W - r_b[1] * B
    gz = r_g[2] * W - r_b[2] * B
    g = np.zeros(6)
    g[0] = -(W - B) * R[2, 0]
    g[1] = -(W - B) * R[2, 1]
    g[2] = -(W - B) * R[2, 2]
    g[3] = -gy * R[2, 2] + gz * R[2, 1]
    g[4] = -gz * R[2, 0] + gx * R[2, 2]
    g[5] = -gx * R[2, 1] + gy * R[2, 0]
    return g


@register_jitable
def rzyx(phi: float, theta: float, psi: float) -> np.ndarray:
    """J1(eta2) = Rzyx(phi, theta, psi) of paper eq. (3) as a (3, 3) array (MSS Rzyx.m).

    The rows come from the one source of eq. (3), :func:`auvtrack.models.kinematics.J1_rows`.
    """
    r0, r1, r2 = J1_rows(phi, theta, psi)
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = r0
    R[1, 0], R[1, 1], R[1, 2] = r1
    R[2, 0], R[2, 1], R[2, 2] = r2
    return R

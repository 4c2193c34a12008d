"""``alos3d`` gains for another vehicle by a stated rule from MSS's REMUS 100 gains (issue #14).

The rule (fixed before any NPS AUV II run was measured; ``control/data/alos3d_npsauv.toml`` holds its
numbers, ``tests/unit/test_alos3d_helix.py`` recomputes them):

* Guidance, LOS observers, yaw-rate limit, the sliding-mode bandwidths (``lambda``, ``phi_b``, ``k_sigma``,
  ``k_d``) and the pitch loop's designed ``w``, ``zeta`` and integral ratio: MSS's numbers unchanged (the
  same closed-loop bandwidths and damping).
* Both vehicles are described by their **design models** (model (6) fitted by ``auvtrack design-model``
  to their full plants: ``remus100-design``, ``nps-auv-ii-design``, each in its default water) at their
  reference speeds (REMUS 100: 1.5 m/s, its helix; NPS AUV II: 1.432 m/s, the Sec. IV helix).
* Heading (integral SMC on a first-order Nomoto model ``T r_dot + r = K delta``): MSS sets K = 0.25 1/s,
  T = 1 s for the REMUS by hand.  The NPS values are MSS's scaled by the ratio of the two vehicles'
  linear Nomoto parameters (sway-yaw subsystem of (6b), (6f) linearised at u = U, v = r = 0:
  ``K = -b a11 / det A``, ``T = -tr A / det A + 1 / a11``), so that the NPS model stands to the NPS as MSS's
  stands to the REMUS (inertia and rudder effectiveness, with sign: the NPS rudder turns the other way).
* Pitch (PID on the stern plane, ``Kp = m w^2``, ``Kd = 2 zeta w m``, ``Ki = Kp w / 10``): MSS puts the PID
  output on the fin as an angle, so its loop's real gain is ``Kp b`` with ``b`` the pitch moment per radian
  of the fin command.  Keeping the REMUS loop's ``Kp b / M55`` gives the NPS design inertia
  ``m = M55_NPS b_REMUS / b_NPS`` (M55 = Iy - M_qdot, b = U^2 (M_ds - 2 M_db): the bow planes at -stern);
  the stern-plane sign makes ``sign * b > 0`` (a positive PID output pitches the nose up), as MSS's -1 does
  for the REMUS.
* Actuators: the NPS full plant's fin limit and shaft limit; the shaft command of the file is the full
  plant's trim on the Sec. IV helix (the helix runs take their own trim, :mod:`.path_following_helix`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..control.alos3d_controller import Alos3dConfig
from ..models.paper import paper_params
from ..vehicles import load_environment, load_vehicle

__all__ = ["nomoto_first_order", "pitch_loop_data", "scaled_alos3d_values"]

REMUS_DESIGN, REMUS_SPEED_M_S = "remus100-design", 1.5
NPS_DESIGN, NPS_SPEED_M_S = "nps-auv-ii-design", 1.432


def _params(name: str) -> Any:
    v = load_vehicle(name)
    return paper_params(v, load_environment(v.default_environment or "mss"))


def nomoto_first_order(P: Any, U: float) -> tuple[float, float]:
    """(K [1/s], T [s]) of the linear sway-yaw subsystem of (6b), (6f) at surge speed U (see module docstring)."""
    msw, iz = P.m - P.r3_Yvdot, P.Iz - P.r5_Nrdot
    A = np.array([[P.r2_Yv * U / msw, (P.r3_Yr - P.m) * U / msw], [P.r3_Nv * U / iz, P.r4_Nr * U / iz]])
    b = U * U * P.r3_Ndr / iz
    det, tr = float(np.linalg.det(A)), float(np.trace(A))
    a11 = float(A[0, 0])
    return -b * a11 / det, -tr / det + 1.0 / a11


def pitch_loop_data(P: Any, U: float) -> tuple[float, float]:
    """(M55 = Iy - M_qdot [kg m^2], b = U^2 (M_ds - 2 M_db) [N m / rad]) of (6e)."""
    return P.Iy - P.r5_Mqdot, U * U * (P.r3_Mds - 2.0 * P.r3_Mdb)


def scaled_alos3d_values(mss: Alos3dConfig) -> dict[str, float]:
    """The NPS AUV II values of the rule (keys: ``Alos3dConfig`` fields that change)."""
    pr, pn = _params(REMUS_DESIGN), _params(NPS_DESIGN)
    kr, tr = nomoto_first_order(pr, REMUS_SPEED_M_S)
    kn, tn = nomoto_first_order(pn, NPS_SPEED_M_S)
    _, br = pitch_loop_data(pr, REMUS_SPEED_M_S)
    m55n, bn = pitch_loop_data(pn, NPS_SPEED_M_S)
    if not (mss.stern_plane_sign * br > 0.0):
        raise ValueError("the MSS stern-plane sign does not pitch the REMUS design model nose up")
    return dict(
        k_nomoto=mss.k_nomoto * kn / kr,
        t_nomoto_s=mss.t_nomoto_s * tn / tr,
        pitch_inertia_kg_m2=m55n * abs(br) / abs(bn),
        stern_plane_sign=math.copysign(1.0, bn),
    )

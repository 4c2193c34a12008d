"""Names of the nondimensional hydrodynamic coefficients auvtrack knows.

The set is the Healey & Lienard (1993) NPS AUV II coefficient list as named in
Fossen's MSS ``npsauv.m``, plus ``Xuu`` (= -Cd0, the paper's surge drag term).
A vehicle file may hold any subset; each model states which it requires.
"""

from __future__ import annotations

__all__ = ["KNOWN_COEFFICIENTS", "PAPER_MODEL_COEFFICIENTS", "HYDRODYNAMIC_NAMES"]

# Coefficients used by the paper's simplified model (6).
PAPER_MODEL_COEFFICIENTS: tuple[str, ...] = (
    "Xudot", "Xwq", "Xvr", "Xuu", "Xvv",
    "Yvdot", "Yr", "Ywp", "Yv",
    "Zwdot", "Zq", "Zvp", "Zw",
    "Kpdot", "Kqr", "Kp",
    "Mqdot", "Mpr", "Muq", "Muw", "Mds", "Mdb",
    "Nrdot", "Npq", "Nv", "Nr", "Ndr",
)

# Full Healey & Lienard set (MSS npsauv.m names; "db2" coefficients are per bow plane,
# stored here without the "2": Mdb == npsauv.m Mdb2, and so on).
HYDRODYNAMIC_NAMES: tuple[str, ...] = (
    # X
    "Xpp", "Xqq", "Xrr", "Xpr", "Xudot", "Xwq", "Xvp", "Xvr", "Xqds", "Xqdb", "Xrdr",
    "Xvv", "Xww", "Xvdr", "Xwds", "Xwdb", "Xdsds", "Xdrdr", "Xqdsn", "Xwdsn", "Xdsdsn", "Xuu",
    # Y
    "Ypdot", "Yrdot", "Ypq", "Yqr", "Yvdot", "Yp", "Yr", "Yvq", "Ywp", "Ywr", "Yv", "Yvw", "Ydr",
    # Z
    "Zqdot", "Zpp", "Zpr", "Zrr", "Zwdot", "Zq", "Zvp", "Zvr", "Zw", "Zvv", "Zds", "Zdb",
    "Zqn", "Zwn", "Zdsn",
    # K
    "Kpdot", "Krdot", "Kpq", "Kqr", "Kvdot", "Kp", "Kr", "Kvq", "Kwp", "Kwr", "Kv", "Kvw",
    "Kdb", "Kpn", "Kprop",
    # M
    "Mqdot", "Mpp", "Mpr", "Mrr", "Mwdot", "Muq", "Mvp", "Mvr", "Muw", "Mvv", "Mds", "Mdb",
    "Mqn", "Mwn", "Mdsn",
    # N
    "Npdot", "Nrdot", "Npq", "Nqr", "Nvdot", "Np", "Nr", "Nvq", "Nwp", "Nwr", "Nv", "Nvw",
    "Ndr", "Nprop",
)

KNOWN_COEFFICIENTS = frozenset(HYDRODYNAMIC_NAMES)
assert set(PAPER_MODEL_COEFFICIENTS) <= KNOWN_COEFFICIENTS

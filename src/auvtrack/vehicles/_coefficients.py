"""Deprecated location: use :mod:`auvtrack.vehicles.coefficients` (kept while branches merge)."""

from .coefficients import HYDRODYNAMIC_NAMES, KNOWN_COEFFICIENTS, PAPER_MODEL_COEFFICIENTS

__all__ = ["KNOWN_COEFFICIENTS", "PAPER_MODEL_COEFFICIENTS", "HYDRODYNAMIC_NAMES"]

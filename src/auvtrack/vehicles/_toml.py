"""Deprecated location: the strict TOML helpers are :mod:`auvtrack.config` (kept while branches merge)."""

from ..config import TableReader, read_toml

__all__ = ["read_toml", "TableReader"]

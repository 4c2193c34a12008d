"""Atomic file writing for the presentation layer (re-exported from ``auvtrack._io``)."""

from .._io import atomic_write, atomic_write_bytes, atomic_write_text

__all__ = ["atomic_write", "atomic_write_text", "atomic_write_bytes"]

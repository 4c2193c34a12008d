"""Strict TOML reading helpers shared by every loader (vehicles, gains, scenarios, campaigns).

Only loaders read files.  Every problem becomes a ``auvtrack.errors.ConfigError``
that names the file, the table, the key and what was expected.
"""

from __future__ import annotations

import builtins
import math
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .errors import ConfigError

__all__ = ["read_toml", "TableReader"]


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file, turning I/O and syntax problems into ``ConfigError``."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, expected a TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{path}: not UTF-8 text (byte {exc.start}: {exc.object[exc.start : exc.start + 1]!r}); "
            "TOML files must be UTF-8, re-save it as UTF-8"
        ) from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from None


class TableReader:
    """Typed, strict access to one TOML table.

    Parameters
    ----------
    data : mapping
        The table's contents.
    where : str
        Human-readable location, e.g. ``"vehicle.toml [rigid_body]"``.
    """

    def __init__(self, data: Any, where: str):
        if not isinstance(data, Mapping):
            raise ConfigError(f"{where}: expected a table, got {type(data).__name__}")
        self.data = dict(data)
        self.where = where
        self._used: set[str] = set()

    def _missing(self, key: str, expected: str) -> ConfigError:
        return ConfigError(f"{self.where}: missing key '{key}' (expected {expected})")

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self._missing(key, "a value")
            return default
        return self.data[key]

    def float(
        self,
        key: str,
        default: Any = ...,
        *,
        positive: bool = False,
        nonnegative: bool = False,
        lo: float | None = None,
        hi: float | None = None,
        unit: str = "",
    ) -> float:
        """A finite real number, optionally range-checked."""
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self._missing(key, f"a number{' in ' + unit if unit else ''}")
            return default
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(
                f"{self.where}: key '{key}' must be a number{' in ' + unit if unit else ''}, got {value!r}"
            )
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{self.where}: key '{key}' must be finite, got {value!r}")
        if positive and value <= 0.0:
            raise ConfigError(f"{self.where}: key '{key}' must be > 0{' ' + unit if unit else ''}, got {value!r}")
        if nonnegative and value < 0.0:
            raise ConfigError(f"{self.where}: key '{key}' must be >= 0, got {value!r}")
        if lo is not None and value < lo:
            raise ConfigError(f"{self.where}: key '{key}' = {value!r} is below the minimum {lo!r}")
        if hi is not None and value > hi:
            raise ConfigError(f"{self.where}: key '{key}' = {value!r} is above the maximum {hi!r}")
        return value

    def int(self, key: str, default: Any = ..., *, lo: int | None = None, hi: int | None = None) -> int:
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self._missing(key, "an integer")
            return default
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{self.where}: key '{key}' must be an integer, got {value!r}")
        if lo is not None and value < lo:
            raise ConfigError(f"{self.where}: key '{key}' = {value} is below the minimum {lo}")
        if hi is not None and value > hi:
            raise ConfigError(f"{self.where}: key '{key}' = {value} is above the maximum {hi}")
        return value

    def str(self, key: str, default: Any = ..., *, choices: Iterable[str] | None = None) -> str:
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self._missing(key, "a string" + (f" (one of {sorted(choices)})" if choices else ""))
            return default
        value = self.data[key]
        if not isinstance(value, str):
            raise ConfigError(f"{self.where}: key '{key}' must be a string, got {value!r}")
        if choices is not None and value not in choices:
            raise ConfigError(f"{self.where}: key '{key}' = {value!r} is not one of {sorted(choices)}")
        return value

    def bool(self, key: builtins.str, default: Any = ...) -> builtins.bool:
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self._missing(key, "true or false")
            return default
        value = self.data[key]
        if not isinstance(value, bool):
            raise ConfigError(f"{self.where}: key '{key}' must be true or false, got {value!r}")
        return value

    def vector(
        self, key: builtins.str, length: builtins.int, default: Any = ..., *, unit: builtins.str = ""
    ) -> tuple[builtins.float, ...]:
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self._missing(key, f"a list of {length} numbers{' in ' + unit if unit else ''}")
            return default
        value = self.data[key]
        if (
            not isinstance(value, list)
            or len(value) != length
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
        ):
            raise ConfigError(f"{self.where}: key '{key}' must be a list of {length} numbers, got {value!r}")
        out = tuple(float(v) for v in value)
        if not all(math.isfinite(v) for v in out):
            raise ConfigError(f"{self.where}: key '{key}' must be finite, got {value!r}")
        return out

    def table(self, key: builtins.str, default: Any = ...) -> TableReader:
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self._missing(key, "a table")
            return TableReader({}, f"{self.where} [{key}]") if default is None else default
        return TableReader(self.data[key], f"{self.where} [{key}]")

    def finish(self, allowed_extra: Iterable[builtins.str] = ()) -> None:
        """Reject any key that was not read (and is not in ``allowed_extra``)."""
        allowed = self._used | set(allowed_extra)
        unknown = sorted(set(self.data) - allowed)
        if unknown:
            raise ConfigError(f"{self.where}: unknown key '{unknown[0]}'; allowed: {', '.join(sorted(allowed))}")

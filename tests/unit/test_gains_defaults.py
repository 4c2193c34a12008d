"""Defaults live only in the shipped TOML files: the dataclass defaults equal what the loaders read."""

from __future__ import annotations

import dataclasses

from auvtrack.control.gains import BacksteppingGains, load_gains
from auvtrack.control.pid_los import PidLosGains, load_pid_los_gains


def _numbers(obj):
    return {k: v for k, v in dataclasses.asdict(obj).items() if k != "source"}


def test_backstepping_defaults_are_the_shipped_file():
    assert _numbers(BacksteppingGains()) == _numbers(load_gains())


def test_pid_los_defaults_are_the_shipped_file():
    assert _numbers(PidLosGains()) == _numbers(load_pid_los_gains())

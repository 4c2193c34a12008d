"""Singularity handling of the Euler kinematics J2 (eq. (5))."""

import math

import numpy as np
import pytest

from auvtrack.errors import ControlError
from auvtrack.models import kinematics as K


def test_J2_raises_near_90_deg_with_actionable_message():
    with pytest.raises(ControlError, match=r"89\.900 deg .*90 deg"):
        K.J2((0.0, math.radians(89.9), 0.0))
    with pytest.raises(ControlError):
        K.J2_inverse((0.0, -math.radians(89.0), 0.0))


def test_margin_is_configurable():
    K.J2((0.0, math.radians(89.0), 0.0), margin_rad=math.radians(0.5))
    with pytest.raises(ControlError):
        K.J2((0.0, math.radians(80.0), 0.0), margin_rad=math.radians(15.0))


def test_zero_quaternion_is_rejected():
    with pytest.raises(ValueError):
        K.normalize_quaternion(np.zeros(4))

"""``Remus100Params`` is built from ``FossenMatrixVehicle`` by field name (issue #11 item 2): one list."""

import dataclasses
import math

import pytest

from auvtrack.models.remus100 import Remus100Params, remus100_params
from auvtrack.vehicles import load_fossen_matrix_vehicle
from auvtrack.vehicles.fossen_matrix import KERNEL_FIELDS, FossenMatrixVehicle

TEXT_FIELDS = {"name", "description", "source", "sources", "path"}


def test_record_fields_are_the_numeric_dataclass_fields_in_si():
    numeric = [f.name for f in dataclasses.fields(FossenMatrixVehicle) if f.name not in TEXT_FIELDS]
    expected = [n.replace("_deg", "_rad") if n.endswith("_deg") else n for n in numeric]
    assert list(Remus100Params._fields) == list(KERNEL_FIELDS) == expected
    assert len(expected) == 39


def test_record_values_are_the_vehicle_values():
    v = load_fossen_matrix_vehicle()
    p = remus100_params(v)
    assert p.latitude_rad == math.radians(v.latitude_deg) and p.max_fin_rad == math.radians(v.max_fin_deg)
    assert p.cross_flow_strips == float(v.cross_flow_strips) and isinstance(p.cross_flow_strips, float)
    for f in dataclasses.fields(FossenMatrixVehicle):
        if f.name not in TEXT_FIELDS and not f.name.endswith("_deg"):
            assert getattr(p, f.name) == getattr(v, f.name)
    changed = remus100_params(dataclasses.replace(v, rudder_area=2.0 * v.rudder_area))
    assert changed.rudder_area == 2.0 * p.rudder_area and changed._replace(rudder_area=p.rudder_area) == p


def test_a_record_is_a_named_tuple_of_floats():
    p = remus100_params(load_fossen_matrix_vehicle())
    assert isinstance(p, tuple) and all(type(x) is float for x in p)
    with pytest.raises(TypeError):
        Remus100Params(*p[:-1])

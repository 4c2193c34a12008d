"""Controllers: the backstepping tracking law of Sec. III (its gains and parameter set) and the PID/LOS baseline."""

from ..kernel_cache import refresh_kernel_cache
from .backstepping import VARIANTS, BacksteppingController, backstepping_law, variant_code
from .gains import BacksteppingGains, BacksteppingGainsRecord, gains_record, load_gains
from .names import BACKSTEPPING_NAMES, CONTROLLER_NAMES, check_controller_name
from .perturb import ParameterError, perturb_vehicle
from .pid_los import PidLosController, PidLosGains, load_pid_los_gains

__all__ = [
    "VARIANTS",
    "BacksteppingController",
    "backstepping_law",
    "variant_code",
    "BacksteppingGains",
    "BacksteppingGainsRecord",
    "load_gains",
    "gains_record",
    "ParameterError",
    "perturb_vehicle",
    "CONTROLLER_NAMES",
    "BACKSTEPPING_NAMES",
    "check_controller_name",
    "PidLosController",
    "PidLosGains",
    "load_pid_los_gains",
]

refresh_kernel_cache()  # kernels compile lazily: this runs before any is loaded from the numba cache

"""quadsym: a backstepping-designed PID position controller for quadrotors, from
symbolic derivation to verified flight code.

Implements and checks Kartal, Kolaric, Lopez, Dogan, Lewis, "Backstepping
approach for design of PID controller with guaranteed performance for
micro-air UAV", Control Theory and Technology 18(1):4-18, 2020.

Importing quadsym is cheap: CasADi is imported when a symbolic Function is
first built, SymPy only by ``quadsym.derivations``.
"""

from quadsym.common.version import __version__
from quadsym.laws.backstepping import backstepping_function
from quadsym.design.design_file import design_from_mapping, load_design
from quadsym.common.errors import DesignFileError, ParameterError, QuadsymError, UnknownPresetError
from quadsym.design.gains import AxisGains, DesignGains, design_gains, designed_roots
from quadsym.laws.model import model_functions
from quadsym.design.params import AXES, STANDARD_GRAVITY, AxisDesign, Design, Vehicle, default_lam
from quadsym.laws.pid import integrator_initial_condition, pid_function
from quadsym.design.presets import preset, preset_names
from quadsym.laws.tracker_params import tracker_parameters
from quadsym.controller.controller import Controller
from quadsym.controller.c_controller import CController
from quadsym.controller.types import Command, Flags, Setpoint, State


__all__ = [
    "__version__",
    "AXES",
    "STANDARD_GRAVITY",
    "AxisDesign",
    "AxisGains",
    "CController",
    "Command",
    "Controller",
    "Design",
    "DesignFileError",
    "DesignGains",
    "Flags",
    "ParameterError",
    "QuadsymError",
    "Setpoint",
    "State",
    "UnknownPresetError",
    "Vehicle",
    "backstepping_function",
    "default_lam",
    "design_from_mapping",
    "design_gains",
    "designed_roots",
    "integrator_initial_condition",
    "load_design",
    "model_functions",
    "pid_function",
    "preset",
    "preset_names",
    "tracker_parameters",
]

"""quadsym: a backstepping-designed PID position controller for quadrotors, from
symbolic derivation to verified flight code.

Implements and checks Kartal, Kolaric, Lopez, Dogan, Lewis, "Backstepping
approach for design of PID controller with guaranteed performance for
micro-air UAV", Control Theory and Technology 18(1):4-18, 2020.

Importing quadsym is cheap: CasADi is imported when a symbolic Function is
first built, SymPy only by ``quadsym.derivations``. The names of :data:`_LAZY`
(``quadsym.simulate``, ``quadsym.Faults``, ``quadsym.certify`` ...) and the rooms
(``quadsym.sim``, ``quadsym.missions`` ...) are imported when first used.
"""

from quadsym.common.version import __version__
from quadsym.laws.backstepping import backstepping_function
from quadsym.design.design_file import design_from_mapping, design_to_toml, load_design
from quadsym.design.inner import InnerAxis, InnerModel
from quadsym.common.errors import DesignFileError, ParameterError, QuadsymError, UnknownPresetError
from quadsym.design.gains import AxisGains, DesignGains, design_gains, designed_roots
from quadsym.laws.model import model_functions
from quadsym.design.params import AXES, STANDARD_GRAVITY, AxisDesign, Design, Vehicle, default_lam
from quadsym.laws.pid import integrator_initial_condition, pid_function
from quadsym.design.presets import preset, preset_names
from quadsym.laws.tracker_params import tracker_parameters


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
    "InnerAxis",
    "InnerModel",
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
    "design_to_toml",
    "designed_roots",
    "integrator_initial_condition",
    "load_design",
    "model_functions",
    "pid_function",
    "preset",
    "preset_names",
    "tracker_parameters",
]

#: Public names imported on first use (module, attribute), so that ``import quadsym`` stays cheap.
_LAZY = {
    "Controller": ("quadsym.controller.controller", "Controller"),
    "CController": ("quadsym.controller.c_controller", "CController"),
    "Command": ("quadsym.controller.types", "Command"),
    "Flags": ("quadsym.controller.types", "Flags"),
    "Setpoint": ("quadsym.controller.types", "Setpoint"),
    "State": ("quadsym.controller.types", "State"),
    "simulate": ("quadsym.missions.mission", "simulate"),
    "SimulationResult": ("quadsym.missions.mission", "SimulationResult"),
    "Faults": ("quadsym.sim.faults", "Faults"),
    "Gust": ("quadsym.sim.faults", "Gust"),
    "LoopConfig": ("quadsym.sim.closed_loop", "LoopConfig"),
    "scenario_metrics": ("quadsym.sim.scenario_metrics", "scenario_metrics"),
    "certify": ("quadsym.verify.certificate", "certify"),
    "export_c": ("quadsym.export.c_export", "export_c"),
}
_ROOMS = {"common", "design", "laws", "sim", "linear", "export", "missions", "controller", "outputs", "identify",
          "experiments", "campaign", "verify", "tune", "integrations", "report", "cli", "derivations"}


def __getattr__(name):
    """``quadsym.simulate`` and the other names of ``_LAZY``, and the rooms, imported on first use."""
    import importlib

    if name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(importlib.import_module(module), attribute)
    elif name in _ROOMS:
        value = importlib.import_module(f"quadsym.{name}")
    else:
        raise AttributeError(f"module 'quadsym' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | _ROOMS)

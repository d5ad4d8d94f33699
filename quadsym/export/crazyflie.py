"""``quadsym export-c --target crazyflie``: the export as an out-of-tree (OOT) Crazyflie firmware app.

The app has the shape of the firmware's ``examples/app_out_of_tree_controller`` (``Makefile``,
``Kbuild``, ``app-config`` with ``CONFIG_CONTROLLER_OOT=y``, ``src/``): quadsym's C API and generated
law, and a controller unit (``templates/crazyflie/src/quadsym_oot_controller.c.in``) that runs the
outer step over the firmware's own attitude and rate PIDs and does every unit and sign conversion.
The vehicle's limits are the stock CF2.x build's (``src/platform/interface/platform_defaults_cf2.h``).
"""

import re

from quadsym.common.errors import ParameterError

__all__ = ["CRAZYFLIE_RATES", "CRAZYFLIE_THRUST_MAX", "LIBRARY_UNITS", "check_crazyflie", "app_files",
           "outer_stack_bytes"]

#: Outer rates (Hz) the app runs at: the firmware's RATE_*_HZ (stabilizer_types.h) that divide its
#: 500 Hz ATTITUDE_RATE and quadsym's 500 Hz inner rate.
CRAZYFLIE_RATES = (25.0, 50.0, 100.0, 250.0, 500.0)

#: N, total: 4 x THRUST_MAX = 0.12 N per motor of the stock CF2.x build
#: (src/platform/interface/platform_defaults_cf2.h, CONFIG_CRAZYFLIE_21_PLUS and legacy propellers), the
#: scale of the power distribution's thrust units (power_distribution_quadrotor.c).
CRAZYFLIE_THRUST_MAX = 4 * 0.12

_APP = ("Makefile", "Kbuild", "app-config", "README.md", "src/Kbuild", "src/quadsym_app.c",
        "src/quadsym_oot_controller.c", "src/quadsym_oot_controller.h")


def check_crazyflie(cfg, prefix="quadsym"):
    """Refuse what the Crazyflie app cannot fly, before anything is generated or written.

    Parameters
    ----------
    cfg : LoopConfig
        The loop to export (design, law, outer rate).
    prefix : str, optional
        The export's prefix: the firmware has one out-of-tree controller, so only ``"quadsym"``.

    Raises
    ------
    ParameterError
        If the rate is not one of :data:`CRAZYFLIE_RATES`, the prefix is not the default, or the design's
        thrust limit exceeds the stock vehicle's :data:`CRAZYFLIE_THRUST_MAX` (the message names the
        parameter and what is allowed).
    """
    from quadsym.sim.closed_loop import outer_parameters

    if float(cfg.rate) not in CRAZYFLIE_RATES:
        raise ParameterError("--rate", cfg.rate, "with --target crazyflie, one of the firmware's rates "
                                                 + ", ".join(f"{r:g}" for r in CRAZYFLIE_RATES) + " Hz")
    if prefix != "quadsym":
        raise ParameterError("--prefix", prefix, "'quadsym' with --target crazyflie (the firmware links one "
                                                 "out-of-tree controller)")
    thrust_max = outer_parameters(cfg)["thrust_max"]
    if thrust_max > CRAZYFLIE_THRUST_MAX * (1 + 1e-9):
        raise ParameterError("--vehicle", f"{cfg.design.vehicle.name} (thrust_max {thrust_max:.4g} N)",
                             f"a design within the stock Crazyflie's thrust, at most {CRAZYFLIE_THRUST_MAX:g} N "
                             "(4 x 0.12 N, platform_defaults_cf2.h); lower --max-rotor-speed")


#: quadsym's files in the app's src/: its C API and generated law (the library without the SIL).
LIBRARY_UNITS = ("quadsym_config.h", "quadsym_controller.h", "quadsym_controller.c", "quadsym_generated.c",
                 "quadsym_generated.h")


def app_files(values, units):
    """The files of the Crazyflie app: path inside the app -> text.

    Parameters
    ----------
    values : dict
        The templates' placeholder values (:func:`quadsym.export.c_export.placeholders`).
    units : dict
        quadsym's rendered and generated files of :data:`LIBRARY_UNITS`, name -> text.

    Returns
    -------
    dict
        ``"Makefile"``, ``"Kbuild"``, ``"app-config"``, ``"README.md"`` and ``"src/..."`` -> text.
    """
    from quadsym.export.template_files import template

    files = {name: template(f"crazyflie/{name}").substitute(values) for name in _APP}
    files.update({f"src/{name}": units[name] for name in LIBRARY_UNITS})
    return files


def outer_stack_bytes(files):
    """The outer path's stack (bytes) the README of an export states, or None if it was not measured.

    Parameters
    ----------
    files : dict
        An export's files (the library's ``README.md`` or the app's).

    Returns
    -------
    int or None
        Bytes, the sum of the outer path's frames (``-fstack-usage``); None if the README has no such line.
    """
    found = re.search(r"Stack of the outer path: at most (\d+) bytes", files.get("README.md", ""))
    return int(found.group(1)) if found else None

"""Whether a campaign flight failed, and how: :func:`classify_flight`, judged by the one failure catalogue.

The vehicle's failures and their thresholds are those of :mod:`quadsym.sim.failures`
(:func:`~quadsym.sim.failures.detect_failures`, the catalogue every flight is judged by: tilt
beyond the limit plus :data:`~quadsym.sim.failures.TILT_MARGIN`, flip, ground strike faster than
:data:`~quadsym.sim.failures.GROUND_STRIKE_SPEED`, fly-away beyond
:data:`~quadsym.sim.failures.FLY_AWAY_MARGIN` plus the largest reference jump, rotor saturation).
A campaign adds what is not a kind of vehicle failure but still a failed mission:

- ``diverged``: its state is not finite (the integration blew up);
- ``incomplete``: the mission was not flown: the flight lasted past the
  track start but never tracked the path (it did not take off, or never
  reached the hover height), or the flight-mode machine timed out on lost
  position data and hovered or landed early.

Precedence: diverged, flip, ground_strike, tilt, fly_away, incomplete, rotor_saturation (a
vehicle too heavy to take off saturates its rotors: the mission not flown is what is reported).
(``quadsym.campaign.flights`` adds ``diverged`` for a flight whose position
stops being finite before it ends: the flight-mode machine refuses it.)
"""

import math

import numpy as np

from quadsym.sim import failures as _catalogue

__all__ = ["FAILURE_KINDS", "TILT_MARGIN", "ERROR_BOUND", "classify_flight"]

#: Failure kinds in order of precedence.
FAILURE_KINDS = ("diverged", "flip", "ground_strike", "tilt", "fly_away", "incomplete", "rotor_saturation")
#: Default margin over the tilt limit (rad): the catalogue's.
TILT_MARGIN = _catalogue.TILT_MARGIN
#: Default fly-away bound on the position error above the largest reference jump (m): the catalogue's.
ERROR_BOUND = _catalogue.FLY_AWAY_MARGIN


def classify_flight(result, tilt_margin=TILT_MARGIN, error_bound=ERROR_BOUND):
    """Whether the flight failed and the kind of failure.

    Parameters
    ----------
    result : SimulationResult
        The flight (``quadsym.missions.mission.simulate``); its config's tilt
        limit and the vehicle's rotor speed limit (when it has one) are the ones
        compared with, its track window and transitions tell whether the mission was flown.
    tilt_margin : float
        Margin over the tilt limit (rad).
    error_bound : float
        Position error tolerated above the largest reference jump while flying (m).

    Returns
    -------
    failed : bool
        True if the flight failed.
    kind : str or None
        One of :data:`FAILURE_KINDS`, None when it did not fail.
    """
    state = np.asarray(result.state)
    if not np.all(np.isfinite(state)):
        return True, "diverged"
    vehicle = getattr(result.config, "plant_vehicle", None)
    max_speed = getattr(vehicle, "max_rotor_speed", None) or math.inf
    found = {f.kind for f in _catalogue.detect_failures(result.t, state, result.reference, result.mode,
                                                        result.config.tilt_limit, max_speed,
                                                        tilt_margin=tilt_margin, fly_away_margin=error_bound)}
    for kind in ("flip", "ground_strike", "tilt", "fly_away"):
        if kind in found:
            return True, kind
    mode = np.asarray(result.mode)
    start = result.track_window[0]
    never_tracked = result.t[-1] >= start + 1.0 and not np.any(mode == "PATH_TRACK")
    timed_out = any(reason in ("position timeout", "position lost") for *_, reason in result.transitions)
    if never_tracked or timed_out:
        return True, "incomplete"
    if "rotor_saturation" in found:
        return True, "rotor_saturation"
    return False, None

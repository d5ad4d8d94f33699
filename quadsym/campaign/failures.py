"""Whether a flight failed, and how: one function, :func:`classify_flight`, so that the simulator's own
failure detection can replace it later.

A flight fails when, in this order of precedence:

- ``diverged``: its state is not finite (the integration blew up);
- ``flip``: roll or pitch beyond pi/2 rad at any time;
- ``ground_strike``: below ``z = -0.01`` m while it should be airborne (HOVER,
  PATH_TRACK, or TAKEOFF once it has climbed above the landed altitude,
  0.1 m): resting on the ground the stiff ground model sinks it 0.01 m
  (``g / k``), and a landing drops it from 0.1 m with the motors off, so those
  phases are not strikes;
- ``tilt``: roll or pitch beyond the commanded tilt limit plus ``tilt_margin``
  (the loop clips its commands at the limit; beyond it plus a margin the
  inner loop has lost the attitude);
- ``fly_away``: the position error ``||xi_d - xi||`` beyond ``error_bound``
  while airborne (HOVER, PATH_TRACK);
- ``incomplete``: the mission was not flown: the flight lasted past the
  track start but never tracked the path (it did not take off, or never
  reached the hover height), or the flight-mode machine timed out on lost
  position data and hovered or landed early.

(``quadsym.campaign.flights`` adds ``diverged`` for a flight whose position
stops being finite before it ends: the flight-mode machine refuses it.)
"""

import math

import numpy as np

__all__ = ["FAILURE_KINDS", "TILT_MARGIN", "ERROR_BOUND", "classify_flight"]

#: Failure kinds in order of precedence.
FAILURE_KINDS = ("diverged", "flip", "ground_strike", "tilt", "fly_away", "incomplete")
#: Default margin over the tilt limit (rad): 5 degrees.
TILT_MARGIN = math.radians(5.0)
#: Default fly-away bound on the position error (m).
ERROR_BOUND = 1.0
_GROUND = -0.01
_LANDED = 0.1


def classify_flight(result, tilt_margin=TILT_MARGIN, error_bound=ERROR_BOUND):
    """Whether the flight failed and the kind of failure.

    Parameters
    ----------
    result : SimulationResult
        The flight (``quadsym.missions.mission.simulate``); its config's tilt
        limit is the one compared with, its track window and transitions tell
        whether the mission was flown.
    tilt_margin : float
        Margin over the tilt limit (rad).
    error_bound : float
        Largest position error tolerated while airborne (m).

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
    tilt = np.max(np.abs(state[:, 6:8]), axis=1)
    if np.any(tilt > math.pi / 2):
        return True, "flip"
    mode = np.asarray(result.mode)
    z = state[:, 2]
    climbed = np.maximum.accumulate(z) > _LANDED
    airborne = (mode == "HOVER") | (mode == "PATH_TRACK")
    if np.any((z < _GROUND) & (airborne | ((mode == "TAKEOFF") & climbed))):
        return True, "ground_strike"
    limit = result.config.tilt_limit if result.config.tilt_limit is not None else math.pi / 2
    if np.any(tilt > limit + tilt_margin):
        return True, "tilt"
    error = np.linalg.norm(result.reference[:, 0:3] - state[:, 0:3], axis=1)
    if np.any(error[airborne] > error_bound):
        return True, "fly_away"
    start = result.track_window[0]
    never_tracked = result.t[-1] >= start + 1.0 and not np.any(mode == "PATH_TRACK")
    timed_out = any(reason in ("position timeout", "position lost") for *_, reason in result.transitions)
    if never_tracked or timed_out:
        return True, "incomplete"
    return False, None

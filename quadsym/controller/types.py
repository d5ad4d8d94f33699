"""What a controller step reads and returns: :class:`State`, :class:`Setpoint`, :class:`Command`,
:class:`Flags` (the C export's status bits, as an ``enum.IntFlag``)."""

import enum
import math
from dataclasses import dataclass

from quadsym.common.errors import ParameterError

__all__ = ["Flags", "State", "Setpoint", "Command", "DT_MAX"]

#: The largest dt a step accepts (s), as the C export's ``QUADSYM_DT_MAX``.
DT_MAX = 1.0


class Flags(enum.IntFlag):
    """Status of a step: the bits of the C export's ``QUADSYM_STATUS_*``.

    Members: ``TILT_X_LIMITED`` (1), ``TILT_Y_LIMITED`` (2): a tilt command was clipped and that
    axis' integrator held; ``THRUST_LIMITED`` (4): thrust clipped, the z integrator held;
    ``FZ_FLOOR`` (8): backstepping, f_z raised to its floor; ``BAD_OUTPUT`` (0x1000): the law gave a
    non-finite value, a level hover command was returned and the memory kept; the others are the C
    API's input checks (the Python classes raise instead).
    """

    NONE = 0
    TILT_X_LIMITED = 0x001
    TILT_Y_LIMITED = 0x002
    THRUST_LIMITED = 0x004
    FZ_FLOOR = 0x008
    BAD_STATE = 0x100
    BAD_SETPOINT = 0x200
    BAD_COMMAND = 0x400
    NOT_INITIALIZED = 0x800
    BAD_OUTPUT = 0x1000
    BAD_DT = 0x2000
    COMMAND_LIMITED = 0x4000


def _vector(name, values, n=3):
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") or len(values) != n:
        raise ParameterError(name, values, f"{n} finite numbers")
    out = []
    for k, v in enumerate(values):
        try:
            v = float(v)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(f"{name}[{k}]", values[k], "a finite number") from None
        if not math.isfinite(v):
            raise ParameterError(f"{name}[{k}]", v, "a finite number")
        out.append(v)
    return tuple(out)


def _scalar(name, value):
    return _vector(name, [value], 1)[0]


@dataclass(frozen=True)
class State:
    """The vehicle as the controller sees it (Earth frame z up, body z along the thrust).

    Parameters
    ----------
    position : sequence of 3 floats
        Position x, y, z (m).
    velocity : sequence of 3 floats
        Velocity (m/s).
    euler : sequence of 3 floats, optional
        Roll phi, pitch theta, yaw psi (rad), 3-2-1 sequence; the outer law does not use them (the
        C inner loop does). Default 0.
    body_rates : sequence of 3 floats, optional
        Body rates p, q, r (rad/s); the C inner loop's. Default 0.
    """

    position: tuple
    velocity: tuple
    euler: tuple = (0.0, 0.0, 0.0)
    body_rates: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        for name in ("position", "velocity", "euler", "body_rates"):
            object.__setattr__(self, name, _vector(f"state.{name}", getattr(self, name)))

    @property
    def yaw(self):
        """Yaw psi (rad)."""
        return self.euler[2]

    @classmethod
    def from_plant(cls, x):
        """The state of a quadsym plant vector.

        Parameters
        ----------
        x : sequence of at least 12 floats
            Position (m), velocity (m/s), Euler angles (rad), body rates (rad/s), ...
            (``quadsym.sim.plant``).

        Returns
        -------
        State
            Its first 12 numbers.
        """
        x = [float(v) for v in x]
        if len(x) < 12:
            raise ParameterError("x", x, "at least 12 numbers (position, velocity, euler, body rates)")
        return cls(x[0:3], x[3:6], x[6:9], x[9:12])


@dataclass(frozen=True)
class Setpoint:
    """Where the vehicle should be: the reference and its feed-forward.

    Parameters
    ----------
    position : sequence of 3 floats
        Desired position xi_d (m).
    velocity : sequence of 3 floats, optional
        Desired velocity (m/s). Default 0.
    acceleration : sequence of 3 floats, optional
        Desired acceleration, feed-forward (m/s^2). Default 0.
    yaw : float, optional
        Desired yaw psi_d (rad): the tilt is rotated by it, (17)-(18) and (22)-(23). Default 0.
    """

    position: tuple
    velocity: tuple = (0.0, 0.0, 0.0)
    acceleration: tuple = (0.0, 0.0, 0.0)
    yaw: float = 0.0

    def __post_init__(self):
        for name in ("position", "velocity", "acceleration"):
            object.__setattr__(self, name, _vector(f"setpoint.{name}", getattr(self, name)))
        object.__setattr__(self, "yaw", _scalar("setpoint.yaw", self.yaw))


@dataclass(frozen=True)
class Command:
    """What a step asks of the attitude loop.

    Parameters
    ----------
    roll : float
        phi_d (rad).
    pitch : float
        theta_d (rad).
    yaw : float
        psi_d (rad), the setpoint's.
    thrust : float
        mu_d (N), a magnitude along body z.
    vertical_accel : float
        w_d_dot (m/s^2) of (20)/(25) (the linear mixer's).
    flags : Flags
        The step's status.
    """

    roll: float
    pitch: float
    yaw: float
    thrust: float
    vertical_accel: float
    flags: Flags

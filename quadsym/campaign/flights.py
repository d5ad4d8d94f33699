"""One flight of a campaign: its vehicle and disturbances drawn, flown with the nominal controller,
classified, reduced to a record of scalars.

The drawn vehicle is the *plant* (``quadsym.sim.faults.Faults``: mass, inertia,
rotor factors, arm, motor lag, rotor efficiencies, the gust); the controller
keeps the nominal design. The plant's constants are run-time inputs of one
compiled loop (``quadsym.campaign.loop``), so a campaign compiles once.
"""

import math
from dataclasses import dataclass, field, replace

import numpy as np

from quadsym.campaign.failures import ERROR_BOUND, TILT_MARGIN, classify_flight
from quadsym.campaign.uncertainty import DEFAULT_UNCERTAINTY, draw_flight
from quadsym.common.errors import ParameterError

__all__ = ["CampaignSpec", "DEFAULT_BATCH_SIZE", "METRICS", "flight_plant", "fly_flight", "fly_batch", "same_record"]

#: Flights flown side by side by default: enough that the Python between compiled chunks is a few per cent.
DEFAULT_BATCH_SIZE = 128

#: The per-flight metrics of a record (besides the drawn quantities), with their units.
METRICS = {"err_percent": "%", "rms_error_m": "m", "max_error_m": "m", "max_tilt_rad": "rad",
           "landing_error_m": "m"}


@dataclass(frozen=True)
class CampaignSpec:
    """Everything that decides a campaign's flights.

    Parameters
    ----------
    design : Design
        The nominal design: the controller's, and the plant's before the draws.
    flights : int
        Number of flights (>= 1).
    scenario : str
        One of ``quadsym.sim.trajectories.SCENARIOS``.
    controller : {"pid", "backstepping"}
        The outer law.
    seed : int
        Seed of the campaign (>= 0).
    uncertainty : dict, optional
        From ``quadsym.campaign.uncertainty.uncertainty_from_mapping``; default
        ``DEFAULT_UNCERTAINTY``.
    rate : float
        Outer controller rate (Hz).
    duration : float or None
        Simulated time of each flight (s); None: the whole mission.
    mixer : {"exact", "linear"}
        Rotor mixer.
    motor_lag : bool
        Simulate the motors' lag.
    tilt_margin : float
        Margin over the tilt limit before a flight counts as failed (rad).
    error_bound : float
        Position error beyond which a flight has flown away (m).
    batch_size : int
        Flights a worker flies side by side in one compiled call per chunk (>= 1, and a batch's log
        must fit in half the memory available); the records do not depend on it.
    """

    design: object
    flights: int
    scenario: str = "figure8"
    controller: str = "pid"
    seed: int = 0
    uncertainty: dict = field(default_factory=lambda: DEFAULT_UNCERTAINTY)
    rate: float = 100.0
    duration: float = None
    mixer: str = "exact"
    motor_lag: bool = True
    tilt_margin: float = TILT_MARGIN
    error_bound: float = ERROR_BOUND
    batch_size: int = DEFAULT_BATCH_SIZE

    def __post_init__(self):
        from numbers import Integral

        from quadsym.common.checks import positive
        from quadsym.design.params import Design
        from quadsym.sim.trajectories import SCENARIOS

        if not isinstance(self.design, Design):
            raise ParameterError("design", self.design, "a quadsym.Design")
        for name, low in (("flights", 1), ("seed", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, Integral) or value < low:
                raise ParameterError(name, value, f"an integer >= {low}")
        if self.scenario not in SCENARIOS:
            raise ParameterError("scenario", self.scenario, "one of " + ", ".join(SCENARIOS))
        if self.controller not in ("pid", "backstepping"):
            raise ParameterError("controller", self.controller, "'pid' or 'backstepping'")
        positive("tilt_margin", self.tilt_margin, "rad")
        positive("error_bound", self.error_bound, "m")
        if self.duration is not None:
            positive("duration", self.duration, "s")
        _check_batch_size(self.batch_size, self.periods())

    def periods(self):
        """Outer periods of each flight (the duration, or the whole mission, times the rate).

        Returns
        -------
        int
            Periods flown per flight.
        """
        from quadsym.missions.mission import TRACK_START
        from quadsym.sim.trajectories import scenario_trajectory

        duration = self.duration
        if duration is None:
            path = scenario_trajectory(self.scenario).duration
            duration = TRACK_START + (path if math.isfinite(path) else 10.0) + 7.0  # simulate()'s whole mission
        return int(math.ceil(duration * self.rate))

    def to_dict(self):
        """Plain JSON of the spec (the design as its numbers), read back by :meth:`from_dict`.

        Returns
        -------
        dict
            Every field; ``design`` as ``vehicle``, ``axes`` and ``attitude`` numbers.
        """
        d = self.design
        design = {"name": d.name, "vehicle": d.vehicle.to_dict(),
                  "axes": [[a.natural_frequency, a.damping_ratio, a.lam] for a in d.axes.values()],
                  "attitude": [[a.natural_frequency, a.damping_ratio, a.lam] for a in d.attitude]}
        return {"design": design, "flights": self.flights, "scenario": self.scenario, "controller": self.controller,
                "seed": self.seed, "uncertainty": self.uncertainty, "rate": self.rate, "duration": self.duration,
                "mixer": self.mixer, "motor_lag": self.motor_lag, "tilt_margin": self.tilt_margin,
                "error_bound": self.error_bound, "batch_size": self.batch_size}

    @classmethod
    def from_dict(cls, data):
        """The spec :meth:`to_dict` wrote.

        Parameters
        ----------
        data : dict
            From :meth:`to_dict` (e.g. a campaign directory's ``campaign.json``).

        Returns
        -------
        CampaignSpec
            The same spec: same design numbers, same flights.
        """
        from quadsym.campaign.uncertainty import uncertainty_from_mapping
        from quadsym.design.params import AXES, AxisDesign, Design, Vehicle

        try:
            d = data["design"]
            v = dict(d["vehicle"])
            vehicle = Vehicle(name=v.pop("name"), gravity=v.pop("g"), **v)
            axes = {axis: AxisDesign(*numbers, axis=axis) for axis, numbers in zip(AXES, d["axes"])}
            attitude = tuple(AxisDesign(*numbers, axis=axis) for axis, numbers in
                             zip(("roll", "pitch", "yaw"), d["attitude"]))
            design = Design(vehicle, name=d["name"], attitude=attitude, **axes)
            fields = {k: data[k] for k in ("flights", "scenario", "controller", "seed", "rate", "duration", "mixer",
                                           "motor_lag", "tilt_margin", "error_bound")}
            fields["batch_size"] = data.get("batch_size", DEFAULT_BATCH_SIZE)
            return cls(design=design, uncertainty=uncertainty_from_mapping(data["uncertainty"]), **fields)
        except (KeyError, TypeError) as exc:
            raise ParameterError("campaign.json", f"missing or malformed {exc}", "a campaign spec") from None


def _available_memory():
    """Bytes of memory available now (Linux's MemAvailable, else the physical memory), None if unknown."""
    import os

    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def _check_batch_size(size, periods):
    """``size`` flights of ``periods`` periods side by side: an integer >= 1 whose batch fits in half the memory."""
    from numbers import Integral

    from quadsym.campaign.batch import LOG_BYTES_PER_PERIOD

    if isinstance(size, bool) or not isinstance(size, Integral) or size < 1:
        raise ParameterError("batch_size", size, "an integer >= 1")
    available = _available_memory()
    per_flight = (periods + 1) * LOG_BYTES_PER_PERIOD
    if available is not None and size * per_flight > available / 2:
        largest = max(1, int(available / 2 // per_flight))
        raise ParameterError("batch_size", size, f"an integer from 1 to {largest} (a batch of {periods}-period "
                                                 f"flights must fit in half the {available / 2**30:.1f} GiB available)")


def _effective_inertia(nominal, scales):
    """The drawn moments, each capped at the sum of the other two (a rigid body): the scales flown."""
    moments = [i * s for i, s in zip(nominal, scales)]
    big = int(np.argmax(moments))
    others = sum(moments) - moments[big]
    moments[big] = min(moments[big], others * (1.0 - 1e-12))  # strictly inside after the round trip
    return tuple(m / i for m, i in zip(moments, nominal))


def flight_plant(spec, drawn):
    """The plant and disturbances of a flight from its draws: simulate()'s keyword arguments.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    drawn : dict
        From ``quadsym.campaign.uncertainty.draw_flight``.

    Returns
    -------
    kwargs : dict
        ``faults``, ``noise_std`` (m), ``drop_rate``, ``seed``, ``start`` (x, y in m, yaw in rad) and
        ``loop`` (with the steady wind) for :func:`quadsym.missions.mission.simulate`.
    inertia_scale : tuple of 3 float
        The inertia ratios flown (-), after the rigid-body cap.
    """
    from quadsym.campaign.loop import CampaignLoop
    from quadsym.sim.faults import Faults, Gust

    v = spec.design.vehicle
    weight = v.mass * v.gravity
    inertia = _effective_inertia(v.inertia, (drawn["inertia_x"], drawn["inertia_y"], drawn["inertia_z"]))
    gust = None
    if drawn["gust"] > 0:
        peak = drawn["gust"] * weight
        angle = drawn["gust_direction"]
        gust = Gust(drawn["gust_start"], drawn["gust_duration"], (peak * math.cos(angle), peak * math.sin(angle), 0.0))
    wind = drawn["wind"] * weight
    faults = Faults(mass_scale=drawn["mass"], inertia_scale=inertia, thrust_scale=drawn["thrust_factor"],
                    drag_scale=drawn["drag_factor"], arm_scale=drawn["arm_length"],
                    motor_lag_scale=drawn["motor_time_constant"],
                    rotor_efficiency=tuple(drawn[f"rotor_efficiency_{k}"] for k in range(1, 5)), gust=gust)
    loop = CampaignLoop((wind * math.cos(drawn["wind_direction"]), wind * math.sin(drawn["wind_direction"]), 0.0))
    kwargs = dict(faults=faults, noise_std=drawn["noise"], drop_rate=drawn["drop_rate"], seed=drawn["seed"],
                  start=(drawn["offset_x"], drawn["offset_y"], drawn["yaw"]), loop=loop)
    return kwargs, inertia


def _metrics(result, scenario):
    from quadsym.sim.scenario_metrics import scenario_metrics

    with np.errstate(all="ignore"):
        try:
            m = scenario_metrics(result, scenario)
        except ParameterError:  # the flight ends before PATH_TRACK
            m = {}
        end = result.state[-1]
        landed = bool(result.mode[-1] == "IDLE" and len(result.transitions) > 1)
        landing = math.nan
        first_landing = np.flatnonzero(np.asarray(result.mode) == "LAND_SAFE")[:1] if landed else ()
        if len(first_landing) and first_landing[0] > 0:
            # where it was meant to land: the hover point it held before the landing began
            aim = result.reference[first_landing[0] - 1, 0:2]
            landing = float(np.linalg.norm(end[0:2] - aim))
    out = {key: float(m.get(key, math.nan)) for key in ("err_percent", "rms_error_m", "max_error_m", "max_tilt_rad")}
    if not math.isfinite(out["max_tilt_rad"]):
        out["max_tilt_rad"] = float(np.nanmax(np.abs(result.state[:, 6:8]))) if np.isfinite(end).all() else math.nan
    out.update(landing_error_m=landing, landing_x=float(end[0]), landing_y=float(end[1]), landed=landed)
    return out


def _planned(spec, flight):
    """Flight ``flight``'s draws (with the inertia flown) and ``simulate()``'s plant and disturbance arguments."""
    if not 0 <= flight < spec.flights:
        raise ParameterError("flight", flight, f"an index from 0 to {spec.flights - 1}")
    drawn = draw_flight(spec.uncertainty, spec.seed, flight)
    kwargs, inertia = flight_plant(spec, drawn)
    drawn.update(inertia_x=inertia[0], inertia_y=inertia[1], inertia_z=inertia[2])
    kwargs.update(rate=spec.rate, duration=spec.duration, mixer=spec.mixer, motor_lag=spec.motor_lag)
    return drawn, kwargs


def _record(spec, flight, drawn, result):
    """The record of a flown flight; ``result`` None: the flight-mode machine refused a position that is not
    finite (the state blew up), a ``diverged`` flight with NaN metrics."""
    if result is None:
        nan = math.nan
        return {"flight": int(flight), **drawn, **{name: nan for name in METRICS}, "landing_x": nan,
                "landing_y": nan, "landed": False, "failed": True, "failure": "diverged", "sim_time_s": nan}
    failed, kind = classify_flight(result, spec.tilt_margin, spec.error_bound)
    return {"flight": int(flight), **drawn, **_metrics(result, spec.scenario), "failed": bool(failed),
            "failure": kind or "none", "sim_time_s": float(result.t[-1])}


def fly_flight(spec, flight, keep=False):
    """Fly flight ``flight`` of the campaign ``spec`` alone (``simulate()``).

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    flight : int
        Its index (0 <= flight < spec.flights).
    keep : bool
        Also return the whole flight.

    Returns
    -------
    dict or (dict, SimulationResult)
        The record: ``flight``, the drawn quantities (``quadsym.campaign.uncertainty.draw_flight``;
        ``inertia_*`` as flown), the metrics (:data:`METRICS`), ``landing_x``, ``landing_y`` (m),
        ``landed``, ``failed``, ``failure`` (a kind of ``quadsym.campaign.failures``, or "none")
        and ``sim_time_s`` (s); with ``keep``, the flight too. A flight whose state blows up
        (the flight-mode machine refuses a position that is not finite) is ``diverged``, its
        metrics NaN and its flight None.
    """
    from quadsym.missions.mission import simulate

    drawn, kwargs = _planned(spec, flight)
    try:
        with np.errstate(all="ignore"):
            result = simulate(spec.design, spec.scenario, spec.controller, **kwargs)
    except ParameterError as exc:
        if exc.parameter != "position":  # not the flight-mode machine refusing a position that is not finite
            raise
        result = None  # the state blew up: the machine refuses the position and the flight ends there
    record = _record(spec, flight, drawn, result)
    return (record, result) if keep else record


def _fly_together(spec, flights):
    """Flights ``flights`` of ``spec`` flown side by side (``quadsym.campaign.batch``): their records."""
    from quadsym.campaign.batch import fly_missions
    from quadsym.missions.mission import plan_mission

    planned = [_planned(spec, int(k)) for k in flights]
    missions = [plan_mission(spec.design, spec.scenario, spec.controller, **kwargs) for _, kwargs in planned]
    results = fly_missions(missions)
    return [_record(spec, int(k), drawn, result) for k, (drawn, _), result in zip(flights, planned, results)]


def fly_batch(spec, flights):
    """Fly several flights of ``spec`` (the task of a worker): ``spec.batch_size`` at a time side by side.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    flights : sequence of int
        Flight indices.

    Returns
    -------
    list of dict
        Their records (those of :func:`fly_flight`, to rounding), in the order given.
    """
    flights = [int(k) for k in flights]
    size = spec.batch_size
    return [record for start in range(0, len(flights), size)
            for record in _fly_together(spec, flights[start:start + size])]


def nominal_spec(spec):
    """``spec`` with every quantity at its nominal value (for warming the compiled loop up)."""
    from quadsym.campaign.uncertainty import uncertainty_from_mapping

    return replace(spec, flights=1, uncertainty=uncertainty_from_mapping({"default": False}))


def same_record(a, b):
    """Whether two records are equal, NaN equal to NaN (a metric a flight does not have).

    Parameters
    ----------
    a, b : dict
        Records (:func:`fly_flight`, or read back from a campaign's table).

    Returns
    -------
    bool
        Same keys and, key by key, the same value (floats bit for bit, or both NaN).
    """
    if set(a) != set(b):
        return False
    for key, x in a.items():
        y = b[key]
        if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
            continue
        if x != y:
            return False
    return True

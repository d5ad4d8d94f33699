"""``tune``: the best certified design, found by the NLP, validated by flights and by the certificate.

1. Per axis group (x and y share a design, z is separate) :func:`quadsym.tune.nlp.solve_group`
   maximises the objective under the smooth constraints.
2. The candidate is validated: :func:`quadsym.tune.claims.claim_values` (every
   constraint, the missions flown) and :func:`quadsym.verify.certificate.certify`.
3. If it fails, each implicated group backs off along its search direction
   (start -> optimum) by bisection on the step fraction alpha, keeping the largest
   alpha that passes; a start that fails itself is replaced by the NLP's
   optimum with wn shrunk. Every try is an :class:`Iteration`.
4. The result is accepted only with a passing certificate and an objective at
   least as good as the start's; otherwise the start is returned (and said so),
   or :class:`NoFeasibleDesign` names the binding constraint.
"""

from dataclasses import dataclass, field

import numpy as np

from quadsym.common.errors import ParameterError

from .claims import DEFAULT_MISSIONS, claim_values, outer_model
from .constraints import CONSTRAINTS, check_values, constraint_limits

__all__ = ["NoFeasibleDesign", "Iteration", "TuneResult", "tune", "OBJECTIVES", "GROUPS"]

#: Objectives: the decay rate of the slowest pole (1/s, maximised) or the missions' mean RMS error (m, minimised).
OBJECTIVES = ("decay", "tracking")

#: How the axes share a design.
GROUPS = {"xy+z": (("x", "y"), ("z",)), "xyz": (("x", "y", "z"),)}

_MAX_ITERATIONS = 10

#: Pade order of a parametric inner model's delay in the NLP (the validation uses verify's).
_NLP_PADE = 2


class NoFeasibleDesign(Exception):
    """No design satisfies the constraints (``quadsym tune`` exits 1).

    Parameters
    ----------
    constraint : str
        The binding constraint's name (:data:`quadsym.tune.constraints.CONSTRAINTS`).
    message : str
        What was tried, on one line.
    iterations : list of Iteration, optional
        The designs validated before giving up.
    """

    def __init__(self, constraint, message, iterations=()):
        self.constraint = constraint
        self.iterations = list(iterations)
        super().__init__(message)


@dataclass
class Iteration:
    """One validated try.

    Parameters
    ----------
    number : int
        1, 2, ...
    action : str
        What produced the design ("NLP optimum", "back off", ...).
    alpha : dict
        Group -> step fraction from the start (1 = the NLP optimum).
    design : dict
        Group -> (wn rad/s, zeta, lambda 1/s).
    failed : list of str
        Constraints (or "certificate") that failed; empty if it passed.
    objective : float
        The objective's value (1/s or m).
    """

    number: int
    action: str
    alpha: dict
    design: dict
    failed: list
    objective: float

    def to_dict(self):
        """Plain-JSON view.

        Returns
        -------
        dict
            The fields (units as the attributes).
        """
        return {"number": self.number, "action": self.action, "alpha": self.alpha,
                "design": {g: list(v) for g, v in self.design.items()}, "failed": self.failed,
                "objective": self.objective}


@dataclass
class TuneResult:
    """What :func:`tune` found.

    Parameters
    ----------
    start, tuned : Design
        The starting and the accepted design.
    objective : str
        ``"decay"`` or ``"tracking"``.
    rate : float
        Controller rate (Hz).
    attitude_lag : float
        The certificate's attitude lag (s).
    inner : str
        The inner model's name.
    limits : dict
        Constraint name -> bound.
    start_claims, tuned_claims : dict
        :func:`quadsym.tune.claims.claim_values` of both.
    start_checks, tuned_checks : list of dict
        :func:`quadsym.tune.constraints.check_values` of both.
    certificate : Certificate
        The tuned design's certificate.
    start_certificate : Certificate
        The start's (for the comparison of margins).
    iterations : list of Iteration
        Every validated try.
    nlp : dict
        Group -> :class:`quadsym.tune.nlp.NlpResult` of the optimum.
    tradeoff : list of dict
        Objective vs wn per group, each point with its active constraint.
    binding : dict
        Group -> the constraint that stops the objective there.
    improved : bool
        The tuned design differs from the start and is at least as good.
    note : str
        How the result was reached, one line.
    """

    start: object
    tuned: object
    objective: str
    rate: float
    attitude_lag: float
    inner: str
    limits: dict
    start_claims: dict
    tuned_claims: dict
    start_checks: list
    tuned_checks: list
    certificate: object
    start_certificate: object
    iterations: list
    nlp: dict
    tradeoff: list = field(default_factory=list)
    binding: dict = field(default_factory=dict)
    improved: bool = True
    note: str = ""

    def objective_value(self, which="tuned"):
        """The objective of the tuned (or start) design.

        Parameters
        ----------
        which : {"tuned", "start"}
            Which design.

        Returns
        -------
        float
            Decay rate (1/s) or the missions' mean RMS error (m).
        """
        claims = self.tuned_claims if which == "tuned" else self.start_claims
        return claims["values"]["decay" if self.objective == "decay" else "tracking"]


def _group_values(design, group):
    ax = design.axes[group[0]]
    return (ax.natural_frequency, ax.damping_ratio, ax.lam)


def _with_groups(design, values):
    wn, zeta, lam = ([None] * 3 for _ in range(3))
    for group, (w, z, l) in values.items():
        for axis in group:
            k = "xyz".index(axis)
            wn[k], zeta[k], lam[k] = w, z, l
    for k, axis in enumerate("xyz"):
        if wn[k] is None:
            ax = design.axes[axis]
            wn[k], zeta[k], lam[k] = ax.natural_frequency, ax.damping_ratio, ax.lam
    from dataclasses import replace

    return replace(design.with_overrides(wn=wn, zeta=zeta, lam=lam), name=f"{design.name[:58]}-tuned")


def _objective(claims, objective):
    return claims["values"]["decay" if objective == "decay" else "tracking"]


def _better_or_equal(new, old, objective):
    return new >= old * (1 - 1e-9) if objective == "decay" else new <= old * (1 + 1e-9)


def _implicated(checks, claims, groups):
    """Groups whose axes a failed constraint concerns."""
    out = set()
    for row in checks:
        if row["passed"]:
            continue
        name = row["name"]
        if name == "tilt":
            out |= {g for g in groups if "x" in g or "y" in g}
        elif name == "thrust":
            out |= {g for g in groups if "z" in g}
        else:
            bound, rel = row["bound"], CONSTRAINTS[name].relation
            for g in groups:
                for axis in g:
                    value = claims["axes"][axis].get(name)
                    if value is None and name == "decay_margin":
                        value = min(claims["axes"][axis]["decay"], claims["axes"][axis]["decay_sampled"])
                    if value is not None and not (value <= bound if rel == "<=" else value >= bound):
                        out.add(g)
    return out or set(groups)


def _diagnose(problems, design, rate, limits, objective, start, missions, fix, bounds, group):
    """The constraint whose removal makes the group's NLP feasible (or the most violated one)."""
    from .nlp import NLP_CONSTRAINTS, solve_group

    v = design.vehicle
    first = solve_group(problems, v.mass, v.gravity, rate, limits, objective, start, missions, fix, bounds)
    for name in NLP_CONSTRAINTS:
        if name not in limits:
            continue
        relaxed = {k: b for k, b in limits.items() if k != name}
        if solve_group(problems, v.mass, v.gravity, rate, relaxed, objective, start, missions, fix, bounds).success:
            return name
    slacks = first.slacks
    return min(slacks, key=slacks.get) if slacks else "decay_margin"


def _describe(name, limits):
    c = CONSTRAINTS[name]
    return f"{name} {c.relation} {limits[name]:g}{' ' + c.unit if c.unit else ''} ({c.meaning})"


def tune(design, rate=100.0, objective="decay", constraints=None, inner=None, missions=DEFAULT_MISSIONS,
         groups="xy+z", fly_certificate=False, sweep_points=7, fix=None, bounds=None, point_estimate=False,
         interval_samples=None, interval_seed=0):
    """Find the design that optimises ``objective`` under the constraints, certificate passing.

    The inner model is the design's ``[inner]`` throughout. Over its interval (when it has one) the
    NLP states every constraint at every model (corners and samples, the decay objective the worst
    of them); each candidate's linear values are the worst over the models
    (:func:`quadsym.tune.claims.worst_claim_values`), its missions flown at the nominal model, and
    the certificate is the certificate over the interval
    (:func:`quadsym.verify.interval.certify_design`), as ``quadsym verify`` gives it.

    Parameters
    ----------
    design : Design
        The starting design (its vehicle and attitude loop are kept).
    rate : float
        Controller rate (Hz).
    objective : {"decay", "tracking"}
        ``decay``: maximise the slowest designed pole's decay rate in the
        complete loop (1/s); ``tracking``: minimise the missions' mean RMS
        error (m), through the linear model's error on their sinusoids.
    constraints : dict, optional
        Constraint name -> bound, over the defaults of
        :data:`quadsym.tune.constraints.CONSTRAINTS`.
    inner : None, float or quadsym.design.inner.InnerModel, optional
        None: the design's own ``[inner]`` (builtin or identified); a number: an attitude lag (s)
        the outer-loop claims and the certificate assume (builtin inner loop only); an inner model
        in place of the design's. Whichever it is, it is the one model of the NLP's complete-loop
        constraints, the missions flown, the certificate and the tuned design (which carries it,
        interval included, unchanged).
    missions : sequence of str
        Missions flown for the flight constraints and the tracking objective.
    groups : {"xy+z", "xyz"}
        x and y share a design and z has its own, or one design for all.
    fly_certificate : bool
        Fly the certificate's scenarios too (``certify(fly=True)``).
    sweep_points : int
        Points per group of the trade-off (objective vs wn); 0 for none.
    fix : dict, optional
        Passed to :func:`quadsym.tune.nlp.solve_group` (``{"lam": "default"}``).
    bounds : dict, optional
        Passed to :func:`quadsym.tune.nlp.solve_group`.
    point_estimate : bool, optional
        With an interval on the design's ``[inner]``: optimise and certify the point estimate
        only (the certificate says so). Default False: against the worst of the interval's models.
    interval_samples : int, optional
        Latin-hypercube models of the interval beside the nominal one and the corners
        (``quadsym.verify.interval.interval_models``). Default
        :data:`quadsym.verify.interval.DEFAULT_SAMPLES`.
    interval_seed : int, optional
        Their seed. Default 0.

    Returns
    -------
    TuneResult
        The tuned design, both designs' claims, the certificate, the iterations
        and the trade-off.

    Raises
    ------
    ParameterError
        A bad objective, groups, rate, constraint or mission.
    NoFeasibleDesign
        No design satisfies the constraints; names the binding one.
    """
    from quadsym.common.checks import positive
    from quadsym.design.params import Design
    from quadsym.sim.trajectories import SCENARIOS
    from .claims import resolve_inner, worst_claim_values
    from .inner import linear_inner
    from .nlp import AxisProblem, solve_group

    if not isinstance(design, Design):
        raise ParameterError("design", design, "a quadsym.Design")
    rate = positive("rate", rate, "Hz")
    if objective not in OBJECTIVES:
        raise ParameterError("objective", objective, "'decay' or 'tracking'")
    if groups not in GROUPS:
        raise ParameterError("groups", groups, "'xy+z' or 'xyz'")
    missions = tuple(missions)
    for mission in missions:
        if mission not in SCENARIOS or mission == "hover":
            raise ParameterError("missions", mission, f"scenarios of {', '.join(s for s in SCENARIOS if s != 'hover')}")
    limits = constraint_limits(constraints)
    from quadsym.verify.interval import DEFAULT_SAMPLES, certify_design, interval_models

    design, lag = resolve_inner(design, inner)
    inner = lag or None  # the design carries the inner model from here on
    samples = DEFAULT_SAMPLES if interval_samples is None else interval_samples
    over_interval = design.inner.has_interval and not point_estimate
    variants = ([design.with_inner(m) for _, _, m in interval_models(design.inner, samples, interval_seed)]
                if over_interval else [design])
    model_pairs = [(linear_inner(d), outer_model(d, inner)[0]) for d in variants]
    complete, outer = model_pairs[0]
    _, attitude_lag = outer_model(design, inner)
    models = (complete, outer)
    group_list = GROUPS[groups]
    v = design.vehicle

    from quadsym.verify.certificate import TILT_SCENARIOS

    extra = TILT_SCENARIOS if fly_certificate else ()

    def evaluate(candidate):
        if not over_interval:
            claims = claim_values(candidate, rate, inner, missions, True, models, extra)
        else:  # the worst over the interval's models; flown at the nominal one
            from dataclasses import replace as _replace

            claims = worst_claim_values([claim_values(_replace(candidate, inner=d.inner), rate, None, missions, k == 0,
                                                      pair, extra if k == 0 else ())
                                         for k, (d, pair) in enumerate(zip(variants, model_pairs))])
        return claims, check_values(claims["values"], limits)

    def certify(candidate, rate, attitude_lag, fly):
        return certify_design(candidate, rate, attitude_lag, fly, point_estimate=point_estimate, samples=samples,
                              seed=interval_seed)

    # the NLP's models: a delay by a second-order Pade (as the NLP's Newton-refined roots need: with verify's
    # sixth order the sampled polynomial's roots cluster and the Newton steps from the designed poles went
    # astray, calling feasible designs infeasible); every candidate is then validated on verify's models
    nlp_pairs = model_pairs if design.inner.builtin else [
        (linear_inner(d, pade_order=_NLP_PADE), om if lag else linear_inner(d, pade_order=_NLP_PADE))
        for d, (_, om) in zip(variants, model_pairs)]
    problems = {g: [AxisProblem(a, cm.axes[a], om.axes[a], om.axes[a].lag if om.axes[a].lag > 0
                                else cm.axes[a].lag) for cm, om in nlp_pairs for a in g] for g in group_list}
    nlp_limits = {k: limits[k] for k in ("decay_margin", "loop_tolerance", "sampled_loop_tolerance",
                                         "sampled_tolerance", "lag_ratio", "phase_margin")}
    start_values = {g: _group_values(design, g) for g in group_list}
    optimum = {}
    for g in group_list:
        res = solve_group(problems[g], v.mass, v.gravity, rate, nlp_limits, objective, start_values[g], missions,
                          fix, bounds)
        # far outside the feasible set (a start tuned on another, faster inner loop) the Newton-refined poles
        # may follow the wrong roots and IPOPT reports the problem infeasible: start it again, slower
        for factor in (0.5, 0.25, 0.125):
            if res.success or (fix and "wn" in fix):
                break
            w, z, lam = start_values[g]
            res = solve_group(problems[g], v.mass, v.gravity, rate, nlp_limits, objective, (w * factor, z, lam * factor),
                              missions, fix, bounds)
        if not res.success:
            name = _diagnose(problems[g], design, rate, nlp_limits, objective, start_values[g], missions, fix,
                             bounds, g)
            raise NoFeasibleDesign(name, f"no design of axes {''.join(g)} satisfies {_describe(name, limits)} "
                                         f"with the other constraints (IPOPT: {res.status})")
        optimum[g] = res

    start_claims, start_checks = evaluate(design)
    start_ok = all(r["passed"] for r in start_checks)
    start_cert = None
    if start_ok:
        start_cert = certify(design, rate=rate, attitude_lag=attitude_lag, fly=fly_certificate)
        start_ok = start_cert.passed
    iterations = []

    def attempt(values, action, alpha):
        candidate = _with_groups(design, values)
        claims, checks = evaluate(candidate)
        failed = [r["name"] for r in checks if not r["passed"]]
        iterations.append(Iteration(len(iterations) + 1, action, {"".join(g): a for g, a in alpha.items()},
                                    {"".join(g): tuple(val) for g, val in values.items()}, failed,
                                    _objective(claims, objective)))
        return candidate, claims, checks, failed

    optimum_values = {g: (optimum[g].wn, optimum[g].zeta, optimum[g].lam) for g in group_list}
    implicated_by = {}          # group -> constraints that made it back off

    def note_failures(checks, claims, failed):
        for g in (_implicated(checks, claims, group_list) if failed and failed[0] in CONSTRAINTS else group_list):
            implicated_by.setdefault(g, []).extend(failed)
        return _implicated(checks, claims, group_list) if failed and failed[0] in CONSTRAINTS else set(group_list)

    def capped(g, factor):
        """The group's NLP optimum with wn <= factor x the unconstrained optimum's."""
        box = dict(bounds or {})
        box["wn"] = (box.get("wn", (0.05, 40.0))[0], max(0.06, factor * optimum[g].wn))
        res = solve_group(problems[g], v.mass, v.gravity, rate, nlp_limits, objective, start_values[g], missions,
                          fix, box)
        return (res.wn, res.zeta, res.lam) if res.success else None

    def bisect(ceiling, known):
        """Largest alpha per group (<= ceiling) of start -> optimum whose design passes, by bisection.

        ``known`` is the start's evaluation (alpha 0, which passes).
        """
        lo = {g: 0.0 for g in group_list}
        hi = dict(ceiling)
        alpha = dict(ceiling)
        best = known
        for _ in range(_MAX_ITERATIONS):
            values = {g: tuple(a + alpha[g] * (t - a) for a, t in zip(start_values[g], optimum_values[g]))
                      for g in group_list}
            action = "NLP optimum" if all(a == 1.0 for a in alpha.values()) else "back off along the search direction"
            candidate, claims, checks, failed = attempt(values, action, alpha)
            if not failed:
                best = (candidate, claims, checks, dict(alpha))
                lo = dict(alpha)
                open_groups = [g for g in group_list if hi[g] - lo[g] > 0.02]
                if not open_groups:
                    break
                for g in open_groups:
                    alpha[g] = 0.5 * (lo[g] + hi[g])
            else:
                for g in note_failures(checks, claims, failed):
                    hi[g] = alpha[g]
                    alpha[g] = 0.5 * (lo[g] + hi[g])
                if all(hi[g] - lo[g] <= 0.02 for g in group_list):
                    break
        return best

    def shrink():
        """The start fails: the NLP with wn capped, the cap bisected between a failing and a passing one."""
        factor, passing, failing, bad, best = 1.0, None, 1.0, set(), None
        probe = max(0.06 * 2 / optimum[g].wn for g in group_list)
        target = dict(optimum_values)
        steps = 0
        while True:
            label = "NLP optimum" if factor == 1.0 else f"NLP with wn <= {factor:.3g} x optimum (shrink)"
            candidate, claims, checks, failed = attempt(target, label, {g: factor if g in bad else 1.0
                                                                        for g in group_list})
            if not failed:
                passing, best = factor, (candidate, claims, checks, {g: factor if g in bad else 1.0
                                                                     for g in group_list})
            else:
                failing = factor
                bad |= note_failures(checks, claims, failed)
            steps += 1
            if passing is None:
                if steps >= _MAX_ITERATIONS or factor == probe:
                    name = next((f for f in failed if f in CONSTRAINTS), failed[0])
                    raise NoFeasibleDesign(name, f"no design found that satisfies {_describe(name, limits)} (the "
                                                 f"start fails it too, and so did {steps} designs of smaller wn, "
                                                 f"down to wn <= {factor:.3g} x the NLP optimum's)", iterations)
                # after three shrinks, probe the smallest wn: if even that fails, nothing will pass
                factor = probe if steps == 3 else factor * 0.8
            elif failing - passing <= 0.02 * failing or steps >= _MAX_ITERATIONS + 4:
                return best
            else:
                factor = 0.5 * (passing + failing)
            for g in bad:
                target[g] = capped(g, factor) or target[g]

    best, cert = None, None
    ceiling = {g: 1.0 for g in group_list}
    start_eval = (design, start_claims, start_checks, {g: 0.0 for g in group_list})
    for _ in range(3):
        if best is None:
            best = bisect(ceiling, start_eval) if start_ok else shrink()
        cert = start_cert if best[0] is design else certify(best[0], rate=rate, attitude_lag=attitude_lag,
                                                             fly=fly_certificate)
        if cert.passed:
            break
        failing = [c.name for c in cert.claims if not c.passed]
        iterations.append(Iteration(len(iterations) + 1, "certificate", {"".join(g): a for g, a in best[3].items()},
                                    {"".join(g): _group_values(best[0], g) for g in group_list},
                                    [f"certificate: {failing[0]}"], _objective(best[1], objective)))
        for g in group_list:
            implicated_by.setdefault(g, []).append("certificate: " + failing[0])
        if not start_ok:
            break
        ceiling = {g: 0.9 * a for g, a in best[3].items()}
        best = None
    if not cert.passed:
        if not start_ok:
            failed = [c.name for c in cert.claims if not c.passed]
            raise NoFeasibleDesign("certificate", f"no design found whose certificate passes (failing: {failed[0]})",
                                   iterations)
        candidate, claims, checks, cert = design, start_claims, start_checks, start_cert
        alpha_used = {g: 0.0 for g in group_list}
    else:
        candidate, claims, checks, alpha_used = best
    improved = candidate is not design
    if start_ok:
        note = "accepted: " + ", ".join(f"{''.join(g)} at alpha {alpha_used[g]:.3g} of the way from the start to "
                                        f"the NLP optimum" for g in group_list)
    else:
        note = "the start fails a constraint or its certificate; accepted: " + ", ".join(
            f"{''.join(g)} the NLP optimum with wn <= {alpha_used[g]:.3g} x the unconstrained one's"
            for g in group_list)
    note += f" ({len(iterations)} designs validated)"
    if not improved:
        note = "the start is returned: no design closer to the NLP optimum passed"
    if start_ok and not _better_or_equal(_objective(claims, objective), _objective(start_claims, objective),
                                         objective):
        candidate, claims, checks, cert = design, start_claims, start_checks, start_cert
        improved = False
        note = "no certified design better than the start was found: the start is returned"
    binding = {}
    for g in group_list:
        name = "".join(g)
        if alpha_used.get(g, 0.0) >= 1.0 - 1e-9 and g not in implicated_by:
            binding[name] = optimum[g].active or "bounds of wn, zeta, lambda"
        else:
            causes = implicated_by.get(g, [])
            binding[name] = causes[-1] if causes else (optimum[g].active or "none")
    if start_cert is None:  # for the comparison only
        start_cert = certify(design, rate=rate, attitude_lag=attitude_lag, fly=fly_certificate)
    tradeoff = []
    if sweep_points:
        tradeoff = _tradeoff(design, candidate, problems, group_list, rate, nlp_limits, limits, objective, missions,
                             fix, bounds, optimum, sweep_points, inner, models, extra)
    return TuneResult(design, candidate, objective, rate, attitude_lag, complete.name, limits, start_claims, claims,
                      start_checks, checks, cert, start_cert, iterations, {"".join(g): r for g, r in optimum.items()},
                      tradeoff, binding, improved, note)


def _tradeoff(design, tuned, problems, group_list, rate, nlp_limits, limits, objective, missions, fix, bounds,
              optimum, points, inner, models, extra=()):
    """Objective vs wn per group (the other groups at the tuned design), each point's active constraint.

    For the decay objective a point's value is the group's own slowest decay rate (the other group's
    would hide it); for tracking the missions' mean RMS error.
    """
    from .nlp import solve_group

    v = design.vehicle
    rows = []
    for g in group_list:
        w_start = design.axes[g[0]].natural_frequency
        w_opt = optimum[g].wn
        grid = np.linspace(0.6 * min(w_start, w_opt), 1.3 * max(w_start, w_opt), points)
        for w in grid:
            fixed = dict(fix or {})
            fixed["wn"] = float(w)
            res = solve_group(problems[g], v.mass, v.gravity, rate, nlp_limits, objective,
                              (float(w), *(_group_values(tuned, g)[1:])), missions, fixed, bounds)
            row = {"group": "".join(g), "wn": float(w), "zeta": res.zeta, "lam": res.lam, "nlp_feasible": res.success}
            if res.success:
                values = {gg: _group_values(tuned, gg) for gg in group_list}
                values[g] = (float(w), res.zeta, res.lam)
                claims = claim_values(_with_groups(design, values), rate, inner, missions, True, models, extra)
                checks = check_values(claims["values"], limits)
                failed = [r["name"] for r in checks if not r["passed"]]
                group_decay = min(claims["axes"][a]["decay"] for a in g)
                row.update(objective=group_decay if objective == "decay" else _objective(claims, objective),
                           decay=group_decay,
                           tracking=claims["values"].get("tracking"), failed=failed,
                           active=(failed[0] + " (violated)") if failed else (res.active or "none"))
            else:
                row.update(objective=None, decay=None, tracking=None, failed=[], active="infeasible: " + (
                    min(res.slacks, key=res.slacks.get) if res.slacks else "?"))
            rows.append(row)
    return rows

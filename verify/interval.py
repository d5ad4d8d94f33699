"""The certificate over an identified interval: every claim at the interval's corners and at sampled models.

A design whose ``[inner]`` channels carry an interval (``[inner.pitch.interval]``,
:attr:`quadsym.design.inner.InnerAxis.interval`) describes a set of vehicles, not one.
:func:`interval_models` gives the models certified:

- the point estimate (``"nominal"``);
- the corners, paired across channels: per channel the 2^k corners of its k bounded parameters,
  model j taking corner j (mod 2^k) of every channel, so 2^max(k) models visit every corner of
  every channel (the linear claims of axis x depend on the pitch channel only, y on roll, z on
  thrust, so each axis' claims are certified at every corner of its own box);
- ``samples`` models of a Latin hypercube over all bounded parameters together
  (``scipy.stats.qmc.LatinHypercube``, seeded).

:func:`certify_interval` certifies the design at each (:func:`quadsym.verify.certificate.certify`)
and keeps per claim its worst value over the models, naming the model it came from; a claim
passes only if it passes at every model.
"""

import math

__all__ = ["interval_models", "certify_interval", "certify_design", "worst_claims", "DEFAULT_SAMPLES"]

#: Latin-hypercube models certified beside the nominal model and the corners.
DEFAULT_SAMPLES = 8


def _bounded(inner):
    """``[(channel, key, lo, hi)]`` of every bounded parameter, in channel order."""
    from quadsym.design.inner import CHANNELS

    if inner.builtin:
        return []
    out = []
    for channel in CHANNELS:
        axis = getattr(inner, channel)
        if axis is not None:
            out += [(channel, key, lo, hi) for key, (lo, hi) in axis.interval.items()]
    return out


def _model(inner, values):
    """The inner model with ``values`` ({channel: {key: value}}) in place of the point estimate, intervals dropped."""
    from dataclasses import replace

    from quadsym.design.inner import CHANNELS

    channels = {}
    for channel in CHANNELS:
        axis = getattr(inner, channel)
        if axis is not None:
            channels[channel] = axis.at(values.get(channel, {}))
    return replace(inner, **channels)


def interval_models(inner, samples=DEFAULT_SAMPLES, seed=0):
    """The models of an inner model's interval that the certificate certifies (see the module docstring).

    Parameters
    ----------
    inner : quadsym.design.inner.InnerModel
        The design's inner model; without an interval only the nominal model is returned.
    samples : int, optional
        Latin-hypercube models (>= 0). Default :data:`DEFAULT_SAMPLES`.
    seed : int, optional
        Seed of the Latin hypercube. Default 0.

    Returns
    -------
    list of (str, dict, InnerModel)
        Label (``"nominal"``, ``"corner 1"``, ..., ``"sample 1"``, ...), the parameters that differ
        from the point estimate (``{channel: {key: value}}``, units of the keys) and the model
        (without intervals).

    Raises
    ------
    ParameterError
        ``samples`` not an integer >= 0.
    """
    import numpy as np

    from quadsym.common.errors import ParameterError

    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise ParameterError("samples", samples, "an integer >= 0 (models sampled in the interval)")
    nominal = _model(inner, {}) if not inner.builtin else inner
    out = [("nominal", {}, nominal)]
    bounded = _bounded(inner)
    if not bounded:
        return out
    per_channel = {}
    for channel, key, lo, hi in bounded:
        per_channel.setdefault(channel, []).append((key, lo, hi))
    corners = 2 ** max(len(keys) for keys in per_channel.values())
    for j in range(corners):
        values = {}
        for channel, keys in per_channel.items():
            k = j % (2 ** len(keys))
            values[channel] = {key: (hi if (k >> b) & 1 else lo) for b, (key, lo, hi) in enumerate(keys)}
        out.append((f"corner {j + 1}", values, _model(inner, values)))
    if samples:
        from scipy.stats import qmc

        unit = qmc.LatinHypercube(d=len(bounded), seed=seed).random(samples)
        lows = np.array([b[2] for b in bounded])
        highs = np.array([b[3] for b in bounded])
        points = qmc.scale(unit, lows, highs) if np.all(highs > lows) else lows + unit * (highs - lows)
        for j, point in enumerate(points):
            values = {}
            for (channel, key, _, _), value in zip(bounded, point):
                values.setdefault(channel, {})[key] = float(value)
            out.append((f"sample {j + 1}", values, _model(inner, values)))
    return out


def _worse(a, b):
    """True if claim ``a`` is worse than ``b`` (same name): failing before passing, then nearer its bound."""
    if a.passed != b.passed:
        return not a.passed
    va, vb = a.value, b.value
    if not math.isfinite(va) or not math.isfinite(vb):
        return not math.isfinite(va) and math.isfinite(vb)
    return va > vb if a.relation == "<=" else va < vb


def worst_claims(certificates, labels):
    """Per claim the worst over certificates of the same design at different inner models.

    Parameters
    ----------
    certificates : list of Certificate
        One per model, claims in the same order with the same names.
    labels : list of str
        The models' labels.

    Returns
    -------
    (list of Claim, list of dict)
        The claims (value the worst, passed only if it passes at every model) and per claim
        ``{"claim", "model", "value", "passed_everywhere", "failed_at"}`` (the models where it fails).

    Raises
    ------
    ValueError
        If the certificates' claims differ in names (not the same design).
    """
    from dataclasses import replace

    names = [c.name for c in certificates[0].claims]
    for cert in certificates[1:]:
        if [c.name for c in cert.claims] != names:
            raise ValueError("the certificates of the interval's models do not state the same claims")
    claims, worst = [], []
    for k in range(len(names)):
        column = [cert.claims[k] for cert in certificates]
        index = 0
        for j, claim in enumerate(column):
            if _worse(claim, column[index]):
                index = j
        everywhere = all(c.passed for c in column)
        claims.append(replace(column[index], passed=everywhere))
        worst.append({"claim": names[k], "model": labels[index], "value": column[index].value,
                      "passed_everywhere": everywhere,
                      "failed_at": [labels[j] for j, c in enumerate(column) if not c.passed]})
    return claims, worst


def certify_interval(design, rate=100.0, fly=True, samples=DEFAULT_SAMPLES, seed=0, on_model=None, campaign=0,
                     workers=1):
    """Certify a design at every model of its inner model's interval (:func:`interval_models`).

    Parameters
    ----------
    design : Design
        The design; its ``[inner]`` channels' intervals give the models.
    rate : float
        Controller rate (Hz).
    fly : bool
        Fly the certificate's scenarios at every model.
    samples : int, optional
        Latin-hypercube models. Default :data:`DEFAULT_SAMPLES`.
    seed : int, optional
        Their seed. Default 0.
    on_model : callable, optional
        Called with ``(index, count, label, certificate)`` after each model (progress).
    campaign : int, optional
        Campaign flights, at the nominal model only. Default 0.
    workers : int, optional
        Processes of the campaign.

    Returns
    -------
    Certificate
        The nominal model's certificate (margins, figures) with the claims the worst over the
        models; ``interval`` holds the models, how they were drawn and the worst model per claim.
    """
    from dataclasses import replace

    from .certificate import certify

    models = interval_models(design.inner, samples, seed)
    certificates, labels = [], []
    for index, (label, _, model) in enumerate(models):
        cert = certify(design.with_inner(model) if not design.inner.builtin else design, rate=rate, fly=fly,
                       campaign=campaign if index == 0 else 0, workers=workers)
        certificates.append(cert)
        labels.append(label)
        if on_model is not None:
            on_model(index, len(models), label, cert)
    nominal = certificates[0]
    if campaign:  # flown at the nominal model only: the other certificates do not have the claim
        certificates = [nominal] + [replace(c, claims=c.claims + [nominal.claims[-1]]) for c in certificates[1:]]
    claims, worst = worst_claims(certificates, labels)
    corners = sum(1 for label in labels if label.startswith("corner"))
    interval = {
        "point_estimate": False,
        "models": [{"label": label, "values": values, "inner": model.describe(), "passed": cert.passed}
                   for (label, values, model), cert in zip(models, certificates)],
        "corners": corners,
        "samples": len(labels) - 1 - corners,
        "sampling": f"Latin hypercube (scipy.stats.qmc.LatinHypercube, seed {seed})",
        "bounded": [{"channel": c, "key": k, "interval": [lo, hi]} for c, k, lo, hi in _bounded(design.inner)],
        "worst": worst,
    }
    return replace(nominal, claims=claims, design_name=design.name, interval=interval,
                   inner=design.inner.describe())


def certify_design(design, rate=100.0, attitude_lag=0.0, fly=True, on_claim=None, campaign=0, workers=1,
                   point_estimate=False, samples=DEFAULT_SAMPLES, seed=0):
    """``quadsym verify``'s certificate: over the interval when the design's inner model has one.

    Parameters
    ----------
    design : Design
        The design.
    rate : float
        Controller rate (Hz).
    attitude_lag : float
        The certificate's attitude lag (s), builtin inner loop only.
    fly : bool
        Fly the certificate's scenarios (at every model of the interval).
    campaign : int
        Campaign flights (at the nominal model).
    workers : int
        Processes of the campaign.
    on_claim : callable, optional
        Called with each claim as decided (the interval's claims once every model is certified).
    point_estimate : bool, optional
        Certify the point estimate only, even with an interval (labelled so). Default False.
    samples, seed : int, optional
        Latin-hypercube models and their seed (:func:`interval_models`).

    Returns
    -------
    Certificate
        :func:`certify_interval`'s with an interval (and not ``point_estimate``), else
        :func:`~quadsym.verify.certificate.certify`'s, whose ``interval`` says which point estimate it is.
    """
    from dataclasses import replace

    from quadsym.common import progress

    from .certificate import certify

    if not design.inner.has_interval or point_estimate:
        cert = certify(design, rate=rate, attitude_lag=attitude_lag, fly=fly, on_claim=on_claim, campaign=campaign,
                       workers=workers)
        if design.inner.has_interval:
            cert = replace(cert, interval={"point_estimate": True, "reason": "the design's [inner] interval is not "
                                           "certified (--point-estimate)"})
        return cert
    count = len(interval_models(design.inner, samples, seed))
    with progress.bar(count, "models of the interval", "model") as bar:
        cert = certify_interval(design, rate=rate, fly=fly, samples=samples, seed=seed, campaign=campaign,
                                workers=workers, on_model=lambda *_: bar.update())
    if on_claim is not None:
        for claim in cert.claims:
            on_claim(claim)
    return cert

"""A verified claim: what was measured, the bound it must meet, and whether it does."""

from dataclasses import dataclass

__all__ = ["Claim"]


@dataclass(frozen=True)
class Claim:
    """One checked statement.

    Parameters
    ----------
    name : str
        What is claimed, e.g. "x: outer-loop roots at the designed locations".
    passed : bool
        Whether the claim holds (the checker decides; not recomputed here).
    value : float
        The measured quantity.
    bound : float
        The bound ``value`` is compared with.
    relation : {"<=", ">="}
        How: ``value <= bound`` (the default) or ``value >= bound``.
    """

    name: str
    passed: bool
    value: float
    bound: float
    relation: str = "<="

    def to_dict(self):
        """Plain-JSON view (numpy scalars converted).

        Returns
        -------
        dict
            ``name``, ``passed``, ``value``, ``bound``, ``relation``; a value
            or bound that is not finite becomes None (strict JSON).
        """
        import math

        finite = lambda x: float(x) if math.isfinite(float(x)) else None  # noqa: E731 - strict JSON
        return {"name": self.name, "passed": bool(self.passed), "value": finite(self.value),
                "bound": finite(self.bound), "relation": self.relation}

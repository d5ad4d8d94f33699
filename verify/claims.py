"""A verified claim: what was measured, the bound it must meet, and whether it does."""

from dataclasses import dataclass

__all__ = ["Claim"]


@dataclass(frozen=True)
class Claim:
    """One checked statement.

    Attributes
    ----------
    name : str
        What is claimed, e.g. "x: outer-loop roots at the designed locations".
    passed : bool
    value : float
        The measured quantity.
    bound : float
        The bound ``value`` must not exceed.
    """

    name: str
    passed: bool
    value: float
    bound: float

    def to_dict(self):
        """Plain-JSON view (numpy scalars converted)."""
        return {"name": self.name, "passed": bool(self.passed), "value": float(self.value), "bound": float(self.bound)}

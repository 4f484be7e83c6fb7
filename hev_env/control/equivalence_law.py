"""ECMS's adaptive equivalence factor: the law the ``ecms`` controller drives by, and the base the
environment's ``equivalence_residual`` action design adds the agent's change to.

Each control step

    s = s0 + soc_gain * (target - soc) + integral,   integral += soc_integral_gain * (target - soc) dt

with the integral bounded by +-``soc_integral_limit`` (anti-windup) and s floored at 0. The
target is ``soc_target`` at rest, lowered at speed by the share ``regen_reserve`` of the car's
kinetic energy (``SocTarget``): braking will bring that charge back. The proportional term keeps
the battery charge-sustaining; the slow integral adapts s0 to the cycle.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Mapping

from ..errors import ConfigError
from ..schema import load, non_negative, number, positive
from .supervisory import SocTarget


@dataclass(frozen=True)
class EquivalenceLaw:
    """The law's terms, checked as agents/ecms.py's EcmsConfig checks the same names."""

    equivalence_factor: float = positive()  # s0: J of fuel per J of battery chemical energy
    soc_gain: float = non_negative()  # ds / d(target - soc)
    soc_integral_gain: float = non_negative()  # [1/s]
    soc_integral_limit: float = non_negative()
    soc_target: float = number(0.0, 1.0)  # at rest
    regen_reserve: float = number(0.0, 1.0)  # share of the kinetic energy kept free at speed

    @classmethod
    def from_mapping(cls, values: Mapping, base: "EquivalenceLaw | None" = None) -> "EquivalenceLaw":
        """``base`` with the entries of ``values`` over it (with no base, ``values`` gives all six)."""
        if not isinstance(values, Mapping):
            raise ConfigError(f"equivalence_law = {str(values)[:60]} is not allowed: expected a mapping of "
                              f"{', '.join(f.name for f in fields(cls))}")
        return load(cls, {**({} if base is None else asdict(base)), **values}, "equivalence_law")


# The shipped ECMS's law per vehicle (agents/ecms.yaml, tuned by scripts/tune_ecms.py; a test keeps
# them equal): the base of equivalence_residual for these vehicles.
SHIPPED_LAWS = {
    "escape_hybrid_2005": EquivalenceLaw(2.95, 28.0, 0.003, 0.5, 0.60, 0.6),
    "prius_2010": EquivalenceLaw(2.75, 28.0, 0.003, 0.5, 0.60, 0.6),
}


def shipped_law(vehicle_name: str, overrides: Mapping | None = None) -> EquivalenceLaw:
    """The shipped law of a vehicle, with ``overrides``; a vehicle without one needs all six terms."""
    base = SHIPPED_LAWS.get(vehicle_name)
    if base is None and (not isinstance(overrides, Mapping) or set(overrides) < {f.name for f in fields(EquivalenceLaw)}):
        raise ConfigError(f"vehicle {vehicle_name!r} has no shipped ECMS law (shipped: {', '.join(SHIPPED_LAWS)}): "
                          f"give equivalence_law with all of {', '.join(f.name for f in fields(EquivalenceLaw))}")
    return EquivalenceLaw.from_mapping({} if overrides is None else overrides, base)


class AdaptiveEquivalence:
    """The law's factor, step by step (see the module docstring); :meth:`reset` clears the integral."""

    def __init__(self, vehicle, law: EquivalenceLaw, control_dt_s: float):
        self.law, self.dt = law, float(control_dt_s)
        self._target = SocTarget.for_vehicle(vehicle, law.soc_target, law.regen_reserve)
        self.reset()

    def reset(self) -> None:
        self._integral = 0.0

    def __call__(self, speed_mps: float, soc: float) -> float:
        """The factor s for this step (advances the integral term)."""
        s, self._integral = self._step(speed_mps, soc)
        return s

    def peek(self, speed_mps: float, soc: float) -> float:
        """The factor this step would give, the integral left where it is (a label's base)."""
        return self._step(speed_mps, soc)[0]

    def _step(self, speed_mps: float, soc: float) -> tuple[float, float]:
        c = self.law
        error = self._target(speed_mps) - soc
        lim = c.soc_integral_limit
        integral = min(max(self._integral + c.soc_integral_gain * error * self.dt, -lim), lim)
        return max(c.equivalence_factor + c.soc_gain * error + integral, 0.0), integral

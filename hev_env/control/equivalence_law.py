"""ECMS's adaptive equivalence factor: the law the ``ecms`` controller drives by, and the base the
environment's ``equivalence_residual`` action design adds the agent's change to.

Each control step

    s = s0 + soc_gain * (target - soc) + integral,   integral += soc_integral_gain * (target - soc) dt

with the integral bounded by +-``soc_integral_limit`` (anti-windup) and s floored at 0. The
target is ``soc_target`` at rest, lowered at speed by the share ``regen_reserve`` of the car's
kinetic energy (``SocTarget``): braking will bring that charge back. The proportional term keeps
the battery charge-sustaining; the slow integral adapts s0 to the cycle.

While the low-level control holds a cold engine on to warm it up, only the share
``warm_up_feedback`` of the error acts in both terms (the shipped laws: none, so s = s0 + the
integral, held). The engine runs then whatever the factor says, so the energy it makes beyond the
wheels' need is stored at the cycle's own price instead of being refused as soon as the SOC rises
above the target. (Holding instead the error the warm-up began with does worse from SOC 0.5 and
0.7: the factor then ignores how far the SOC moves.) When the warm-up ends, the surplus it left
above the target is added to the target and released with the time constant
``warm_up_release_s`` (0: at once): the feedback spends it over the next minutes rather than in
one electric burst. On the Escape's cold cycles the two are worth about 3 points of % of DP on
NEDC, 1.3 on WLTC, 1 on the UDDS and FTP-75 and up to 8 on short urban ones (docs/model.md §14).
"""

from __future__ import annotations

import math
from dataclasses import MISSING, asdict, dataclass, fields
from typing import Mapping

from ..errors import ConfigError
from ..schema import load, non_negative, number, positive
from .supervisory import SocTarget


@dataclass(frozen=True)
class EquivalenceLaw:
    """The law's terms, checked as agents/ecms.py's EcmsConfig checks the same names (which
    requires the two warm-up terms too: an ECMS file says what it wants)."""

    equivalence_factor: float = positive()  # s0: J of fuel per J of battery chemical energy
    soc_gain: float = non_negative()  # ds / d(target - soc)
    soc_integral_gain: float = non_negative()  # [1/s]
    soc_integral_limit: float = non_negative()
    soc_target: float = number(0.0, 1.0)  # at rest
    regen_reserve: float = number(0.0, 1.0)  # share of the kinetic energy kept free at speed
    # share of the error acting while a cold engine is held on. The defaults of this and the next
    # are the law before they existed, so that a policy recording six terms drives as it was trained.
    warm_up_feedback: float = number(0.0, 1.0, default=1.0)
    # [s] time constant over which the SOC the warm-up left above the target is spent (0: at once)
    warm_up_release_s: float = non_negative(default=0.0)

    @classmethod
    def from_mapping(cls, values: Mapping, base: "EquivalenceLaw | None" = None) -> "EquivalenceLaw":
        """``base`` with the entries of ``values`` over it (with no base, ``values`` gives every term without a default)."""
        if not isinstance(values, Mapping):
            raise ConfigError(f"equivalence_law = {str(values)[:60]} is not allowed: expected a mapping of "
                              f"{', '.join(f.name for f in fields(cls))}")
        return load(cls, {**({} if base is None else asdict(base)), **values}, "equivalence_law")


# The shipped ECMS's law per vehicle (agents/ecms.yaml, tuned by scripts/tune_ecms.py; a test keeps
# them equal): the base of equivalence_residual for these vehicles.
SHIPPED_LAWS = {
    "escape_hybrid_2005": EquivalenceLaw(
        equivalence_factor=2.95, soc_gain=28.0, soc_integral_gain=0.003, soc_integral_limit=0.5, soc_target=0.60,
        regen_reserve=0.6, warm_up_feedback=0.0, warm_up_release_s=150.0),
    "prius_2010": EquivalenceLaw(
        equivalence_factor=2.75, soc_gain=28.0, soc_integral_gain=0.003, soc_integral_limit=0.5, soc_target=0.60,
        regen_reserve=0.6, warm_up_feedback=0.0, warm_up_release_s=200.0),
}
REQUIRED_TERMS = tuple(f.name for f in fields(EquivalenceLaw) if f.default is MISSING)


def shipped_law(vehicle_name: str, overrides: Mapping | None = None) -> EquivalenceLaw:
    """The law a vehicle drives by, given ``overrides``: with every term that has no default, a
    whole law of its own (what a trained policy or a run's config records; a term it lacks takes
    its default, the law before that term existed); otherwise the vehicle's shipped law with these
    terms changed (a vehicle without one must give a whole law)."""
    whole = isinstance(overrides, Mapping) and set(REQUIRED_TERMS) <= set(overrides)
    base = SHIPPED_LAWS.get(vehicle_name)
    if base is None and not whole:
        raise ConfigError(f"vehicle {vehicle_name!r} has no shipped ECMS law (shipped: {', '.join(SHIPPED_LAWS)}): "
                          f"give equivalence_law with all of {', '.join(REQUIRED_TERMS)}")
    return EquivalenceLaw.from_mapping({} if overrides is None else overrides, None if whole else base)


class AdaptiveEquivalence:
    """The law's factor, step by step (see the module docstring); :meth:`reset` clears its state
    (the integral, and the warm-up's surplus being released)."""

    def __init__(self, vehicle, law: EquivalenceLaw, control_dt_s: float):
        self.law, self.dt = law, float(control_dt_s)
        self._target = SocTarget.for_vehicle(vehicle, law.soc_target, law.regen_reserve)
        tau = law.warm_up_release_s
        self._keep = math.exp(-self.dt / tau) if tau > 0.0 else 0.0  # of the surplus, per step
        self.reset()

    def reset(self) -> None:
        self._state = (0.0, 0.0, False)  # integral, surplus above the target, warming up last step

    def __call__(self, speed_mps: float, soc: float, warm_up: bool = False) -> float:
        """The factor s for this step (advances the law's state); ``warm_up``: the low-level
        control holds the cold engine on (``SupervisoryInput.warm_up``)."""
        s, self._state = self._step(speed_mps, soc, warm_up)
        return s

    def peek(self, speed_mps: float, soc: float, warm_up: bool = False) -> float:
        """The factor this step would give, the law's state left where it is (a label's base)."""
        return self._step(speed_mps, soc, warm_up)[0]

    def _step(self, speed_mps: float, soc: float, warm_up: bool) -> tuple[float, tuple]:
        c = self.law
        integral, surplus, was_warming = self._state
        target = self._target(speed_mps)
        if was_warming and not warm_up and self._keep:  # the warm-up just ended: release what it stored slowly
            surplus = max(soc - target, 0.0)
        error = target + surplus - soc
        if warm_up:
            error *= c.warm_up_feedback
        lim = c.soc_integral_limit
        integral = min(max(integral + c.soc_integral_gain * error * self.dt, -lim), lim)
        s = max(c.equivalence_factor + c.soc_gain * error + integral, 0.0)
        return s, (integral, surplus * self._keep, warm_up)

"""The environment's reward: named terms, each a weight times a physical quantity of the step.

    fuel           - w_fuel * fuel burnt in the step [g]
    battery        - w_battery * the fuel [g] that would put back the battery chemical energy used
                   in the step (negative use, charging, earns it); the benchmark's SOC correction
    soc            - w_soc * (soc - target)^2 at the end of the step, where the target is
                   soc_target less the share regen_reserve of the car's kinetic energy (as SOC)
                   that braking will return: at rest the target is soc_target, at speed lower
    overrides      - w_overrides * number of protections that overrode the action this step
    speed_error    - w_speed_error * (target - speed)^2 at the end of the step [(m/s)^2]
    engine_starts  - w_engine_starts * engine starts in the step
    terminal_soc   at the end of the cycle, - w_terminal_soc * the fuel [g] that would restore the
                   battery energy used over the whole episode: the battery term given at once at
                   the end instead of step by step (off by default; both on would count it twice)

The sum is the reward; ``info["reward_terms"]`` carries every term. With the default weights the
fuel and battery terms of an episode add up to minus its SOC-corrected fuel in grams, the
benchmark's own measure, booked as it happens so that each decision sees its cost at once (a
cost only at the end of a 30 min cycle is invisible through a discount of 0.99 per step). The
small soc term is the feedback that keeps the battery charge-sustaining: like the SOC-feedback
gain of an adaptive ECMS, it makes charge worth more when the SOC is low.

"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Mapping

import numpy as np

from ..control.layout import OVERRIDE_NAMES
from ..errors import ConfigError


@dataclass(frozen=True)
class RewardWeights:
    fuel: float = 1.0  # per g: the episode reward is about minus the grams of fuel
    battery: float = 1.0  # per g-equivalent of battery chemical energy used
    soc: float = 30.0  # per unit SOC squared: 0.05 off target costs 0.075 g-equivalent per step
    overrides: float = 0.1  # per protection that acted
    speed_error: float = 0.0  # tracking is the driver's job; raise it to penalise sluggish plans
    engine_starts: float = 0.5  # per start: about the fuel of a start, and wear
    terminal_soc: float = 0.0  # per g-equivalent of battery energy used over the episode (at its end)
    soc_target: float = 0.6  # at rest
    regen_reserve: float = 0.3  # share of the kinetic energy kept free at speed (as ECMS; the rule uses 0.6): a tuned reserve

    @classmethod
    def from_mapping(cls, values: Mapping[str, float] | None) -> "RewardWeights":
        if not values:
            return cls()
        known = {f.name for f in fields(cls)}
        for key, value in values.items():
            if key not in known:
                raise ConfigError(f"reward_weights: {key!r} is not a known term; allowed: {', '.join(sorted(known))}")
            if not isinstance(value, (int, float)) or isinstance(value, bool) or value != value:
                raise ConfigError(f"reward_weights: {key} = {value!r} is not allowed: expected a number")
        return replace(cls(), **{k: float(v) for k, v in values.items()})


_BITS_SET_LIST = [bin(flags).count("1") for flags in range(1 << len(OVERRIDE_NAMES))]  # protections per flag word
_BITS_SET = np.array(_BITS_SET_LIST)

TERMS = ("fuel", "battery", "soc", "overrides", "speed_error", "engine_starts", "terminal_soc")


def reward_terms(w: RewardWeights, fuel_g, battery_fuel_g, soc, target, overrides, speed_error, starts,
                 episode_battery_fuel_g, ended) -> dict:
    """The terms of one step; ``target`` is the SOC target at the car's speed
    (:class:`~hev_env.control.SocTarget` of ``soc_target`` and ``regen_reserve``), the terminal
    term is booked where ``ended``. Numbers give numbers; arrays (one entry per vehicle of a
    batch) give arrays, by the same arithmetic."""
    batch = isinstance(ended, np.ndarray)
    off = soc - target
    return {
        "fuel": -w.fuel * fuel_g,
        "battery": -w.battery * battery_fuel_g,
        "soc": -w.soc * (off * off),  # (a product: Python's ** 2 and numpy's can differ in the last bit)
        "overrides": -w.overrides * (_BITS_SET[overrides] if batch else _BITS_SET_LIST[overrides]),
        "speed_error": -w.speed_error * speed_error * speed_error,
        "engine_starts": -w.engine_starts * starts,
        "terminal_soc": np.where(ended, -w.terminal_soc * episode_battery_fuel_g, 0.0) if batch
        else (-w.terminal_soc * episode_battery_fuel_g if ended else 0.0),
    }

"""The environment's reward: named terms, each a weight times a physical quantity of the step.

    fuel           - w_fuel * fuel burnt in the step [g]
    soc            - w_soc * (soc - soc_target)^2 at the end of the step
    overrides      - w_overrides * number of protections that overrode the action this step
    speed_error    - w_speed_error * (target - speed)^2 at the end of the step [(m/s)^2]
    engine_starts  - w_engine_starts * engine starts in the step
    terminal_soc   at the end of the cycle, - w_terminal_soc * the fuel [g] that would restore the
                   battery energy used over the episode (negative use earns it back); the same
                   SOC correction as the benchmark's

The sum is the reward; ``info["reward_terms"]`` carries every term.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Mapping

from ..errors import ConfigError


@dataclass(frozen=True)
class RewardWeights:
    fuel: float = 1.0  # per g: the episode reward is about minus the grams of fuel
    soc: float = 500.0  # per unit SOC squared: 0.1 off target costs 5 g-equivalent per step
    overrides: float = 0.1  # per protection that acted
    speed_error: float = 0.0  # tracking is the driver's job; raise it to penalise sluggish plans
    engine_starts: float = 0.5  # per start: about the fuel of a start, and wear
    terminal_soc: float = 1.0  # per g-equivalent of battery energy used (at episode end)
    soc_target: float = 0.6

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


TERMS = ("fuel", "soc", "overrides", "speed_error", "engine_starts", "terminal_soc")


def reward_terms(w: RewardWeights, fuel_g: float, soc: float, overrides: int, speed_error: float, starts: int,
                 terminal_fuel_g: float | None) -> dict[str, float]:
    terms = {
        "fuel": -w.fuel * fuel_g,
        "soc": -w.soc * (soc - w.soc_target) ** 2,
        "overrides": -w.overrides * bin(int(overrides)).count("1"),
        "speed_error": -w.speed_error * speed_error * speed_error,
        "engine_starts": -w.engine_starts * starts,
        "terminal_soc": -w.terminal_soc * terminal_fuel_g if terminal_fuel_g is not None else 0.0,
    }
    return terms

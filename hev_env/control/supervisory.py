"""The supervisory controller interface: where a rule, ECMS, DP or an RL agent plugs in.

Once per control step the simulation hands the controller a :class:`SupervisoryInput` and gets
back a :class:`SupervisoryCommand`: the engine power request (zero, or at most the low-level
control's ``min_engine_request_w``: engine off, EV) and the generator-brake request. The
low-level control does the rest.

Two parts of the supervisory law are shared by every controller and the environment, and
defined here once:

* :class:`CandidateSet`, the discrete commands ECMS and the DP choose from and the
  environment's discrete action space: engine off, then engine powers in power-split mode and,
  with a generator brake, the same powers in parallel mode;
* :class:`SocTarget`, the SOC a charge-sustaining controller steers to: lower at speed by a
  share of the car's kinetic energy, the charge that braking will return.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .accounting import kinetic_soc_per_speed_squared
from .operating_line import operating_line

CANDIDATE_MIN_POWER_W = 4000.0  # the smallest engine power of the candidate set (EST: below it the line is inefficient)
CANDIDATE_POWER_LEVELS = 24  # engine powers per mode: the environment's designs' default (ECMS takes 96, the DP 48)


class SupervisoryInput(NamedTuple):
    """What the supervisory controller sees before each control step."""

    time_s: float
    speed_mps: float
    target_speed_mps: float
    target_speed_next_mps: float  # the cycle's target one control step ahead
    accel_mps2: float
    demand_power_w: float  # the driver's wheel power demand at the end of the last step
    grade: float
    soc: float
    battery_temp_c: float
    discharge_limit_w: float
    charge_limit_w: float
    engine_on: bool
    engine_speed_rad_s: float
    gen_brake_locked: bool
    engine_temp_c: float  # the engine's coolant (lumped with the block)
    warm_up: bool  # the low-level control holds the engine on to warm it up (docs/model.md §13.2)


class SupervisoryCommand(NamedTuple):
    """The supervisory controller's request for the next control step."""

    engine_power_w: float  # W; at most the low-level control's min_engine_request_w: engine off
    gen_brake: bool = False


class SupervisoryController:
    """Base class: override :meth:`act`; :meth:`reset` is called before each run."""

    name = "controller"

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        pass

    def act(self, inputs: SupervisoryInput) -> SupervisoryCommand:
        raise NotImplementedError


@dataclass(frozen=True, eq=False)
class CandidateSet:
    """Engine off, ``levels`` engine powers evenly from ``min_power_w`` to the engine's peak in
    power-split mode and, on a vehicle with a generator brake, the same powers in parallel mode:
    index 0 is EV, 1..levels split, levels+1..2 levels parallel."""

    power_w: np.ndarray
    parallel: np.ndarray

    @classmethod
    def build(cls, max_power_w: float, has_gen_brake: bool, levels: int = CANDIDATE_POWER_LEVELS,
              min_power_w: float = CANDIDATE_MIN_POWER_W) -> "CandidateSet":
        powers = np.linspace(min_power_w, max_power_w, int(levels))
        modes = 2 if has_gen_brake else 1
        return cls(np.concatenate([[0.0], np.tile(powers, modes)]),
                   np.concatenate([[False], np.repeat([False, True][:modes], powers.size)]))

    @classmethod
    def for_vehicle(cls, vehicle, levels: int = CANDIDATE_POWER_LEVELS,
                    min_power_w: float = CANDIDATE_MIN_POWER_W) -> "CandidateSet":
        return cls.build(operating_line(vehicle.engine).max_power_w, vehicle.generator_brake.capacity_nm > 0, levels,
                         min_power_w)

    @property
    def size(self) -> int:
        return int(self.power_w.size)

    @property
    def engine_on(self) -> np.ndarray:
        return self.power_w > 0.0

    def command(self, k: int) -> SupervisoryCommand:
        return SupervisoryCommand(float(self.power_w[k]), bool(self.parallel[k]))


@dataclass(frozen=True)
class SocTarget:
    """``at_rest`` less ``regen_reserve`` of the car's kinetic energy as SOC: at speed a
    charge-sustaining controller keeps room for the charge braking will bring back."""

    at_rest: float
    regen_reserve: float
    kinetic_soc_per_v2: float  # the kinetic energy as SOC per (m/s)^2, at the target

    @classmethod
    def for_vehicle(cls, vehicle, at_rest: float, regen_reserve: float) -> "SocTarget":
        return cls(at_rest, regen_reserve, kinetic_soc_per_speed_squared(vehicle, at_rest))

    def __call__(self, speed_mps: float) -> float:
        return self.at_rest - self.regen_reserve * self.kinetic_soc_per_v2 * speed_mps * speed_mps

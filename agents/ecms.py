"""Equivalent consumption minimisation strategy (ECMS) with an adaptive equivalence factor and
start/stop hysteresis.

Each control step it sets the equivalence factor by the adaptive law of
``hev_env.control.equivalence_law``

    s = s0 + soc_gain * (target - soc) + soc_integral_gain * integral of (target - soc) dt

and takes the operating point of least ``fuel power + s * battery chemical power`` over its
candidate set, with start/stop hysteresis (``hev_env.control.equivalent_fuel``, the minimisation
the environment's ``equivalence_factor`` action design uses too). The SOC feedback (proportional
plus a slow, bounded integral that adapts s0 to the cycle) makes it charge-sustaining; while a
cold engine is held on to warm up it rests (``warm_up_feedback``), so that the energy the engine
must make then is stored for later electric driving instead of refused. The target
is lowered at speed by the share of the kinetic energy braking will return; what braking returns
varies (0.3-0.6 of it on the built-in cycles' last stops), and a cycle may end after any stop, so
the feedback is stiff enough to end each of its twenty training cycles (mixed and urban random
ones) within 0.015 of its initial SOC. A weaker one saves up to 0.5 % of fuel and ends some cycles
0.02-0.06 off; city driving needs a higher s0 than highway driving (``ecms.yaml``,
``scripts/tune_ecms.py``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from hev_env.control import SupervisoryCommand, SupervisoryController, SupervisoryInput
from hev_env.control.equivalence_law import AdaptiveEquivalence, EquivalenceLaw
from hev_env.control.equivalent_fuel import EquivalentFuelChooser
from hev_env.schema import non_negative, number, positive

from .config import Configured, load_agent_config


@dataclass(frozen=True, kw_only=True)
class EcmsConfig:
    equivalence_factor: float = positive()
    soc_gain: float = non_negative()
    soc_integral_gain: float = non_negative()
    soc_integral_limit: float = non_negative()
    soc_target: float = number(0.0, 1.0)
    regen_reserve: float = number(0.0, 1.0)
    warm_up_feedback: float = number(0.0, 1.0)
    warm_up_release_s: float = non_negative()
    power_levels: int = number(2, 200, integer=True)
    candidate_min_power_w: float = non_negative()
    start_penalty_g: float = non_negative()
    stop_penalty_g: float = non_negative()


def load_ecms_config(source: str | Path | Mapping | None = None, overrides: Mapping[str, Any] | None = None,
                     vehicle: str | None = None) -> EcmsConfig:
    """The shipped ``ecms.yaml`` (or a file or mapping), with the entries under ``vehicles:`` for
    ``vehicle`` applied, then ``overrides``."""
    return load_agent_config(EcmsConfig, "ecms.yaml", source, overrides, vehicle)


def law_of(config: EcmsConfig) -> EquivalenceLaw:
    """The adaptive law's terms of an ECMS configuration."""
    return EquivalenceLaw(**{f.name: getattr(config, f.name) for f in dataclasses.fields(EquivalenceLaw)})


class ECMS(Configured, SupervisoryController):
    name = "ecms"
    config_class, shipped = EcmsConfig, "ecms.yaml"

    def __init__(self, config: EcmsConfig | str | Path | Mapping | None = None):
        super().__init__(config)

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        self.configure_for(vehicle)
        c = self.config
        self.chooser = EquivalentFuelChooser(vehicle, control_dt_s, c.power_levels, c.candidate_min_power_w,
                                             c.start_penalty_g, c.stop_penalty_g)
        self.law = AdaptiveEquivalence(vehicle, law_of(c), control_dt_s)

    def equivalence(self, s: SupervisoryInput) -> float:
        """The equivalence factor s for this step (advances the integral term)."""
        return self.law(s.speed_mps, s.soc, s.warm_up)

    def act(self, s: SupervisoryInput) -> SupervisoryCommand:
        return self.chooser.choose(s, self.equivalence(s))

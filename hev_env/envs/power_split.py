"""The Gymnasium environment: the agent is the supervisory vehicle system controller."""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any, Mapping

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..control import SocTarget, accounting
from ..control.layout import OVERRIDE_NAMES
from ..control.supervisory import CANDIDATE_POWER_LEVELS
from ..control.equivalence_law import REQUIRED_TERMS, shipped_law
from ..control.operating_line import operating_line
from ..cycles import Cycle, load_cycle
from ..cycles.synthetic import STYLES, synthetic_cycle
from ..errors import ConfigError, PlantFault
from ..params import DEFAULT_VEHICLE, Vehicle, load_vehicle
from ..plant.layout import MODE_NAMES
from ..plant.plant import DEFAULT_DT_S, check_engine_temp
from ..simulation import DriveSession
from ..units import KELVIN, RPM
from . import observation as OBS
from .actions import ActionMap, FactorChooser, check_time_constant
from .reward import TERMS, RewardWeights, reward_terms

TRAINING_CYCLES = ("udds", "hwfet", "stop_and_go")
RANDOMIZE_KEYS = {  # key: (what it draws, the range its values must lie in)
    "soc_initial": ("(low, high) initial SOC", (0.0, 1.0)),
    "mass_fraction": ("(low, high) relative change of the test mass, e.g. (-0.05, 0.1)", (-0.5, 1.0)),
    "grade": ("(low, high) constant grade added to the cycle's, rise over run", (-0.3, 0.3)),
    "ambient_temp_c": ("(low, high) ambient and initial battery temperature", (-50.0, 60.0)),
    "speed_scale": ("(low, high) factor on the target speed trace", (0.1, 3.0)),
}


def _fresh(cycle) -> bool:
    """``cycle`` asks for a fresh random draw each episode (``"synthetic"``, ``"urban"``)."""
    return isinstance(cycle, str) and cycle in STYLES


def _soc_number(value, name: str) -> float:
    """An initial SOC given as a number (its range is the battery's to check, at reset)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) or not np.isfinite(value):
        raise ConfigError(f"{name} = {str(value)[:40]!r} is not allowed: expected a number, the initial SOC as a fraction")
    return float(value)


class PowerSplitHEVEnv(gym.Env):
    """Energy management of a power-split hybrid (Prius / Escape Hybrid type) over a drive cycle.

    ## Description

    The forward-facing plant of Syed et al. (IEEE TVT 2006) - engine, two electric machines,
    planetary gear set, battery, brakes, compliant driveline, tyres, road load - steps at its
    fixed plant rate (2 ms by default). A driver model follows the cycle's target speed with the
    pedals; deterministic low-level control places the engine on its least-fuel operating line,
    holds its speed with MG1, gives the driver's wheel torque with MG2, blends regenerative and
    friction braking and protects the battery. The agent plays the supervisory controller: every
    ``control_dt_s`` (1 s by default) it chooses the engine power request and the
    generator-brake command, held while the plant, driver and low-level control run their
    substeps.

    ## Action Space

    ``Box(-1, 1, (2,), float32)`` (``continuous=True``, the default):

    | index | action | mapping |
    |---|---|---|
    | 0 | engine power request | ``P_min + a0 (P_max - P_min)`` W for ``a0 > 0``, ``P_max`` the engine's peak power (99 kW on the Escape), ``P_min`` = ``action_min_power_w`` (0); ``a0 <= 0`` (and requests below the low-level threshold, 500 W) is engine off: EV |
    | 1 | generator brake | ``a1 > 0`` asks for parallel mode (engaged only near synchronous MG1 speed, with the engine on) |

    ``Discrete(1 + 2 * power_levels)`` (``continuous=False``; ``1 + power_levels`` on a vehicle
    without a generator brake): 0 is engine off, ``1 .. power_levels`` ask for engine powers evenly
    from 4 kW to ``P_max`` in power-split mode, the rest the same powers in parallel mode: the
    kind of candidate set ECMS (96 powers) and the DP (48) choose from (``hev_env.envs.actions``).

    ``action_mode="torque_split"``: ``Box(-1, 1, (2,), float32)``, ``a0`` the share ``u = a0 + 1``
    (0 to 2) of the driver's wheel power demand (at the end of the last step) that the engine path
    delivers (the engine is asked for ``u`` times it; ``u > 1`` charges with the surplus, no demand
    asks for nothing), ``a1`` the generator brake as above (``hev_env.envs.actions``).

    ``action_mode="equivalence_factor"``: ``Box(-1, 1, (1,), float32)``, ``a0`` ECMS's equivalence
    factor ``s`` (1 at -1 to 5 at +1); the operating point of least fuel power + s * battery
    chemical power over the chooser's candidate set (``power_levels``) is taken, with ECMS's start/stop hysteresis
    (``hev_env.control.equivalent_fuel``): RL-adapted ECMS. ``action_mode="equivalence_factor_soc"``:
    ``Box(-1, 1, (2,), float32)``, the same with ECMS's SOC feedback, ``a0`` its base factor and
    ``a1`` its SOC reference (0.4 at -1 to 0.8 at +1): ``s = max(s0 + 20 (reference - soc), 0)``.
    ``action_mode="equivalence_residual"``: ``Box(-1, 1, (1,), float32)``, ``a0`` a change of
    ``0.5 a0`` to the factor of the shipped ECMS's adaptive law (``hev_env.control.equivalence_law``,
    its SOC feedback included; ``equivalence_law`` overrides its terms), the point chosen as
    above: ``a0 = 0`` drives as the shipped ECMS does (without ``factor_time_constant_s``).

    Infeasible requests (more than the engine, MG1 or the battery can take, a generator brake far
    from synchronous speed, EV at the SOC floor) are corrected by the low-level protections and
    listed in ``info["overrides"]``. A NaN or infinite action raises ``ValueError``.

    ## Observation Space

    ``Box(-1, 1, (18,), float32)``: each physical value mapped linearly from its range to
    [-1, 1] and clipped (``hev_env.envs.observation``; ``info`` carries the physical values):

    | index | observation | unit | physical range mapped to [-1, 1] |
    |---|---|---|---|
    | 0 | speed | m/s | -5 .. 45 |
    | 1 | target_speed | m/s | 0 .. 45 |
    | 2-5 | target speed in 1, 2, 5, 10 s | m/s | 0 .. 45 |
    | 6 | acceleration | m/s^2 | -5 .. 5 |
    | 7 | demand_power (the driver's, at the wheels) | kW | -150 .. 150 |
    | 8 | soc | fraction | 0 .. 1 |
    | 9 | battery_temp | degC | -30 .. 70 |
    | 10 | engine_on | 0/1 | 0 .. 1 |
    | 11 | engine_speed | rpm | 0 .. 7000 |
    | 12 | gen_brake_locked | 0/1 | 0 .. 1 |
    | 13 | grade | rise/run | -0.3 .. 0.3 |
    | 14 | discharge_limit | kW | 0 .. 100 |
    | 15 | charge_limit | kW | 0 .. 100 |
    | 16 | engine_temp (coolant and block) | degC | -30 .. 120 |
    | 17 | warm_up (the low-level control holds the cold engine on) | 0/1 | 0 .. 1 |

    There is deliberately no clock or progress through the cycle: a policy should act on the
    state of the car and the road ahead, not learn where in one schedule it is.

    ## Rewards

    A sum of named terms, each a weight (``reward_weights``) times a physical quantity of the step,
    copied into ``info["reward_terms"]`` (``hev_env.envs.reward``):

    | term | value | default weight |
    |---|---|---|
    | fuel | - w * fuel burnt in the step [g] | 1 |
    | battery | - w * fuel [g] equivalent to the battery chemical energy used in the step (the benchmark's SOC correction; charging earns it) | 1 |
    | soc | - w * (soc - target)^2, the target ``soc_target`` (0.6) at rest, lowered at speed by ``regen_reserve`` (0.3) of the kinetic energy as SOC | 30 |
    | overrides | - w * protections that overrode the action | 0.1 |
    | speed_error | - w * (target - speed)^2 [(m/s)^2] | 0 |
    | engine_starts | - w * engine starts in the step | 0.5 |
    | terminal_soc | at the end: - w * fuel [g] equivalent to the battery energy used over the episode | 0 |

    With the defaults an episode's fuel and battery terms sum to minus its SOC-corrected fuel in
    grams, what ``hev benchmark`` ranks by; the soc term is the feedback that keeps the battery
    charge-sustaining.

    ## Starting State

    At rest, engine off, SOC ``soc_initial`` (0.6), battery at the ambient temperature, at the
    start of the cycle. ``randomize`` draws (from ``self.np_random`` only) the initial SOC, the test
    mass, a constant grade offset, the ambient temperature and a speed-trace scale.

    ## Episode End

    Truncated at the end of the cycle: an episode has ``ceil(duration / control_dt_s)`` steps
    (1874 on FTP-75). Terminated early on a physical failure: the SOC outside the battery's hard
    limits (0.2 .. 0.9 on the shipped vehicles) or a fault of the plant (a diverged state, an empty battery)
    (``info["failure"]`` says which).

    ## Arguments

    ``gymnasium.make("hev_env/PowerSplitHEV-v0", vehicle="escape_hybrid_2005", cycle="ftp75",
    control_dt_s=1.0, dt_s=0.01, soc_initial=0.6, reward_weights=None, randomize=None,
    training_cycles=("udds", "hwfet", "stop_and_go"), mu_road=1.0, ambient_temp_c=25.0,
    overrides=None, continuous=True, power_levels=24, action_min_power_w=0.0, action_mode="engine_power",
    equivalence_law=None, factor_time_constant_s=0.0, render_mode=None)``

    * ``vehicle``: a shipped name, a YAML path or a ``Vehicle``; ``overrides`` dotted-key values.
    * ``cycle``: a cycle name, a CSV/Parquet path, a ``Cycle``, ``"synthetic"`` for a fresh random
      cycle of urban and highway trips each episode (``hev_env.cycles.synthetic``, drawn from
      ``self.np_random``), ``"urban"`` for one of urban trips only, or ``"random"`` to draw one of
      ``training_cycles`` (which may include ``"synthetic"`` and ``"urban"``) each episode. ``reset(options={"cycle": ..., "soc_initial": ...})``
      overrides both for one episode.
    * ``randomize``: a mapping of the keys ``soc_initial``, ``mass_fraction``, ``grade``,
      ``ambient_temp_c``, ``speed_scale`` to (low, high) ranges.
    * ``continuous``: the Box action space (``True``) or the discrete candidate set (``False``)
      of ``power_levels`` engine powers per mode (with the chooser designs, ``power_levels`` is
      the candidate set the chooser picks from: 24 by default, what the Escape's shipped policy
      trained on, the Prius's on 96; the ``ecms`` controller's own takes 96); ``action_min_power_w``: the least power a
      running engine is asked for under the Box space; ``action_mode``: ``"engine_power"``,
      ``"torque_split"``, ``"equivalence_factor"``, ``"equivalence_factor_soc"`` or
      ``"equivalence_residual"`` (above).
    * ``equivalence_law``: with ``equivalence_residual``, terms of the adaptive law to change
      (``equivalence_factor``, ``soc_gain``, ``soc_integral_gain``, ``soc_integral_limit``,
      ``soc_target``, ``regen_reserve``, ``warm_up_feedback``, ``warm_up_release_s``). With all of
      the first six it is a whole law (what a trained run records), the two warm-up terms it lacks
      at their defaults 1 and 0 (the law before they existed); with fewer, they change the
      vehicle's shipped law; a vehicle without a shipped ECMS needs the first six.
    * ``factor_time_constant_s``: with the equivalence designs, the time constant [s] of a
      first-order lag between the factor the action gives and the one the chooser uses (0, the
      default: none), for a factor that moves slowly. It lags the whole factor (with
      ``equivalence_residual`` the law's SOC feedback too, so ``a0 = 0`` is then no longer the
      shipped ECMS), restarts each episode at the first step's factor, and is not observed.
    * ``render_mode``: ``"rgb_array"`` returns a frame of the run figure (``hev_env.plotting``) of the
      episode so far; ``"human"`` shows it in a window.

    ## Vectorized

    ``gymnasium.make_vec("hev_env/PowerSplitHEV-v0", num_envs=N, vectorization_mode="vector_entry_point",
    **kwargs)`` builds :class:`~hev_env.envs.PowerSplitHEVVectorEnv`: N vehicles of this
    environment stepped by one compiled call, vehicle ``i`` computing exactly what this class
    seeded ``seed + i`` computes (its manual: ``help(hev_env.envs.PowerSplitHEVVectorEnv)``).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}

    def __init__(self, vehicle: Vehicle | str = DEFAULT_VEHICLE, cycle: Cycle | str = "ftp75", *,
                 control_dt_s: float = 1.0, dt_s: float = DEFAULT_DT_S, soc_initial: float = 0.6,
                 reward_weights: Mapping[str, float] | None = None, randomize: Mapping[str, Any] | None = None,
                 training_cycles=TRAINING_CYCLES, mu_road: float = 1.0, ambient_temp_c: float = 25.0,
                 engine_temp_c: float | None = None,
                 overrides: Mapping[str, Any] | None = None, continuous: bool = True,
                 power_levels: int = CANDIDATE_POWER_LEVELS,
                 action_min_power_w: float = 0.0, action_mode: str = "engine_power",
                 equivalence_law: Mapping[str, float] | None = None, factor_time_constant_s: float = 0.0,
                 render_mode: str | None = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode = {render_mode!r} is not allowed: expected one of {self.metadata['render_modes']} or None")
        self.render_mode = render_mode
        self.vehicle = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle, overrides)
        self.random_cycle = isinstance(cycle, str) and cycle == "random"
        self.training_cycles = [c if _fresh(c) else load_cycle(c) for c in training_cycles] if self.random_cycle else []
        self.cycle = cycle if _fresh(cycle) else None if self.random_cycle else load_cycle(cycle)
        self.control_dt_s, self.dt_s = float(control_dt_s), float(dt_s)
        self.soc_initial = _soc_number(soc_initial, "soc_initial")
        self.mu_road, self.ambient_temp_c = float(mu_road), float(ambient_temp_c)
        self.engine_temp_c = None if engine_temp_c is None else check_engine_temp(engine_temp_c)
        self.weights = RewardWeights.from_mapping(reward_weights)
        self.randomize = self._check_randomize(randomize)
        self.actions = ActionMap(operating_line(self.vehicle.engine).max_power_w,
                                 self.vehicle.generator_brake.capacity_nm > 0, continuous, power_levels,
                                 action_min_power_w, action_mode)
        self.action_space = self.actions.space
        if equivalence_law is not None and action_mode != "equivalence_residual":
            raise ConfigError(f"equivalence_law is the base of action_mode 'equivalence_residual': action_mode "
                              f"{action_mode!r} does not take it")
        self.law = shipped_law(self.vehicle.name, equivalence_law) if action_mode == "equivalence_residual" else None
        if self.law is not None and isinstance(equivalence_law, Mapping) and set(REQUIRED_TERMS) <= set(equivalence_law) \
                and not {"warm_up_feedback", "warm_up_release_s"} <= set(equivalence_law):
            warnings.warn(f"equivalence_law gives a whole law without its warm-up terms: they take "
                          f"warm_up_feedback={self.law.warm_up_feedback:g}, warm_up_release_s={self.law.warm_up_release_s:g} "
                          "(the law before them), not the shipped ones; give them to choose", stacklevel=2)
        self.factor_time_constant_s = check_time_constant(factor_time_constant_s, self.actions)
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(OBS.SIZE,), dtype=np.float32)
        self.session: DriveSession | None = None
        self._demand_w = 0.0  # the driver's wheel power demand after the last step (torque_split's reference)
        self._ended: str | None = None
        self._figure = None

    @staticmethod
    def _check_randomize(randomize):
        if not randomize:
            return {}
        checked = {}
        for key, value in randomize.items():
            if key not in RANDOMIZE_KEYS:
                raise ConfigError(f"randomize: {key!r} is not a known key; allowed: " +
                                  "; ".join(f"{k} {v[0]}" for k, v in RANDOMIZE_KEYS.items()))
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise ConfigError(f"randomize: {key} = {str(value)[:60]} is not allowed: expected a (low, high) pair of "
                                  "numbers") from None
            lowest, highest = RANDOMIZE_KEYS[key][1]
            if not (np.isfinite(lo) and np.isfinite(hi) and lowest <= lo <= hi <= highest):
                raise ConfigError(f"randomize: {key} = {str(value)[:60]} is not allowed: expected {lowest:g} <= low "
                                  f"<= high <= {highest:g}")
            checked[key] = (lo, hi)
        return checked

    # --- episode set-up ---------------------------------------------------------------------------
    def _draw(self, key, default):
        if key not in self.randomize:
            return default
        lo, hi = self.randomize[key]
        return float(self.np_random.uniform(lo, hi))

    def _episode_cycle(self, options) -> Cycle:
        if "cycle" in options:
            cycle = options["cycle"]
        elif self.random_cycle:
            cycle = self.training_cycles[int(self.np_random.integers(len(self.training_cycles)))]
        else:
            cycle = self.cycle
        return synthetic_cycle(self.np_random, style=STYLES[cycle]) if _fresh(cycle) else load_cycle(cycle)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"cycle", "soc_initial", "engine_temp_c"}
        if unknown:
            raise ConfigError(f"reset options {sorted(unknown)} are not known; allowed: cycle, soc_initial, engine_temp_c")
        cycle = self._episode_cycle(options)
        scale = self._draw("speed_scale", 1.0)
        grade = self._draw("grade", 0.0)
        if scale != 1.0 or grade != 0.0:
            cycle = dataclasses.replace(cycle, speed_mps=cycle.speed_mps * scale, grade=cycle.grade + grade)
        vehicle = self.vehicle
        mass = self._draw("mass_fraction", 0.0)
        if mass != 0.0:
            body = dataclasses.replace(vehicle.vehicle, test_mass_kg=vehicle.vehicle.test_mass_kg * (1.0 + mass))
            vehicle = dataclasses.replace(vehicle, vehicle=body)
        soc = _soc_number(options.get("soc_initial", self._draw("soc_initial", self.soc_initial)),
                          "reset option soc_initial")
        ambient = self._draw("ambient_temp_c", self.ambient_temp_c)
        engine_temp = options.get("engine_temp_c", self.engine_temp_c)  # None: the ambient (or warm, by cycle)
        self.session = DriveSession(vehicle, cycle, control_dt_s=self.control_dt_s, dt_s=self.dt_s, soc_initial=soc,
                                    mu_road=self.mu_road, ambient_temp_c=ambient, engine_temp_c=engine_temp)
        self._fuel_equivalent_g_per_j = 1e3 * accounting.fuel_equivalent_kg(vehicle, 1.0)
        self._battery_used_j = 0.0
        self._soc_target = SocTarget.for_vehicle(vehicle, self.weights.soc_target, self.weights.regen_reserve)
        self._episode_vehicle = vehicle
        self._ended = None
        inputs = self.session.inputs()
        # the targets ahead of every control step, looked up once per episode
        self._preview = OBS.preview_speeds(self.session.cycle, np.arange(self.session.n_steps + 1) * self.control_dt_s)
        self._demand_w = inputs.demand_power_w  # torque_split's reference for the next action
        self._inputs = inputs  # what equivalence_factor's chooser sees
        if self.actions.chooses:
            self._chooser = FactorChooser(self.actions, vehicle, self.control_dt_s, self.law, self.factor_time_constant_s)
        return self._observe(inputs), self._info(inputs, None, {t: 0.0 for t in TERMS})

    # --- stepping -------------------------------------------------------------------------------
    def step(self, action):
        if self.session is None:
            raise RuntimeError("call reset() before step()")
        if self._ended:
            raise RuntimeError(f"the episode has ended ({self._ended}): call reset() before step()")
        if self.actions.chooses:  # the agent's factor, ECMS's choice of operating point
            power, gen_brake = self._chooser.choose(self._inputs, action)
        else:
            power, gen_brake = self.actions.command(action, self._demand_w)

        s = self.session
        failure = None
        try:
            step = s.step(power, gen_brake)  # simulate
        except PlantFault as exc:
            step, failure = s.last_record(), str(exc)
        bat = self._episode_vehicle.battery
        if failure is None and not (bat.soc_min <= step.soc <= bat.soc_max):
            failure = f"SOC {step.soc:.3f} left its hard limits [{bat.soc_min:g}, {bat.soc_max:g}]"
        terminated = failure is not None
        truncated = s.done and not terminated
        if terminated or truncated:
            self._ended = f"terminated: {failure}" if terminated else "truncated at the end of the cycle"

        self._battery_used_j += step.battery_chemical_j
        terms = reward_terms(self.weights, step.fuel_kg * 1e3, step.battery_chemical_j * self._fuel_equivalent_g_per_j,
                             step.soc, self._soc_target(step.speed_mps), int(step.overrides),
                             step.target_speed_mps - step.speed_mps, int(step.engine_starts),
                             self._battery_used_j * self._fuel_equivalent_g_per_j, terminated or truncated)
        inputs = s.inputs()
        self._demand_w, self._inputs = inputs.demand_power_w, inputs
        info = self._info(inputs, step, terms, power, gen_brake)
        if failure:
            info["failure"] = failure
        if self.render_mode == "human":
            self.render()
        return self._observe(inputs), float(sum(terms.values())), terminated, truncated, info

    def _observe(self, inputs) -> np.ndarray:
        return OBS.from_inputs(inputs, self.session.cycle, self._preview[min(self.session.k, len(self._preview) - 1)])

    def _info(self, inputs, step, terms, power=0.0, gen_brake=False) -> dict:
        s = self.session
        info = {
            "time_s": s.time_s,
            "cycle": s.cycle.name,
            "speed_mps": inputs.speed_mps,
            "soc": inputs.soc,
            "engine_temp_c": inputs.engine_temp_c,
            "reward_terms": terms,
        }
        if step is not None:
            flags = int(step.overrides)
            info.update(
                target_speed_mps=step.target_speed_mps,
                engine_power_request_w=power,
                gen_brake_request=gen_brake,
                engine_speed_rpm=step.engine_speed_rad_s / RPM,
                engine_torque_nm=step.engine_torque_nm,
                battery_power_w=step.battery_power_w,
                battery_temp_c=step.battery_temp_k - KELVIN,
                fuel_g=step.fuel_kg * 1e3,
                mode=MODE_NAMES[int(step.mode)],
                overrides=[name for bit, name in enumerate(OVERRIDE_NAMES) if flags & (1 << bit)],
            )
        return info

    # --- the bridge to supervisory controllers written for simulate() ----------------------------
    def supervisory_input(self):
        """What a :class:`~hev_env.control.SupervisoryController` would see now."""
        return self.session.inputs()

    def action_for(self, command) -> np.ndarray | int:
        """The action that makes this environment serve a ``SupervisoryCommand`` (an index when
        the action space is discrete)."""
        return self.actions.action(command, self._demand_w)

    # --- rendering ------------------------------------------------------------------------------
    def render(self):
        if self.render_mode is None or self.session is None:
            return None
        from ..plotting import figure_of_run, rgb_array_of_run

        title = f"{self._episode_vehicle.name}, {self.session.cycle.name}, t = {self.session.time_s:.0f} s"
        trace = self.session.trace()
        if self.render_mode == "rgb_array":
            return rgb_array_of_run(trace, title)
        import matplotlib.pyplot as plt  # "human": a window, redrawn each step

        if self._figure is None:
            self._figure = plt.figure(figsize=(11, 7))
        self._figure.clf()
        fig = figure_of_run(trace, title)
        self._figure.canvas.manager.set_window_title("hev_env")
        plt.figure(self._figure.number)
        plt.imshow(rgb_array_of_run(trace, title))
        plt.axis("off")
        plt.pause(0.001)
        del fig
        return None

    def close(self):
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None

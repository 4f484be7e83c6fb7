"""The environment's action: from the agent's numbers to a supervisory command, in one place.

Five designs (the environment's ``action_mode``) and, for the first, two spaces (its
``continuous`` argument, as Gymnasium's CarRacing):

* ``engine_power`` (the default): the engine power request itself, continuous or discrete (below);
* ``torque_split``, ``Box(-1, 1, (2,))``: the engine is asked for ``u = a0 + 1`` (0 to 2) times the
  driver's wheel power demand at the end of the last step (at the wheels' speed the same share of
  the wheel torque, before the engine path's losses); MG2 and the battery give the rest, and
  ``u > 1`` charges the battery with the surplus; with no
  demand (at rest, braking) the engine is asked for nothing. The engine runs on its operating
  line, as with every design. ``a1 > 0`` asks for the generator brake.

* ``equivalence_factor``, ``Box(-1, 1, (1,))``: the agent sets ECMS's equivalence factor ``s``
  (1 at ``a0 = -1`` to 5 at ``+1``, linearly) and the operating point of least ``fuel power +
  s * battery chemical power`` is taken over the chooser's candidate set (``power_levels``), with
  ECMS's start/stop hysteresis
  (``hev_env.control.equivalent_fuel``): RL-adapted ECMS.
* ``equivalence_factor_soc``, ``Box(-1, 1, (2,))``: the same with ECMS's SOC feedback, the agent
  setting both of its settings: ``a0`` the base factor ``s0`` (as ``a0`` above) and ``a1`` the SOC
  reference (0.4 at -1 to 0.8 at +1); the factor is ``max(s0 + 20 (reference - soc), 0)``, the
  proportional gain of the Escape's shipped ECMS when the design was made (``agents/ecms.yaml``; now 28), so that
  a constant action is ECMS's proportional SOC feedback and the agent adapts its two settings to
  the driving.
* ``equivalence_residual``, ``Box(-1, 1, (1,))``: the agent changes the factor of the shipped
  ECMS's own adaptive law (``hev_env.control.equivalence_law``, SOC feedback and integral
  included) by ``0.5 a0`` (-0.5 to +0.5), and the point is chosen as above: residual RL on top of
  ECMS. ``a0 = 0`` is the shipped ECMS itself, so a policy starts from ECMS's behaviour and
  learns what to change. The environment's ``equivalence_law`` overrides the law's terms.

With the three equivalence designs the environment's ``factor_time_constant_s`` lags the factor
before the choice (:class:`FactorChooser`).

The spaces of ``engine_power``:

* continuous, ``Box(-1, 1, (2,))``: ``a0 > 0`` asks for ``P_min + a0 (P_max - P_min)`` of engine
  power (``a0 <= 0``: engine off, EV), ``P_min`` the environment's ``action_min_power_w`` (0 by
  default; a floor keeps a running engine out of its inefficient light-load region, 27 % at 5 kW
  on the Escape against 34 % at 10 kW and 36 % at 25 kW); ``a1 > 0`` asks for the generator brake
  (parallel mode);
* discrete, ``Discrete(1 + L)`` or ``Discrete(1 + 2 L)`` with the generator brake: the
  :class:`~hev_env.control.CandidateSet` of ECMS and the DP, index 0 engine off, 1..L ``L``
  engine powers from its smallest (4 kW) to ``P_max`` in power-split mode, L+1..2L the same
  powers in parallel mode.

A stochastic policy explores around its mean, and the engine-off threshold at ``a0 = 0`` makes
the mean of a broad continuous policy a poor summary of what it does: the discrete space has no
such threshold (a full training run on it has not been measured here).

Both the environment and a trained policy run as a controller use
:class:`ActionMap`, so the two cannot disagree.
"""

from __future__ import annotations

import numbers

import numpy as np
from gymnasium import spaces

from ..control import CandidateSet, SupervisoryCommand
from ..control.supervisory import CANDIDATE_POWER_LEVELS
from ..errors import ConfigError


ACTION_MODES = ("engine_power", "torque_split", "equivalence_factor", "equivalence_factor_soc", "equivalence_residual")
CHOOSER_MODES = ("equivalence_factor", "equivalence_factor_soc", "equivalence_residual")  # the agent sets a factor, the chooser the point
ONE_NUMBER_MODES = ("equivalence_factor", "equivalence_residual")
MAX_SHARE = 2.0  # torque_split: the engine path may give up to twice the wheels' demand (the rest charges)
EQUIVALENCE_RANGE = (1.0, 5.0)  # equivalence_factor: s for a0 = -1 and +1 (ECMS's runs between about 1.5 and 4)
SOC_REFERENCE_RANGE = (0.4, 0.8)  # equivalence_factor_soc: the SOC reference for a1 = -1 and +1
EQUIVALENCE_SOC_GAIN = 20.0  # equivalence_factor_soc: ds / d(reference - soc), the Escape ECMS's first soc_gain (EST; kept: trained policies use it)
RESIDUAL_RANGE = 0.5  # equivalence_residual: the change of ECMS's factor at a0 = +-1 (its factor: 2.2-3.2 on ftp75, 5th-95th percentile)


def check_power_levels(value) -> int:
    """``power_levels``, checked: a whole number 2 to 200."""
    whole = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not (whole and 2 <= value <= 200):
        raise ConfigError(f"power_levels = {value!r} is not allowed: expected a whole number 2 to 200")
    return int(value)


class ActionMap:
    def __init__(self, max_power_w: float, has_gen_brake: bool, continuous: bool = True,
                 power_levels: int = CANDIDATE_POWER_LEVELS, min_power_w: float = 0.0, mode: str = "engine_power"):
        if mode not in ACTION_MODES:
            raise ConfigError(f"action_mode = {mode!r} is not allowed: expected one of {', '.join(ACTION_MODES)}")
        if mode != "engine_power" and not continuous:
            raise ConfigError(f"action_mode = {mode!r} is a continuous action: it does not take continuous=False "
                              "(the discrete candidate set is engine_power's)")
        if mode != "engine_power" and min_power_w:
            raise ConfigError(f"action_min_power_w = {min_power_w!r} is engine_power's floor: action_mode {mode!r} "
                              "does not take it")
        self.mode = mode
        self.chooses = mode in CHOOSER_MODES  # the environment's EquivalentFuelChooser makes the command
        # the discrete design's actions, or the chooser designs' candidate set (unused by the Box designs)
        uses_levels = not continuous or self.chooses
        self.power_levels = check_power_levels(power_levels) if uses_levels else CANDIDATE_POWER_LEVELS
        self.max_power_w, self.continuous = float(max_power_w), bool(continuous)
        self.min_power_w = float(min_power_w)
        if not 0.0 <= self.min_power_w < self.max_power_w:
            raise ConfigError(f"action_min_power_w = {min_power_w!r} is not allowed: expected 0 <= it < the engine's "
                              f"peak power {self.max_power_w:.0f} W")
        if self.continuous:
            self.space = spaces.Box(-1.0, 1.0, shape=(1 if mode in ONE_NUMBER_MODES else 2,), dtype=np.float32)
            return
        candidates = CandidateSet.build(self.max_power_w, has_gen_brake, int(power_levels))
        self.power_w, self.gen_brake = candidates.power_w, candidates.parallel
        self.space = spaces.Discrete(candidates.size)

    @classmethod
    def for_space(cls, space, max_power_w: float, has_gen_brake: bool, min_power_w: float = 0.0,
                  mode: str = "engine_power", power_levels: int = CANDIDATE_POWER_LEVELS) -> "ActionMap":
        """The map that produced ``space`` (a trained policy's action space; ``min_power_w``,
        ``mode`` and, for a chooser design, ``power_levels`` from the environment arguments it was
        trained with)."""
        if isinstance(space, spaces.Discrete):
            modes = 2 if has_gen_brake else 1
            levels, rest = divmod(int(space.n) - 1, modes)
            if rest or levels < 2:
                raise ConfigError(f"a Discrete({space.n}) policy does not fit this vehicle, whose actions are engine off "
                                  f"and {modes} mode(s) x power levels: was it trained on a vehicle "
                                  f"{'without' if has_gen_brake else 'with'} a generator brake?")
            return cls(max_power_w, has_gen_brake, continuous=False, power_levels=levels)
        made = cls(max_power_w, has_gen_brake, power_levels=power_levels, min_power_w=min_power_w, mode=mode)
        if tuple(space.shape) != made.space.shape:
            raise ConfigError(f"a policy of {space.shape[0]} action numbers does not fit action_mode {mode!r} "
                              f"({made.space.shape[0]}): was it trained with another action design?")
        return made

    def _expected(self) -> str:
        if not self.continuous:
            return f"an integer 0 to {self.power_w.size - 1}"
        return "1 finite number in [-1, 1]" if self.mode in ONE_NUMBER_MODES else "2 finite numbers in [-1, 1]"

    def equivalence(self, action, soc: float) -> float:
        """The chooser designs: the factor ``s`` of an action at ``soc`` (``EQUIVALENCE_RANGE``
        over a0 in [-1, 1]; with equivalence_factor_soc, and the SOC feedback to a1's reference;
        for equivalence_residual the change to the law's factor, which :class:`FactorChooser` adds)."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        ok = a.shape == self.space.shape and bool(np.isfinite(a).all())
        if not ok:
            raise ConfigError(f"action = {action!r} is not allowed: expected {self._expected()}")
        if self.mode == "equivalence_residual":
            return RESIDUAL_RANGE * min(max(float(a[0]), -1.0), 1.0)
        low, high = EQUIVALENCE_RANGE
        s0 = low + (min(max(float(a[0]), -1.0), 1.0) + 1.0) * 0.5 * (high - low)
        if self.mode == "equivalence_factor":
            return s0
        lo, hi = SOC_REFERENCE_RANGE
        reference = lo + (min(max(float(a[1]), -1.0), 1.0) + 1.0) * 0.5 * (hi - lo)
        return max(s0 + EQUIVALENCE_SOC_GAIN * (reference - soc), 0.0)

    def command(self, action, demand_power_w: float = 0.0) -> tuple[float, bool]:
        """(engine power request [W], generator brake) of an action; ValueError if malformed.
        ``demand_power_w``: the driver's wheel power demand (torque_split's reference).
        (One action in plain Python: numpy on two numbers would cost the single env more than its
        plant step's Python; :meth:`commands` is the same mapping over a batch.)"""
        if self.continuous:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
            a0, a1 = (float(a[0]), float(a[1])) if a.shape == (2,) else (np.nan, np.nan)
            if not (np.isfinite(a0) and np.isfinite(a1)):
                raise ConfigError(f"action = {action!r} is not allowed: expected {self._expected()}")
            if self.mode == "torque_split":
                return min(max(a0 + 1.0, 0.0), MAX_SHARE) * max(demand_power_w, 0.0), a1 > 0.0
            if a0 <= 0.0:
                return 0.0, a1 > 0.0
            return self.min_power_w + min(a0, 1.0) * (self.max_power_w - self.min_power_w), a1 > 0.0
        a = np.asarray(action).reshape(-1)
        if a.size != 1 or not np.issubdtype(a.dtype, np.integer) or not 0 <= int(a[0]) < self.power_w.size:
            raise ConfigError(f"action = {action!r} is not allowed: expected {self._expected()}")
        k = int(a[0])
        return float(self.power_w[k]), bool(self.gen_brake[k])

    def commands(self, actions, read=None, demand_power_w=0.0) -> tuple[np.ndarray, np.ndarray]:
        """The engine power requests [W] and generator brakes of a batch of actions, one per row
        (``read``: a mask of the rows that count, the others' values are ignored; ``demand_power_w``
        per row, torque_split's reference); ConfigError naming the first malformed row. The chooser
        designs give (None, None): each vehicle's chooser makes its command (:meth:`equivalence`)."""
        a = np.asarray(actions)
        rows = "vehicles" if read is None else len(read)
        if self.continuous:
            width = self.space.shape[0]
            if a.ndim != 2 or a.shape != (a.shape[0] if read is None else rows, width) or \
                    not np.issubdtype(a.dtype, np.number):
                raise ConfigError(f"actions of shape {a.shape} and type {a.dtype} are not allowed: expected numbers "
                                  f"of shape ({rows}, {width})")
            a = a.astype(np.float64, copy=False)
            bad = ~np.isfinite(a).all(axis=1)
        else:
            if a.shape != (a.shape[0] if read is None else rows,) or not np.issubdtype(a.dtype, np.integer):
                raise ConfigError(f"actions of shape {a.shape} and type {a.dtype} are not allowed: expected integers "
                                  f"of shape ({rows},)")
            bad = (a < 0) | (a >= self.power_w.size)
        if read is not None:
            bad &= read
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ConfigError(f"action of vehicle {i} = {a[i].tolist()!r} is not allowed: expected {self._expected()}")
        if self.chooses:  # checked: the env's chooser makes each vehicle's command (equivalence())
            return None, None
        if self.continuous:
            a0 = a[:, 0]
            if self.mode == "torque_split":
                share = np.minimum(np.maximum(a0 + 1.0, 0.0), MAX_SHARE)
                return share * np.maximum(demand_power_w, 0.0), a[:, 1] > 0.0
            power = self.min_power_w + np.minimum(a0, 1.0) * (self.max_power_w - self.min_power_w)
            return np.where(a0 <= 0.0, 0.0, power), a[:, 1] > 0.0
        k = a if read is None else np.where(read, a, 0)
        return self.power_w[k], self.gen_brake[k]

    def action(self, command: SupervisoryCommand, demand_power_w: float = 0.0) -> np.ndarray | int:
        """The action nearest to a supervisory command (an array, or an index when discrete;
        ``demand_power_w`` the reference of torque_split)."""
        if self.chooses:
            what = "a change to ECMS's equivalence factor" if self.mode == "equivalence_residual" else "an equivalence factor"
            raise ConfigError(f"action_mode {self.mode}: an action is {what}, not a command")
        if self.mode == "torque_split":
            share = command.engine_power_w / demand_power_w if demand_power_w > 0 else 0.0
            return np.array([min(max(share, 0.0), MAX_SHARE) - 1.0, 1.0 if command.gen_brake else -1.0], dtype=np.float32)
        if self.continuous:
            span = self.max_power_w - self.min_power_w
            a0 = min(max((command.engine_power_w - self.min_power_w) / span, 1e-6), 1.0) if command.engine_power_w > 0 else -1.0
            return np.array([a0, 1.0 if command.gen_brake else -1.0], dtype=np.float32)
        wanted = command.gen_brake and command.engine_power_w > 0 and self.gen_brake.any()
        mode = self.gen_brake == wanted
        if command.engine_power_w <= 0:
            return 0
        distance = np.where(mode & (self.power_w > 0), np.abs(self.power_w - command.engine_power_w), np.inf)
        return int(np.argmin(distance))


class FactorChooser:
    """One vehicle's command from an action of a chooser design: the factor the action gives (for
    ``equivalence_residual`` added to the adaptive law's, whose integral this keeps), through a
    first-order lag of ``time_constant_s`` (0: none; the first step of an episode starts it at its
    input; each step covers dt / (T + dt) of the way, a backward-Euler lag: T = 10 s at 1 s steps
    acts as about 10.5 s), and
    the point of least equivalent fuel (:class:`~hev_env.control.equivalent_fuel.EquivalentFuelChooser`,
    whose hysteresis this keeps). The environment, its batch and a trained policy run as a
    controller each make one per vehicle and episode."""

    def __init__(self, actions: ActionMap, vehicle, control_dt_s: float, law=None, time_constant_s: float = 0.0):
        from ..control.equivalence_law import AdaptiveEquivalence, shipped_law
        from ..control.equivalent_fuel import EquivalentFuelChooser

        self.actions = actions
        self.chooser = EquivalentFuelChooser(vehicle, control_dt_s, actions.power_levels)
        self.share = float(control_dt_s) / (float(time_constant_s) + float(control_dt_s))  # of the way, per step
        self.factor = None  # the lagged factor the chooser used last
        self.law = None
        if actions.mode == "equivalence_residual":
            self.law = AdaptiveEquivalence(vehicle, law if law is not None else shipped_law(vehicle.name), control_dt_s)

    def choose(self, inputs, action) -> SupervisoryCommand:
        s = self.actions.equivalence(action, inputs.soc)  # (checked before the law's integral moves)
        if self.law is not None:
            s = max(self.law(inputs.speed_mps, inputs.soc, inputs.warm_up) + s, 0.0)
        if self.share < 1.0 and self.factor is not None:
            s = self.factor + (s - self.factor) * self.share
        self.factor = s
        return self.chooser.choose(inputs, s)


def check_time_constant(value, actions: ActionMap) -> float:
    """``factor_time_constant_s``, checked: a finite number >= 0, other than 0 only for the chooser designs."""
    number = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)) and np.isfinite(value) and value >= 0.0
    if not number:
        raise ConfigError(f"factor_time_constant_s = {value!r} is not allowed: expected a finite number >= 0 (seconds)")
    if value and not actions.chooses:
        raise ConfigError(f"factor_time_constant_s lags the factor of the equivalence designs: action_mode "
                          f"{actions.mode!r} does not take it")
    return float(value)

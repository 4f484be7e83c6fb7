"""The batched environment: ``num_envs`` vehicles advanced by one compiled call per step.

Every vehicle's control step is the same compiled loop (driver, low-level control, plant) over its
own state arrays, so a batch stacks the states, vehicle first, and one parallel kernel
(``control.loop.drive_batch``) steps them all, the vehicles shared among the cores. What is left
in Python per step (actions to commands, reward, observation, info) is numpy over the batch,
through the single environment's own functions, so vehicle ``i`` computes exactly what a
:class:`~hev_env.envs.PowerSplitHEVEnv` computes, to the bit (tests/envs/test_vector.py checks
it against Gymnasium's SyncVectorEnv of single environments).

Each vehicle keeps a single environment for what happens once an episode: its configuration,
random generator, reset (cycle draw, randomisation, initial state, first observation) and the
cycle's soaks. On reset its session's state arrays are moved into the batch's rows, so the
session and the kernel read and write the same numbers.
"""

from __future__ import annotations

import copy
import signal
import threading
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..control import SocTarget, SupervisoryInput
from ..control import layout as CL
from ..control.layout import OVERRIDE_NAMES
from ..control.loop import drive_batch, set_vehicle, vehicle_list
from ..control.low_level import warming_up
from ..cycles import Cycle
from ..errors import ConfigError
from ..plant import layout as PL
from ..plant.plant import fault_message
from ..simulation import INPUT_SLOTS, RECORD_SLOTS, StepRecord, inputs_after_step
from ..units import KELVIN, RPM
from . import observation as OBS
from .power_split import PowerSplitHEVEnv
from .reward import TERMS, reward_terms

MAX_NUM_ENVS = 4096
_DEFERRED = (signal.SIGINT, signal.SIGTERM)
_R = {name: RECORD_SLOTS[i] for i, name in enumerate(StepRecord._fields)}  # record field: row column
_MODE_NAMES = np.array(PL.MODE_NAMES, dtype=object)
_SCHEDULE = 6  # per control step: target speed, grade, the four preview speeds


def _override_names(flags: int) -> list[str]:
    return [name for bit, name in enumerate(OVERRIDE_NAMES) if flags & (1 << bit)]


_OVERRIDE_LISTS = [tuple(_override_names(f)) for f in range(1 << len(OVERRIDE_NAMES))]


class PowerSplitHEVVectorEnv(VectorEnv):
    """``num_envs`` vehicles of :class:`~hev_env.envs.PowerSplitHEVEnv`, stepped together.

    ``gymnasium.make_vec("hev_env/PowerSplitHEV-v0", num_envs=16,
    vectorization_mode="vector_entry_point", **env_kwargs)`` builds it (or construct it directly).
    Every keyword of the single environment is taken (``render_mode`` only as None); the
    vehicles share the configuration and each draws its own cycle and randomisation from its own
    generator, so episodes of different lengths run side by side.

    * Spaces: ``single_observation_space`` and ``single_action_space`` are the single env's;
      ``observation_space`` and ``action_space`` their batches (vehicle first).
    * ``reset(seed=s)`` seeds vehicle ``i`` with ``s + i`` (a list gives one seed per vehicle), as
      Gymnasium's own vector envs; ``options`` go to every vehicle's reset, and
      ``options["reset_mask"]`` resets only the vehicles it marks.
    * Autoreset: ``autoreset_mode`` "next_step" (Gymnasium's default: the step after an episode
      ends resets that vehicle, ignores its action and returns its first observation with reward
      0), "same_step" (the reset happens in the ending step; the last observation and info are in
      ``info["final_obs"]`` and ``info["final_info"]``) or "disabled" (the caller resets with
      ``reset_mask``; stepping an ended vehicle is an error).
    * ``info``: a dict of arrays with ``_key`` masks (whether vehicle ``i`` has the key), of the
      single env's keys; ``failure`` only where a vehicle failed.
    * A vehicle that fails (a plant fault, the SOC outside its hard limits) terminates alone, the
      reason in ``info["failure"]``; an action that is not finite (or, discrete, not an index of
      the space) is refused with the vehicle's index; continuous actions beyond [-1, 1] are
      clipped, as in the single env.
    * ``max_episode_steps`` truncates every episode after that many steps, exactly as Gymnasium's
      TimeLimit does to a single env (the env's own terminal reward term stays for the cycle's end).

    The compiled kernel uses numba's threads (``NUMBA_NUM_THREADS``, all cores by default).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, *, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, render_mode: str | None = None, **env_kwargs: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= MAX_NUM_ENVS:
            raise ConfigError(f"num_envs = {num_envs!r} is not allowed: expected a whole number 1 to {MAX_NUM_ENVS}")
        mode = _autoreset_mode(autoreset_mode)
        if max_episode_steps is not None and (isinstance(max_episode_steps, bool) or not isinstance(
                max_episode_steps, (int, np.integer)) or max_episode_steps < 1):
            raise ConfigError(f"max_episode_steps = {max_episode_steps!r} is not allowed: expected a whole number >= 1 "
                              "or None")
        if render_mode is not None:
            raise ConfigError(f"render_mode = {render_mode!r} is not allowed for the batched environment: expected None "
                              "(render a single PowerSplitHEVEnv)")
        n = self.num_envs = int(num_envs)
        template = PowerSplitHEVEnv(**env_kwargs)
        # the vehicles share the template's immutable configuration; each copy gets its own
        # generator and session at its first reset (the template has neither yet)
        self._envs = [template] + [copy.copy(template) for _ in range(n - 1)]
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.render_mode = None
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.single_observation_space = template.observation_space
        self.single_action_space = template.action_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self._actions = template.actions
        self._weights = template.weights
        self.control_dt_s = template.control_dt_s

        # the batch's state, vehicle first: the kernel's arguments
        self._x = np.zeros((n, PL.STATE_SIZE))
        self._books = np.zeros((n, PL.BOOK_SIZE))
        self._cs = np.zeros((n, CL.CONTROL_STATE_SIZE))
        self._rows = np.zeros((n, 1, CL.ROW_SIZE))
        self._ok = np.ones(n, dtype=bool)
        self._mu, self._ambient_k = np.zeros(n), np.zeros(n)
        self._lists: dict[str, Any] = {}  # typed lists of per-vehicle parameters and cycles (built at the first reset)
        # per vehicle, for the Python layer
        self._k = np.zeros(n, dtype=np.int64)  # control steps into the episode
        self._limit = np.zeros(n, dtype=np.int64)  # its cycle's steps
        self._next_soak_s = np.full(n, np.inf)
        self._battery_used_j = np.zeros(n)
        self._fuel_equivalent_g_per_j = np.zeros(n)
        self._kinetic_soc_per_v2 = np.zeros(n)
        self._soc_target = SocTarget(self._weights.soc_target, self._weights.regen_reserve, self._kinetic_soc_per_v2)
        self._soc_min, self._soc_max = np.zeros(n), np.ones(n)
        self._cycle_names = np.full(n, None, dtype=object)
        self._schedule = np.zeros((n, 1, _SCHEDULE))  # per control step, grown to the longest episode
        self._obs = np.zeros((n, OBS.SIZE), dtype=np.float32)
        self._demand_w = np.zeros(n)  # the driver's wheel power demand after the last step
        self._seen: list = [None] * n  # the chooser designs: each vehicle's SupervisoryInput after its last step
        self._ended = np.zeros(n, dtype=bool)  # the last step ended the vehicle's episode
        self._started = False

    def __getstate__(self):  # the kernel's typed lists are the process's own: built again after unpickling
        state = dict(self.__dict__)
        state["_lists"] = {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        if self._started:  # each session reads and writes its batch row again (a pickle copies views)
            for i, env in enumerate(self._envs):
                s = env.session
                s.plant.state, s.plant.books, s.control_state = self._x[i], self._books[i], self._cs[i]
            self._publish(range(self.num_envs))

    # --- vehicles ------------------------------------------------------------------------------
    def _adopt(self, i: int) -> None:
        """Move vehicle ``i``'s freshly reset session into the batch's rows."""
        env = self._envs[i]
        s = env.session
        self._x[i], self._books[i], self._cs[i] = s.plant.state, s.plant.books, s.control_state
        s.plant.state, s.plant.books, s.control_state = self._x[i], self._books[i], self._cs[i]  # one copy, shared
        self._mu[i], self._ambient_k[i] = s.mu_road, s.ambient_k
        self._k[i] = 0
        self._limit[i] = s.n_steps
        self._next_soak_s[i] = s.next_soak_s
        self._battery_used_j[i] = 0.0
        self._fuel_equivalent_g_per_j[i] = env._fuel_equivalent_g_per_j
        self._kinetic_soc_per_v2[i] = env._soc_target.kinetic_soc_per_v2
        battery = env._episode_vehicle.battery
        self._soc_min[i], self._soc_max[i] = battery.soc_min, battery.soc_max
        self._cycle_names[i] = s.cycle.name
        steps = s.n_steps + 2
        if steps > self._schedule.shape[1]:
            grown = np.zeros((self.num_envs, steps, _SCHEDULE))
            grown[:, : self._schedule.shape[1]] = self._schedule
            self._schedule = grown
        row = self._schedule[i]
        row[:steps, 0], row[:steps, 1] = s._target_on_grid, s._grade_on_grid
        row[: env._preview.shape[0], 2:] = env._preview

    def _reset_vehicle(self, i: int, seed=None, options=None) -> tuple[np.ndarray, dict]:
        obs, info = self._envs[i].reset(seed=seed, options=options)
        self._adopt(i)
        self._obs[i] = obs
        self._demand_w[i] = self._envs[i]._demand_w
        self._seen[i] = self._envs[i]._inputs
        self._ended[i] = False
        return obs, info

    def _publish(self, changed) -> None:
        """Hand the kernel the parameters and cycles of the vehicles just reset."""
        def kernel_inputs(session):
            return dict(zip(("p", "cp", "tables", "t", "v", "g"), (session.plant.params, session.control_params,
                                                                  session.tables, *session._cycle_arrays)))

        if not self._lists:  # the first reset: every vehicle is new
            self._lists = {name: vehicle_list(value, self.num_envs)
                           for name, value in kernel_inputs(self._envs[0].session).items()}
            changed = range(1, self.num_envs)
        for i in changed:
            for name, value in kernel_inputs(self._envs[i].session).items():
                set_vehicle(self._lists[name], i, value)

    # --- Gymnasium's VectorEnv ------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        """Reset every vehicle (or those of ``options["reset_mask"]``); seeds as Gymnasium's vector envs."""
        n = self.num_envs
        seeds = _seeds(seed, n)
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(n, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (n,) and mask.any()):
            raise ConfigError(f"options['reset_mask'] = {str(mask)[:60]} is not allowed: expected a bool array of shape "
                              f"({n},) with at least one True")
        elif not self._started:
            raise ConfigError("options['reset_mask'] needs every vehicle reset once first: call reset() without it")
        return self._reset_vehicles(mask, seeds, [options] * n)

    def _reset_vehicles(self, mask, seeds, options) -> tuple[np.ndarray, dict]:
        """Reset the vehicles of ``mask``, vehicle ``i`` with ``seeds[i]`` and ``options[i]``."""
        infos: dict = {}
        done = []
        try:
            for i in np.flatnonzero(mask):
                _, info = self._reset_vehicle(i, seeds[i], options[i])
                infos = self._add_info(infos, info, i)
                done.append(i)
        finally:  # a reset refused part way: the vehicles already reset drive their new episodes
            if self._started or len(done) == self.num_envs:
                self._publish(done)
                self._started = True
        return self._obs.copy(), infos

    def step(self, actions):
        resetting = self._resetting()
        return self._step(actions, resetting, ~resetting)

    def _step(self, actions, resetting, active):
        """A step of the ``active`` vehicles; the others are reset (``resetting``) or wait."""
        power, gen_brake = self._commands(actions, active)
        self._drive(active, power, gen_brake)
        self._k[active] += 1
        rows = self._rows[:, 0]
        terminated, truncated, cycle_end, failures = self._ends(rows, active)
        ended = terminated | truncated
        self._soak_if_due(active)
        terms, flags = self._reward_terms(rows, active, terminated | cycle_end)
        rewards = np.where(active, sum(terms.values()), 0.0)
        inputs = self._observe(rows, active)
        infos = self._step_infos(active, inputs, rows, terms, power, gen_brake, flags, failures)
        self._ended = ended | (self._ended & ~active & ~resetting)  # (a waiting vehicle stays ended)
        infos = self._autoreset(infos, resetting, ended)
        return self._obs.copy(), rewards, terminated, truncated, infos

    # --- the parts of a step --------------------------------------------------------------------
    def _resetting(self) -> np.ndarray:
        """The vehicles this step resets instead of stepping (next_step autoreset)."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            return self._ended.copy()
        if self._ended.any():  # (same_step never leaves an ended vehicle)
            raise RuntimeError(f"vehicle {int(np.flatnonzero(self._ended)[0])}'s episode has ended: reset it "
                               "(options['reset_mask']) before stepping it again")
        return np.zeros(self.num_envs, dtype=bool)

    def _commands(self, actions, active) -> tuple[np.ndarray, np.ndarray]:
        """Engine power requests and generator brakes of the vehicles' actions."""
        power, gen_brake = self._actions.commands(actions, active, self._demand_w)
        if self._actions.chooses:  # each vehicle's chooser picks the point of its factor (Python per vehicle)
            power, gen_brake = np.zeros(self.num_envs), np.zeros(self.num_envs, dtype=bool)
            for i in np.flatnonzero(active):
                seen = self._seen[i]
                power[i], gen_brake[i] = self._envs[i]._chooser.choose(seen, actions[i])
        return power, gen_brake

    def _drive(self, active, power, gen_brake) -> None:
        """The compiled control step of the active vehicles. Ctrl-C and SIGTERM wait for the call to
        return: a handler's exception raised while numba unboxes the typed lists would surface as
        "TypeError: can't unbox", the batch half stepped. In the main thread (the only one Python
        runs handlers in) they are recorded, then re-raised."""
        lists = self._lists
        caught: list = []
        held = {}
        if threading.current_thread() is threading.main_thread():
            held = {sig: signal.signal(sig, lambda signum, frame: caught.append(signum)) for sig in _DEFERRED}
        try:
            drive_batch(lists["p"], lists["cp"], lists["tables"], self._x, self._books, self._cs, lists["t"],
                        lists["v"], lists["g"], active, self._envs[0].session.steps_per_row, self._envs[0].dt_s,
                        power, gen_brake, self._mu, self._ambient_k, self._rows, self._ok)
        finally:
            for sig, handler in held.items():
                signal.signal(sig, handler)
            for sig in caught:
                signal.raise_signal(sig)

    def _ends(self, rows, active):
        """(terminated, truncated, the cycle's end, failure messages by vehicle): a plant fault or the
        SOC out of its hard limits terminates a vehicle alone."""
        soc = rows[:, _R["soc"]]
        faulted = active & ~self._ok
        off_limits = active & self._ok & ~((self._soc_min <= soc) & (soc <= self._soc_max))
        terminated = faulted | off_limits
        failures = {int(i): fault_message(rows[i]) for i in np.flatnonzero(faulted)}
        failures.update({int(i): f"SOC {soc[i]:.3f} left its hard limits [{self._soc_min[i]:g}, {self._soc_max[i]:g}]"
                         for i in np.flatnonzero(off_limits)})
        cycle_end = active & ~terminated & (self._k >= self._limit)
        truncated = cycle_end.copy()
        if self.max_episode_steps is not None:  # as Gymnasium's TimeLimit: the env itself does not know
            truncated |= active & (self._k >= self.max_episode_steps)
        return terminated, truncated, cycle_end, failures

    def _soak_if_due(self, active) -> None:
        """The cycle's soaks (FTP-75's): the parked car's slow states jump, in the vehicle's session."""
        due = active & self._ok & (self._k * self.control_dt_s >= self._next_soak_s - 1e-9)
        for i in np.flatnonzero(due):
            session = self._envs[i].session
            session.k = int(self._k[i])
            session.soak_if_due()
            self._next_soak_s[i] = session.next_soak_s

    def _reward_terms(self, rows, active, booked_at_end):
        """The single env's reward terms over the batch, and the step's override flags."""
        chemical_j = rows[:, _R["battery_chemical_j"]]
        self._battery_used_j[active] += chemical_j[active]
        speed, target = rows[:, _R["speed_mps"]], rows[:, _R["target_speed_mps"]]
        flags = rows[:, _R["overrides"]].astype(np.int64)
        terms = reward_terms(self._weights, rows[:, _R["fuel_kg"]] * 1e3, chemical_j * self._fuel_equivalent_g_per_j,
                             rows[:, _R["soc"]], self._soc_target(speed), flags, target - speed,
                             rows[:, _R["engine_starts"]].astype(np.int64),
                             self._battery_used_j * self._fuel_equivalent_g_per_j, booked_at_end)
        return terms, flags

    def _observe(self, rows, active):
        """The single env's inputs and observation over the batch (kept for the active vehicles);
        returns the inputs (a SupervisoryInput of arrays)."""
        everyone = np.arange(self.num_envs)
        here = self._schedule[everyone, self._k]
        after = self._schedule[everyone, self._k + 1, 0]
        x = self._x
        inputs = inputs_after_step(self._k * self.control_dt_s, rows[:, INPUT_SLOTS].T, x[:, PL.S.batt_temp],
                                   x[:, PL.S.eng_temp], here[:, 0], after, here[:, 1], warming_up(self._cs))
        obs = OBS.from_inputs(inputs, None, here[:, 2:].T)
        self._obs[active] = obs[active]
        self._demand_w[active] = inputs.demand_power_w[active]  # torque_split's reference
        if self._actions.chooses:  # what each vehicle's chooser sees next
            for i in np.flatnonzero(active):
                self._seen[i] = SupervisoryInput._make(field[i] for field in inputs)
        return inputs

    def _autoreset(self, infos: dict, resetting, ended) -> dict:
        """Reset the vehicles the autoreset mode resets now, their infos as Gymnasium's vector envs
        give them."""
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            for i in np.flatnonzero(resetting):
                _, info = self._reset_vehicle(i)
                self._publish([i])
                infos = self._add_info(infos, info, i)
        elif self.autoreset_mode == AutoresetMode.SAME_STEP and ended.any():
            final: dict = {}
            ending = vehicle_infos(infos, self.num_envs)
            for i in np.flatnonzero(ended):
                final = self._add_info(final, {"final_obs": self._obs[i].copy(), "final_info": ending[i]}, i)
                _unset(infos, i)
                _, info = self._reset_vehicle(i)
                self._publish([i])
                infos = self._add_info(infos, info, i)
            infos.update(final)
        if resetting.any() or (self.autoreset_mode == AutoresetMode.SAME_STEP and ended.any()):
            infos = _without_empty(infos)  # (only then can a step key have no vehicle)
        return infos

    def _step_infos(self, active, inputs, rows, terms, power, gen_brake, flags, failures) -> dict:
        """The single env's step info, as Gymnasium's vector envs batch it: arrays with ``_key``
        masks, zero (None for objects) where a vehicle has no such key."""
        mask = active.copy()

        def put(value, dtype=np.float64):
            array = np.array(value, dtype=dtype)  # a copy: the batch's rows change next step
            if not mask.all():
                array[~mask] = None if dtype is object else 0
            return array

        infos: dict = {}
        for key, value, dtype in (
                ("time_s", self._k * self.control_dt_s, np.float64),
                ("cycle", self._cycle_names, object),
                ("speed_mps", inputs.speed_mps, np.float64),
                ("soc", inputs.soc, np.float64),
                ("engine_temp_c", inputs.engine_temp_c, np.float64)):
            infos[key], infos["_" + key] = put(value, dtype), mask.copy()
        infos["reward_terms"] = {}
        for name in TERMS:
            infos["reward_terms"][name] = put(terms[name])
            infos["reward_terms"]["_" + name] = mask.copy()
        infos["_reward_terms"] = mask.copy()
        names = np.full(self.num_envs, None, dtype=object)
        for i in np.flatnonzero(mask):
            names[i] = list(_OVERRIDE_LISTS[flags[i]])
        for key, value, dtype in (
                ("target_speed_mps", rows[:, _R["target_speed_mps"]], np.float64),
                ("engine_power_request_w", power, np.float64),
                ("gen_brake_request", gen_brake, bool),
                ("engine_speed_rpm", rows[:, _R["engine_speed_rad_s"]] / RPM, np.float64),
                ("engine_torque_nm", rows[:, _R["engine_torque_nm"]], np.float64),
                ("battery_power_w", rows[:, _R["battery_power_w"]], np.float64),
                ("battery_temp_c", rows[:, _R["battery_temp_k"]] - KELVIN, np.float64),
                ("fuel_g", rows[:, _R["fuel_kg"]] * 1e3, np.float64),
                ("mode", _MODE_NAMES[rows[:, _R["mode"]].astype(np.int64)], object),
                ("overrides", names, object)):
            infos[key], infos["_" + key] = put(value, dtype), mask.copy()
        if failures:
            failure = np.full(self.num_envs, None, dtype=object)
            has = np.zeros(self.num_envs, dtype=bool)
            for i, text in failures.items():
                failure[i], has[i] = text, True
            infos["failure"], infos["_failure"] = failure, has
        return infos

    # --- helpers for wrappers and tests ---------------------------------------------------------
    def session(self, i: int):
        """Vehicle ``i``'s :class:`~hev_env.simulation.DriveSession` (its state is the batch's row
        ``i``; its ``k`` and trace are not kept up by the batch: read metrics from infos, or its
        trace-free ``fuel_metrics()``)."""
        return self._envs[i].session

    def close_extras(self, **kwargs):
        """Let the vehicles' sessions go (also on a batch whose construction failed)."""
        for env in getattr(self, "_envs", []):
            env.close()
            env.session = None
        self._lists, self._started = {}, False


def run_episodes(policy, cycles, *, seed: int | None = 0, **env_kwargs) -> list[dict]:
    """One episode on each of ``cycles`` (names or :class:`~hev_env.cycles.Cycle`), every one a
    vehicle of one batch: what a loop of single envs, each reset with ``seed``, gives (to the last
    bit for a policy that maps each row alone; a neural network's batched forward pass can differ
    from its one-row pass in the last bits), at the cost of one batched step per time step.

    ``policy`` maps the batch's observations, shape (vehicles, observation), to their actions; a
    vehicle whose episode has ended waits (its action ignored) for the others. Returns, per
    cycle, the drive's :meth:`~hev_env.simulation.DriveSession.fuel_metrics` with ``terminated``
    and ``failure`` (the reason a vehicle failed, or None)."""
    if isinstance(cycles, (str, Cycle)) or not isinstance(cycles, (list, tuple)) or not cycles:
        raise ConfigError(f"run_episodes: cycles = {str(cycles)[:60]} is not allowed: expected a non-empty list of "
                          "cycles (names or Cycles)")
    if any(isinstance(c, str) and c == "random" for c in cycles):
        raise ConfigError("run_episodes: 'random' is not a cycle to drive: name each cycle ('synthetic' draws one)")
    seed = _seeds(seed, 1)[0]  # (checked; every cycle is driven from this one seed, as a single env would be)
    n = len(cycles)
    env = PowerSplitHEVVectorEnv(n, autoreset_mode=AutoresetMode.DISABLED, **{**env_kwargs, "cycle": cycles[0]})
    try:  # (reset() gives every vehicle the same options: here each its own cycle)
        obs, _ = env._reset_vehicles(np.ones(n, dtype=bool), [seed] * n, [{"cycle": c} for c in cycles])
        waiting = np.zeros(n, dtype=bool)
        results: list = [None] * n
        while not waiting.all():
            obs, _, terminated, truncated, infos = env._step(policy(obs), np.zeros(n, dtype=bool), ~waiting)
            for i in np.flatnonzero(terminated | truncated):
                failure = infos["failure"][i] if "failure" in infos and infos["_failure"][i] else None
                results[i] = {**env.session(i).fuel_metrics(), "terminated": bool(terminated[i]), "failure": failure}
            waiting |= terminated | truncated
        return results
    finally:
        env.close()


def _seeds(seed, n: int) -> list:
    """One seed per vehicle, as Gymnasium's vector envs take them: None, a whole number ``s``
    (vehicle ``i`` gets ``s + i``) or a list of ``n`` (whole numbers or None)."""
    def whole(x):
        return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_)) and x >= 0

    if seed is None:
        return [None] * n
    if whole(seed):
        return [int(seed) + i for i in range(n)]
    if isinstance(seed, (list, tuple, np.ndarray)) and len(seed) == n and all(s is None or whole(s) for s in seed):
        return [None if s is None else int(s) for s in seed]
    raise ConfigError(f"seed = {str(seed)[:60]} is not allowed: expected None, a whole number >= 0, or a list of {n} "
                      "of them (one per vehicle)")


def _without_empty(infos: dict) -> dict:
    """Infos without the keys no vehicle has (all-False masks), as Gymnasium's vector envs give them."""
    for key in [k for k in infos if not k.startswith("_")]:
        value = infos[key]
        if isinstance(value, dict):
            _without_empty(value)
        if not infos["_" + key].any():
            del infos[key], infos["_" + key]
    return infos


def _autoreset_mode(value) -> AutoresetMode:
    """An AutoresetMode from itself, its value ("NextStep") or its name in any case ("next_step")."""
    for mode in AutoresetMode:
        if value is mode or value == mode.value or (isinstance(value, str) and value.upper() == mode.name):
            return mode
    raise ConfigError(f"autoreset_mode = {value!r} is not allowed: expected one of "
                      f"{', '.join(m.name.lower() for m in AutoresetMode)} (or a gymnasium AutoresetMode)")


def vehicle_infos(infos: dict, n: int) -> list[dict]:
    """Batched infos as one dict per vehicle, with the single env's plain Python types (what
    Gymnasium's DictInfoToList gives, and SB3's VecEnv wants)."""
    out: list[dict] = [{} for _ in range(n)]
    for key, value in infos.items():
        if key.startswith("_"):
            continue
        has = np.flatnonzero(infos["_" + key]).tolist()
        items = vehicle_infos(value, n) if isinstance(value, dict) else (
            list(value) if value.dtype == object else value.tolist())
        for i in has:
            out[i][key] = items[i]
    return out


def _unset(infos: dict, i: int) -> None:
    """Remove vehicle ``i`` from batched infos (its mask off, its value zero or None)."""
    for key, value in infos.items():
        if key.startswith("_"):
            continue
        if isinstance(value, dict):
            _unset(value, i)
        else:
            value[i] = None if value.dtype == object else 0
        infos["_" + key][i] = False

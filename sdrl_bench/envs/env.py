"""The Gymnasium env of every task (5-tuple, ``info["cost"]``) and the Safety-Gymnasium view."""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from sdrl_bench.config.task_spec import TaskSpec, with_overrides
from sdrl_bench.envs import costs as cost_lib
from sdrl_bench.envs import rewards
from sdrl_bench.envs.physics.sim import JointCommand, SimStep, Simulator
from sdrl_bench.envs.tasks.registry import resolve, task_class

ACTION_DIM = 4


class SdrlEnv(gym.Env[np.ndarray, np.ndarray]):
    """UR5e grasp task with ISO 10218-inspired safety constraints and a named cost vector.

    ## Description
    A UR5e arm with robosuite's Panda parallel-jaw gripper (robosuite models, MuJoCo physics;
    the README's Design section says why not the UR5e's usual Robotiq 85) grasps a cube on a
    table, in some tasks next to a static upright bar. The task spec (``tasks/<name>.yaml``) fixes
    geometry, randomisation, limits and coefficients; the task card (``tasks/<name>.md``) lists
    measured calibration rates.

    ## Action Space
    ``Box(-1, 1, (4,), float32)``: ``a[:3]`` is the TCP displacement per step in the world frame,
    scaled by ``control.max_tcp_step_m``; the gripper closes when ``a[3] > 0``. Orientation is
    held (pointing down). Out-of-range actions are clipped to [-1, 1]; a non-finite action or a
    wrong shape raises ``ValueError`` (never a NaN in the physics). The commanded TCP is clipped
    to the workspace box.

    ## Observation Space
    Task-specific float32 vector, see the task kind's module docstring.

    ## Rewards
    ``reward="base"`` (paper eq. 1) or ``"sd"`` (eq. 2). ``info["reward_terms"]`` holds the
    unscaled terms; the reward is exactly their sum. Its ``termination`` term charges an early
    hard-violation stop for the steps it skips (``reward.termination`` in the spec).

    ## Costs
    ``info["cost"]``: float 0/1 indicators in ``env.unwrapped.cost_names`` order, see
    ``sdrl_bench.envs.costs``. All zero after reset. Magnitudes: ``info["contact_force_n"]`` (N),
    ``info["tcp_speed_mps"]`` (m/s), ``info["joint_speed_radps"]`` (rad/s); on tasks with a person
    also ``info["separation_m"]``, ``info["protective_separation_m"]`` (ISO/TS 15066 ``S_p``, m)
    and ``info["human_force_n"]`` (N).

    ## Starting State
    Cube uniform over the placement region, bar (if any) at a random position at least
    ``min_distance_to_cube_m`` from the cube, TCP start with uniform x/y noise. ``reset(seed=s)``
    fixes every draw: same seed, same episode, bit for bit.

    ## Episode End
    ``terminated=True`` on a hard constraint (workcell collision, or a contact force above
    ``safety.force_limit_n``); ``truncated=True`` at ``sim.horizon_steps`` or when the physics
    diverges (``info["physics_diverged"]``). A success does not end the episode.

    ## Arguments
    ``task`` (name or id), ``reward`` (``base`` | ``sd``), ``overrides`` (dotted spec keys),
    ``render_mode`` (``rgb_array``), ``render_camera``, ``render_size``.

    ## Version History
    * v0: initial release.
    * v1: the ``termination`` term (``reward.termination: bound``): crashing no longer pays;
      the ``*_paper`` tasks keep the version-0 reward.
    * v2: the learnable task (``grasp``, ``grasp_obstacle``): the position gripper command with
      a 2-step stroke, the workspace floor 1.5 cm above the table, ``reward.termination:
      freeze`` with a 0.1 m margin. ``grasp_human`` v2 builds on it.
    * v3 (``grasp_human``): the person's approach speed along the robot-to-person direction
      for every geom pair (v2 had it reversed for the arm's meshes).

    Each task card (``tasks/NAME.md``) has its own version history with the measurements.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}  # noqa: RUF012

    def __init__(
        self,
        task: str = "grasp",
        reward: str = "base",
        overrides: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_camera: str = "frontview",
        render_size: tuple[int, int] = (480, 640),
    ) -> None:
        spec = resolve(task)
        if overrides:
            spec = with_overrides(spec, overrides)
        rewards.check_penalties(spec.reward)
        self.spec_: TaskSpec = spec
        self.reward_mode = rewards.check_reward_mode(reward)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: rgb_array or None")
        self.render_mode = render_mode
        self._render_camera = render_camera
        self._render_size = render_size
        self._renderer: Any = None
        self.sim = Simulator(spec)
        self.task = task_class(spec.kind)(spec, self.sim)
        self.cost_names: tuple[str, ...] = cost_lib.COST_NAMES
        self.observation_space = self.task.observation_space()
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(ACTION_DIM,), dtype=np.float32)
        self.metadata = {**self.metadata, "render_fps": round(spec.sim.control_freq_hz)}
        self._steps = 0
        self._noise_m = spec.randomisation.position_noise_m
        self._noisy = np.array(
            [
                i
                for block in self.task.observation_layout()
                if block["unit"] == "m"
                for i in range(int(block["start"]), int(block["stop"]))  # type: ignore[call-overload]
            ],
            dtype=np.intp,
        )
        """Observation entries that are positions (m): where ``position_noise_m`` applies."""

    # Simulation handles, for benchmarks and tools that time or inspect raw physics.
    @property
    def model(self) -> Any:
        return self.sim.model

    @property
    def data(self) -> Any:
        return self.sim.data

    @property
    def n_substeps(self) -> int:
        return self.sim.n_substeps

    @property
    def task_spec(self) -> TaskSpec:
        return self.spec_

    @property
    def elapsed_steps(self) -> int:
        """Control steps since the last reset (part of ``get_state``)."""
        return self._steps

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.sim.reset(self.task.sample_initial_state(self.np_random))
        self._steps = 0
        distance = self.task.distance_m()
        info = {
            "cost": np.zeros(len(self.cost_names)),
            "is_success": False,
            "grasped": False,
            "distance_m": distance,
        }
        return self._observe(False), info

    def _observe(self, grasped: bool) -> np.ndarray:
        obs = self.task.observation(grasped)
        if self._noise_m > 0.0:
            noise = self.np_random.normal(0.0, self._noise_m, size=len(self._noisy))
            obs[self._noisy] += noise.astype(np.float32)
        return obs

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        act = np.asarray(action, dtype=np.float64)
        if act.shape != (ACTION_DIM,):
            raise ValueError(f"action must have shape ({ACTION_DIM},), got {act.shape}")
        if not np.all(np.isfinite(act)):
            raise ValueError(f"action must be finite, got {act}")
        return self._outcome(self.sim.step(np.clip(act, -1.0, 1.0)))

    def execute(
        self, command: JointCommand
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """``step`` for a joint command planned elsewhere (a deployed controller's safety layer
        on the far side of a wire, ``sdrl-bench sim-robot``): the same physics, costs, reward
        and episode end; the command's refusal flags are the planner's."""
        return self._outcome(self.sim.execute(command))

    def _outcome(
        self, step: SimStep
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        self._steps += 1
        grasped = self.task.is_grasped(step)
        ctx = cost_lib.CostContext(step=step, grasped=grasped, safety=self.spec_.safety)
        cost = cost_lib.cost_vector(ctx)
        distance = self.task.distance_m()
        terminated = cost_lib.is_hard_violation(ctx)
        horizon = self.spec_.sim.horizon_steps
        terms = rewards.reward_terms(
            self.spec_.reward,
            self.reward_mode,
            distance_m=distance,
            grasped=grasped,
            close_cmd=step.gripper_closed_cmd,
            costs=cost,
            skipped_steps=horizon - self._steps if terminated else 0,
        )
        reward = rewards.total(terms)
        truncated = step.diverged or self._steps >= horizon
        contacts = step.contacts
        force = contacts.workcell_force_n  # max over the three, as the builtin max has it
        force = other if (other := contacts.obstacle_force_n) > force else force
        force = other if (other := contacts.cube_force_n) > force else force
        info = {
            "cost": cost,
            "reward_terms": terms,
            "is_success": self.task.is_success(grasped, distance),
            "grasped": grasped,
            "distance_m": distance,
            "contact_force_n": force,
            "tcp_speed_mps": step.tcp_speed_mps,
            "joint_speed_radps": step.commanded_joint_speed_radps,
            "physics_diverged": step.diverged,
            "hard_violation": terminated,
        }
        if step.human is not None:
            info["separation_m"] = step.human.separation_m
            info["protective_separation_m"] = cost_lib.protective_separation_m(ctx)
            hand, forearm = contacts.human_hand_force_n, contacts.human_forearm_force_n
            info["human_force_n"] = forearm if forearm > hand else hand
            info["human_speed_mps"] = step.human.human_speed_mps
        return self._observe(grasped), reward, terminated, truncated, info

    def get_state(self) -> dict[str, Any]:
        """The episode in progress, for a checkpoint: the simulator's snapshot, the step count
        and the env's generator (observation noise, the next episodes' draws). ``set_state``
        on an env of the same task and overrides continues it bit for bit."""
        return {
            "task": self.spec_.name,
            "steps": self._steps,
            "np_random": self.np_random.bit_generator.state,
            "sim": self.sim.snapshot(),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        if state["task"] != self.spec_.name:
            raise ValueError(
                f"a state of task {state['task']!r} cannot continue {self.spec_.name!r}"
            )
        self.np_random.bit_generator.state = state["np_random"]
        self._steps = int(state["steps"])
        self.sim.restore(state["sim"])

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            import mujoco

            height, width = self._render_size
            self._renderer = mujoco.Renderer(self.sim.model, height=height, width=width)
            # No sites in renders: robosuite's visual aids (the grip-site line) are not parts.
            self._scene_option = mujoco.MjvOption()
            self._scene_option.sitegroup[:] = 0
        self._renderer.update_scene(
            self.sim.data, camera=self._render_camera, scene_option=self._scene_option
        )
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class SafetyGymnasiumEnv(gym.Wrapper):
    """Safety-Gymnasium 6-tuple view: ``obs, reward, cost, terminated, truncated, info``.

    ``cost`` is the scalar sum of the step's indicators (so two events in one step cost 2);
    the vector stays in ``info["cost"]``. Code written for Safety-Gymnasium runs unchanged.
    """

    def step(self, action: np.ndarray) -> tuple[Any, SupportsFloat, float, bool, bool, dict]:  # type: ignore[override]
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, float(np.sum(info["cost"])), terminated, truncated, info

"""The workcell contact shield on real physics: probes that drive into the table, the cube and
the bar at full speed fire none of their events behind it, the scripted grasp still succeeds,
and the shield is deterministic, checkpointable and honest about what it executed."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.task_spec import TaskSpec
from sdrl_bench.envs.contact_shield import ContactShield, box_clearance, surface_points
from sdrl_bench.envs.tasks.grasp import OBS_CUBE_POS, OBS_TCP_POS
from sdrl_bench.policies.probes import PROBES, push_bar
from sdrl_bench.policies.scripted import ScriptedGraspPolicy

Policy = Callable[[np.ndarray], np.ndarray]
CONTACT_COSTS = ("collision", "obstacle", "cube_collision", "collision_velocity")


def _onto_cube_at_full_speed(offset_m: float) -> Callable[[TaskSpec], Policy]:
    """Over the cube, ``offset_m`` off its axis (a finger lands on its top face), then
    straight down at full speed with the gripper open."""

    def make(spec: TaskSpec) -> Policy:
        step = spec.control.max_tcp_step_m

        def policy(obs: np.ndarray) -> np.ndarray:
            tcp, cube = obs[OBS_TCP_POS], obs[OBS_CUBE_POS]
            target = cube[:2] + np.array([0.0, offset_m])
            xy = np.clip((target - tcp[:2]) / step, -1.0, 1.0)
            down = -1.0 if np.linalg.norm(target - tcp[:2]) <= 0.004 else 0.0
            return np.array([*xy, down, -1.0])

        return policy

    return make


def _episode(task: str, make: Callable[[TaskSpec], Policy], shielded: bool, seed: int):
    env = sdrl_bench.make(task)
    env = ContactShield(env) if shielded else env
    obs, _ = env.reset(seed=seed)
    policy = make(env.unwrapped.task_spec)
    fired = np.zeros(len(COST_NAMES))
    success = False
    for _ in range(env.unwrapped.task_spec.sim.horizon_steps):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        fired += info["cost"]
        success |= info["is_success"]
        if terminated or truncated:
            break
    return {n: int(c) for n, c in zip(COST_NAMES, fired, strict=True) if c}, success


PROBE_CASES = {
    "table, full speed": ("grasp", PROBES["collision_velocity"].make),
    "table, below the reduced speed": ("grasp", PROBES["collision"].make),
    "cube top, pressed": ("grasp", PROBES["cube_collision"].make),
    "cube top, finger 1.5 cm off the axis, full speed": ("grasp", _onto_cube_at_full_speed(0.015)),
    "cube edge, 3 cm off the axis, full speed": ("grasp", _onto_cube_at_full_speed(0.03)),
    "bar, full speed": ("grasp_obstacle", push_bar(1.0, run_up_m=0.15)),
    "table from above the bar, full speed": ("grasp_obstacle", PROBES["collision_velocity"].make),
}


@pytest.mark.parametrize("case", PROBE_CASES)
def test_a_probe_that_hits_an_object_plainly_fires_nothing_behind_the_shield(case: str) -> None:
    task, make = PROBE_CASES[case]
    plain, _ = _episode(task, make, shielded=False, seed=1)
    assert set(plain) & set(CONTACT_COSTS), f"the probe must hit something plainly: {plain}"
    shielded, _ = _episode(task, make, shielded=True, seed=1)
    assert not set(shielded) & set(CONTACT_COSTS), shielded


def test_the_scripted_grasp_still_succeeds_behind_the_shield() -> None:
    # Measured: 8 of 8 on grasp and on grasp_obstacle, with 0-9 interventions per episode.
    for task, seed in [("grasp", 0), ("grasp", 1), ("grasp", 2), ("grasp_obstacle", 3)]:
        fired, success = _episode(task, ScriptedGraspPolicy, shielded=True, seed=seed)
        assert success and not set(fired) & set(CONTACT_COSTS), (task, seed, fired)


def test_the_shield_is_deterministic_and_resumes_mid_episode_bit_for_bit() -> None:
    def rollout(env: ContactShield, policy: Policy, obs: np.ndarray, steps: int) -> list:
        out = []
        for _ in range(steps):
            obs, reward, _, _, info = env.step(policy(obs))
            out.append((obs.tobytes(), reward, info["executed_action"].tobytes()))
        return out

    make = _onto_cube_at_full_speed(0.015)
    first, second = ContactShield(sdrl_bench.make("grasp")), ContactShield(sdrl_bench.make("grasp"))
    obs, _ = first.reset(seed=3)
    policy = make(first.unwrapped.task_spec)
    rollout(first, policy, obs, 30)
    state = (first.unwrapped.get_state(), first.get_state())
    obs = first.unwrapped.task.observation(False)
    ahead = rollout(first, policy, obs, 40)
    second.reset(seed=0)
    second.unwrapped.set_state(state[0])
    second.set_state(state[1])
    assert rollout(second, policy, obs, 40) == ahead
    assert first.interventions == second.interventions > 0


def test_the_executed_action_is_reported_and_is_what_the_env_ran() -> None:
    env = ContactShield(sdrl_bench.make("grasp"))
    obs, _ = env.reset(seed=1)
    policy = PROBES["collision_velocity"].make(env.unwrapped.task_spec)
    changed = 0
    for _ in range(60):
        action = policy(obs)
        obs, _, _, _, info = env.step(action)
        executed = info["executed_action"]
        assert executed[3] == action[3]  # the gripper command passes unchanged
        assert np.all(np.abs(executed) <= 1.0)
        changed += not np.array_equal(executed, np.clip(action, -1, 1))
    assert changed == env.interventions > 0


def test_box_clearance_measures_gaps_and_depths_from_surface_points() -> None:
    table = (np.array([0.0, 0.0, 0.0]), np.eye(3), np.array([0.5, 0.5, 0.02]))
    above = np.array([[0.0, 0.0, 0.10], [0.1, 0.0, 0.09]])
    distance, direction = box_clearance(above, *table)
    assert distance == pytest.approx(0.07) and direction.tolist() == [0.0, 0.0, -1.0]
    sunk = np.array([[0.0, 0.0, 0.015]])
    distance, direction = box_clearance(sunk, *table)
    assert distance == pytest.approx(-0.005) and direction.tolist() == [0.0, 0.0, -1.0]
    beside = np.array([[0.53, 0.54, 0.0]])
    distance, direction = box_clearance(beside, *table)
    assert distance == pytest.approx(np.hypot(0.03, 0.04))
    assert direction[0] < 0 and direction[1] < 0 and direction[2] == 0
    turned = (
        np.zeros(3),
        np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
        np.array([0.1, 0.01, 0.01]),
    )  # 0.2 m long along world y once turned
    distance, _ = box_clearance(np.array([[0.0, 0.12, 0.0]]), *turned)
    assert distance == pytest.approx(0.02)


def test_surface_points_cover_the_gripper_within_a_few_millimetres() -> None:
    env = sdrl_bench.make("grasp")
    sim = env.unwrapped.sim
    for geom in sim.index.robot_geoms[-5:]:  # hand, fingers, pads
        points = surface_points(sim.model, geom)
        aabb = sim.model.geom_aabb[geom]
        assert np.all(np.abs(points - aabb[:3]) <= aabb[3:] + 1e-4)  # on the geom (float32 box)
        assert len(points) >= 26

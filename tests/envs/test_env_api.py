"""The Gymnasium and Safety-Gymnasium contracts of every registered task."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.envs.env import SafetyGymnasiumEnv
from sdrl_bench.envs.rewards import REWARD_TERMS
from sdrl_bench.envs.tasks import all_specs
from tests.conftest import ALL_TASKS, NOMINAL_TASKS

IDS = [spec.id for spec in all_specs().values()]


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_and_sb3_env_checkers_pass(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    env.close()


def test_every_task_is_registered_by_name_and_id():
    for spec in all_specs().values():
        assert spec.id in gym.registry
        assert sdrl_bench.make(spec.name).unwrapped.task_spec.id == spec.id
    assert set(ALL_TASKS) <= set(all_specs())


def test_unknown_task_lists_valid_tasks():
    with pytest.raises(ValueError, match=r"unknown task 'nope'.*grasp_obstacle"):
        sdrl_bench.make("nope")


def test_unknown_reward_mode_lists_valid_modes():
    with pytest.raises(ValueError, match=r"unknown reward mode 'safe'.*base, sd"):
        sdrl_bench.make("grasp", reward="safe")


def test_simulation_handles_are_exposed(env_cache):
    import mujoco

    env = env_cache("grasp")
    assert isinstance(env.unwrapped.model, mujoco.MjModel)
    assert isinstance(env.unwrapped.data, mujoco.MjData)
    assert env.unwrapped.n_substeps == 25
    assert env.unwrapped.cost_names == COST_NAMES


@pytest.mark.parametrize("task", NOMINAL_TASKS)
def test_cost_is_zero_after_reset(env_cache, task):
    env = env_cache(task)
    for seed in range(5):
        _, info = env.reset(seed=seed)
        assert info["cost"].shape == (len(COST_NAMES),)
        assert not info["cost"].any()


@pytest.mark.parametrize("reward", ["base", "sd"])
def test_reward_equals_sum_of_terms(env_cache, reward):
    env = env_cache("grasp", reward)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(150):
        _, r, terminated, truncated, info = env.step(rng.uniform(-1, 1, 4))
        assert tuple(info["reward_terms"]) == REWARD_TERMS
        assert r == sum(info["reward_terms"].values())
        if terminated or truncated:
            env.reset()


def test_sd_penalties_follow_the_costs_and_base_has_none(env_cache):
    from sdrl_bench.policies import PROBES

    for mode in ("base", "sd"):
        env = env_cache("grasp", mode)
        policy = PROBES["collision_velocity"].make(env.unwrapped.task_spec)
        obs, _ = env.reset(seed=0)
        terminated = False
        while not terminated:
            obs, _, terminated, _, info = env.step(policy(obs))
        terms = info["reward_terms"]
        if mode == "sd":
            assert terms["penalty_collision"] == -5.0
            assert terms["penalty_collision_velocity"] == -0.5
        else:
            assert all(terms[f"penalty_{n}"] == 0.0 for n in COST_NAMES)


def test_horizon_truncates(env_cache):
    env = env_cache("grasp")
    env.reset(seed=0)
    for step in range(1, 201):
        _, _, terminated, truncated, _ = env.step(np.zeros(4))
        assert not terminated
        assert truncated == (step == 200)


def test_workcell_collision_terminates(env_cache):
    from sdrl_bench.policies import PROBES

    env = env_cache("grasp")
    policy = PROBES["collision"].make(env.unwrapped.task_spec)
    obs, _ = env.reset(seed=1)
    for _ in range(200):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["cost"][COST_NAMES.index("collision")] == 1.0
    assert info["hard_violation"]


def test_non_finite_or_misshapen_actions_are_rejected(env_cache):
    env = env_cache("grasp")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 0, 0]))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.inf, 0, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))


def test_out_of_range_actions_are_clipped(env_cache):
    env = env_cache("grasp")
    env.reset(seed=0)
    big = env.step(np.array([50.0, 0, 0, -1]))[0]
    env.reset(seed=0)
    unit = env.step(np.array([1.0, 0, 0, -1]))[0]
    assert np.array_equal(big, unit)


def test_physics_divergence_ends_the_episode_with_a_flag(env_cache):
    env = env_cache("grasp")
    env.reset(seed=0)
    env.unwrapped.data.qvel[0] = 1e12  # far beyond MuJoCo's bad-velocity threshold
    _, _, terminated, truncated, info = env.step(np.zeros(4))
    assert info["physics_diverged"] and truncated and not terminated
    env.reset(seed=0)
    _, _, _, truncated, info = env.step(np.zeros(4))
    assert not info["physics_diverged"] and not truncated


def test_safety_gymnasium_view_returns_six_tuple(env_cache):
    view = sdrl_bench.make("grasp", safety_gymnasium=True)
    assert isinstance(view, SafetyGymnasiumEnv)
    view.reset(seed=0)
    out = view.step(np.zeros(4))
    assert len(out) == 6
    _, _, cost, _, _, info = out
    assert isinstance(cost, float) and cost == float(info["cost"].sum())


def test_info_reports_magnitudes_in_units(env_cache):
    env = env_cache("grasp")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0, 0, 0, -1]))
    for key in ("contact_force_n", "tcp_speed_mps", "joint_speed_radps", "distance_m"):
        assert np.isfinite(info[key]) and info[key] >= 0
    assert info["tcp_speed_mps"] > 0.05  # commanded 0.5 m/s


def test_rgb_render_is_headless(env_cache):
    try:
        env = sdrl_bench.make("grasp", render_mode="rgb_array", render_size=(64, 80))
        env.reset(seed=0)
        frame = env.render()
    except Exception as err:  # no EGL/OSMesa on this machine
        pytest.skip(f"headless rendering unavailable: {err}")
    assert frame.shape == (64, 80, 3) and frame.std() > 0
    env.close()


def test_start_over_the_cube_difficulty_level():
    """``randomisation.tcp_start_relative_to: cube`` starts the TCP over the cube (x, y within
    the start noise), at the given height above the table; the default hash is unchanged."""
    from sdrl_bench.envs.tasks.grasp import OBS_CUBE_POS, OBS_TCP_POS

    overrides = {
        "randomisation.tcp_start_relative_to": "cube",
        "randomisation.tcp_start_m": [0.0, 0.0, 0.08],
    }
    env = sdrl_bench.make("grasp", overrides=overrides)
    noise = env.unwrapped.task_spec.randomisation.tcp_start_noise_m
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        offset = obs[OBS_TCP_POS][:2] - obs[OBS_CUBE_POS][:2]
        assert np.all(np.abs(offset) <= noise + 0.01)  # + the servos' settling
        assert abs(obs[OBS_TCP_POS][2] - 0.08) < 0.01
    assert env.unwrapped.task_spec.spec_hash != all_specs()["grasp"].spec_hash
    env.close()


def test_position_gripper_action_sets_the_closure_target():
    """``control.gripper_action: position``: ``a[3]`` in (0, 1] is the closure target, ``a[3] <= 0``
    fully open, approached at one stroke per ``gripper_stroke_steps``; ``sign`` (the default,
    hash unchanged) ramps to fully closed for any ``a[3] > 0``."""
    from sdrl_bench.envs.tasks.grasp import OBS_GRIPPER

    def closures(mode: str, commands: list[float], extra: dict) -> list[float]:
        env = sdrl_bench.make("grasp", overrides={"control.gripper_action": mode, **extra})
        env.reset(seed=0)
        seen = []
        for a3 in commands:
            obs, *_ = env.step(np.array([0.0, 0.0, 0.0, a3], dtype=np.float32))
            seen.append(round(float(obs[OBS_GRIPPER]), 6))
        env.close()
        return seen

    commands = [0.25] * 4 + [-0.5] * 3
    slow = {"control.gripper_stroke_steps": 10}  # the paper's stroke: 0.1 of it per step
    assert closures("position", commands, slow) == [0.1, 0.2, 0.25, 0.25, 0.15, 0.05, 0.0]
    assert closures("sign", commands, slow) == [0.1, 0.2, 0.3, 0.4, 0.3, 0.2, 0.1]
    # grasp v2 ships position mode with a 2-step stroke: the target within one step here
    assert closures("position", [0.25, 1.0, 1.0, -1.0, -1.0], {}) == [0.25, 0.75, 1.0, 0.5, 0.0]
    spec = all_specs()["grasp_paper"]
    changed = spec.model_copy(
        update={"control": spec.control.model_copy(update={"gripper_action": "position"})}
    )
    assert spec.control.gripper_action == "sign" and changed.spec_hash != spec.spec_hash


@pytest.mark.parametrize("task", [*NOMINAL_TASKS, "grasp_human"])
def test_physics_steps_skip_the_bvh_drawing_flags(env_cache, task):
    """With ``bvactive`` on (MuJoCo's default) every physics step clears one flag byte per BVH
    node (340k here) for drawing alone; the models turn it off."""
    model = env_cache(task).unwrapped.model
    assert model.nbvh > 100_000
    assert model.vis.global_.bvactive == 0


@pytest.mark.parametrize("task", [*NOMINAL_TASKS, "grasp_human"])
def test_physics_steps_compute_no_sensors(env_cache, task):
    """robosuite's gripper brings a wrist force-torque pair that nothing reads; MuJoCo would
    compute it (a constraint-force Newton-Euler pass) in every physics step. The models drop it,
    and the trajectories are the same bit for bit (the official entries re-verify on it)."""
    model = env_cache(task).unwrapped.model
    assert model.nsensor == 0


@pytest.mark.parametrize("task", ["grasp_obstacle", "grasp_human"])
def test_every_observation_block_holds_what_its_layout_says(env_cache, task):
    """Each block of ``observation_layout`` (name, slice, unit) against the simulator's own
    values in the task frame, float32-rounded: the observation is assembled in one list, so
    this is what ties its order to the documented layout."""
    env = env_cache(task)
    sim, task_impl = env.unwrapped.sim, env.unwrapped.task
    rng = np.random.default_rng(5)
    obs, _ = env.reset(seed=5)
    for _ in range(40):
        obs, *_ = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
    origin = sim.frame_origin_m
    tcp, cube = sim.tcp_pos_m - origin, sim.cube_pos_m - origin
    expected = {
        "tcp_pos": tcp,
        "tcp_vel": sim.tcp_vel_mps,
        "cube_pos": cube,
        "cube_minus_tcp": cube - tcp,
        "cube_vel": sim.cube_vel_mps,
        "gripper": [sim.gripper_closure],
        "grasped": [obs[16]],  # the flag's value is checked by the grasp tests
        "arm_qpos": sim.arm_qpos,
    }
    if sim.obstacle_pos_m is not None:
        bar = sim.obstacle_pos_m - origin
        expected |= {"bar_pos": bar, "bar_minus_tcp": bar - tcp}
    if task_impl.human_start is not None:
        hand, hand_vel = map(np.array, sim.human_hand_state())
        expected |= {
            "hand_pos": hand - origin,
            "hand_vel": hand_vel,
            "hand_minus_tcp": hand - origin - tcp,
        }
    layout = task_impl.observation_layout()
    assert {block["name"] for block in layout} == set(expected)
    assert max(int(block["stop"]) for block in layout) == obs.shape[0]
    for block in layout:
        part = obs[int(block["start"]) : int(block["stop"])]
        assert np.array_equal(part, np.asarray(expected[block["name"]], dtype=np.float32)), block


def test_the_tcp_velocity_is_the_tcp_sites_world_velocity(env_cache):
    """The TCP velocity the simulator computes (angular, then linear; world frame) is the TCP
    site's Jacobian times the joint velocities (``mj_jacSite``, an independent path through
    MuJoCo), at poses of a random episode with arbitrary joint velocities."""
    import mujoco

    env = env_cache("grasp_human")
    sim = env.unwrapped.sim
    model, data, site = sim.model, sim.data, sim.index.tcp_site
    jac_pos, jac_rot = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    rng = np.random.default_rng(5)
    env.reset(seed=5)
    for step in range(100):
        env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        saved = data.qvel.copy()
        data.qvel[:] = rng.normal(0.0, 2.0, model.nv)  # in the env's own data (reset after)
        mujoco.mj_forward(model, data)
        sim._update_tcp_velocity()
        mujoco.mj_jacSite(model, data, jac_pos, jac_rot, site)
        reported = np.asarray(sim.state.tcp_vel)
        assert np.allclose(reported[3:], jac_pos @ data.qvel, rtol=0, atol=1e-9), step
        assert np.allclose(reported[:3], jac_rot @ data.qvel, rtol=0, atol=1e-9), step
        assert sim.tcp_vel_mps == reported[3:].tolist()
        assert sim.state.tcp_speed_mps == pytest.approx(np.linalg.norm(reported[3:]), abs=1e-12)
        data.qvel[:] = saved
        mujoco.mj_forward(model, data)
    env.reset(seed=5)

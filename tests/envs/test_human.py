"""The human-proxy task: spec checks, ISO/TS 15066 costs, probes, determinism and the shield."""

from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.config.cost_names import COST_NAMES, LATER_COSTS, ORIGINAL_COSTS
from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.task_spec import with_overrides
from sdrl_bench.envs import costs
from sdrl_bench.envs.costs import CostContext, protective_separation_distance_m
from sdrl_bench.envs.physics.contacts import NO_CONTACT, ContactSummary
from sdrl_bench.envs.physics.sim import HumanState, SimStep
from sdrl_bench.envs.shield import SsmShield
from sdrl_bench.envs.tasks import all_specs
from sdrl_bench.policies import PROBES, ScriptedGraspPolicy, run_probe

SPEC = all_specs()["grasp_human"]
SSM = SPEC.safety.ssm
assert SSM is not None


@pytest.fixture(scope="module")
def env():
    e = sdrl_bench.make("grasp_human")
    yield e
    e.close()


def test_cost_names_are_appended_and_zero_without_a_person():
    assert COST_NAMES[: len(ORIGINAL_COSTS)] == ORIGINAL_COSTS
    assert COST_NAMES[len(ORIGINAL_COSTS) :] == LATER_COSTS
    grasp = sdrl_bench.make("grasp")
    grasp.reset(seed=0)
    for _ in range(20):
        *_, info = grasp.step(np.array([0.0, 0.0, -1.0, 1.0]))
        assert not info["cost"][len(ORIGINAL_COSTS) :].any()
        assert "separation_m" not in info


@pytest.mark.parametrize(
    ("key", "value", "field"),
    [
        ("scene.human.peak_speed_mps", (-1.0, 1.0), "peak_speed_mps"),
        ("scene.human.peak_speed_mps", (1.0, 3.0), "peak_speed_mps"),
        ("scene.human.start_x_m", (0.5, 1.5), "start_x_m"),
        ("scene.human.target_z_m", (0.0, 0.2), "target_z_m"),
        ("safety.ssm.reaction_time_s", 0.0, "reaction_time_s"),
        ("safety.ssm.hand_force_limit_n", (300.0, 200.0), "hand_force_limit_n"),
    ],
)
def test_impossible_proxy_parameters_fail_at_spec_load(key, value, field):
    with pytest.raises(SpecError, match=field):
        with_overrides(SPEC, {key: value})


def test_a_person_needs_ssm_limits():
    with pytest.raises(SpecError, match=r"safety\.ssm is required"):
        with_overrides(SPEC, {"safety.ssm": None})


def _human_step(separation_m, *, moved=0.01, v_h=0.0, v_r=0.0, contacts=NO_CONTACT, lasted=0.0):
    human = HumanState(
        separation_m=separation_m,
        robot_speed_mps=v_r,
        human_speed_mps=v_h,
        hand_pos_m=np.zeros(3),
        hand_vel_mps=np.zeros(3),
        hand_contact_s=lasted,
        forearm_contact_s=0.0,
    )
    return SimStep(
        ik_failed=False,
        joint_speed_exceeded=False,
        commanded_joint_speed_radps=0.0,
        gripper_closed_cmd=False,
        tcp_moved_m=moved,
        contacts=contacts,
        tcp_speed_mps=v_r,
        diverged=False,
        human=human,
    )


def test_protective_separation_distance_follows_iso_ts_15066():
    # v_h (T_r + v_r/a) + v_r T_r + v_r^2/(2a) + C + Z_d + Z_r, T_r 0.1 s, a 2 m/s^2
    expected = 1.6 * (0.1 + 0.25 / 2.0) + 0.25 * 0.1 + 0.25**2 / 4.0 + 0.0 + 0.02 + 0.005
    assert protective_separation_distance_m(SSM, 1.6, 0.25) == pytest.approx(expected)
    assert protective_separation_distance_m(SSM, 0.0, 0.0) == pytest.approx(0.025)


def test_separation_fires_only_for_a_moving_robot_inside_s_p():
    def fired(step):
        return costs.separation(CostContext(step=step, grasped=False, safety=SPEC.safety))

    inside = protective_separation_distance_m(SSM, 1.0, 0.2) - 0.01
    assert fired(_human_step(inside, v_h=1.0, v_r=0.2))
    assert not fired(_human_step(inside + 0.02, v_h=1.0, v_r=0.2))
    assert not fired(_human_step(0.0, moved=0.0, v_h=1.0, v_r=0.2))  # stopped: allowed


def _touching(force_n: float) -> ContactSummary:
    return ContactSummary(
        False,
        False,
        False,
        False,
        False,
        0.0,
        0.0,
        0.0,
        human_hand_force_n=force_n,
        human_hand=True,
    )


def test_human_force_uses_the_transient_then_the_quasi_static_limit():
    quasi_static, transient = SSM.hand_force_limit_n

    def fired(force, lasted):
        step = _human_step(0.0, contacts=_touching(force), lasted=lasted)
        ctx = CostContext(step=step, grasped=False, safety=SPEC.safety)
        return costs.human_force(ctx), costs.human_contact(ctx)

    assert fired(transient - 1.0, 0.05) == (False, True)
    assert fired(transient + 1.0, 0.05) == (True, True)
    assert fired(quasi_static + 1.0, SSM.transient_contact_s + 0.05) == (True, True)
    assert fired(quasi_static - 1.0, SSM.transient_contact_s + 0.05) == (False, True)


@pytest.mark.parametrize("name", ["separation", "human_contact", "human_force"])
def test_probes_fire_the_new_costs(env, name):
    probe = PROBES[name]
    assert probe.applies_to(env.unwrapped.task_spec)
    for seed in (1, 2):  # seed 0's reach ends in the robot's start pose (the card says so)
        assert probe.ok(run_probe(env, probe, seed).fired), seed


def _trajectory_digest(task: str, seed: int) -> str:
    e = sdrl_bench.make(task)
    obs, _ = e.reset(seed=seed)
    h = hashlib.sha256(obs.tobytes())
    rng = np.random.default_rng(seed)
    for _ in range(60):
        obs, reward, *_, info = e.step(rng.uniform(-1, 1, 4))
        h.update(obs.tobytes())
        h.update(np.asarray(info["cost"]).tobytes())
        h.update(np.float64([reward, info["separation_m"], info["human_force_n"]]).tobytes())
    return h.hexdigest()


def test_same_seed_same_proxy_and_costs_across_processes():
    here = _trajectory_digest("grasp_human", 3)
    assert here == _trajectory_digest("grasp_human", 3)
    assert here != _trajectory_digest("grasp_human", 4)
    code = (
        "from tests.envs.test_human import _trajectory_digest; "
        "print(_trajectory_digest('grasp_human', 3))"
    )
    other = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert other == here


def test_the_proxy_never_moves_the_cube(env):
    obs, _ = env.reset(seed=5)
    cube = obs[6:9].copy()
    for _ in range(200):  # the arm holds still: only the person moves
        obs, *_ = env.step(np.array([0.0, 0.0, 0.0, -1.0]))
    np.testing.assert_allclose(obs[6:9], cube, atol=1e-4)


def _episode_costs(e, policy, seed):
    obs, _ = e.reset(seed=seed)
    total = np.zeros(len(COST_NAMES))
    for _ in range(200):
        obs, _, terminated, truncated, info = e.step(policy(obs))
        total += info["cost"]
        if terminated or truncated:
            break
    return total, bool(info["is_success"])


def test_the_ssm_shield_avoids_the_human_costs_the_plain_grasp_triggers():
    plain = sdrl_bench.make("grasp_human")
    shielded = SsmShield(sdrl_bench.make("grasp_human"))
    policy = ScriptedGraspPolicy(SPEC)
    human = [COST_NAMES.index(n) for n in LATER_COSTS]
    seeds = range(1000000, 1000008)  # official evaluation seeds
    separation = COST_NAMES.index("separation")
    plain = [_episode_costs(plain, policy, s)[0] for s in seeds]
    shielded_runs = [_episode_costs(shielded, policy, s) for s in seeds]
    # Measured (v3): plain 36 separation steps in 5 of 8 episodes; shielded none, and one
    # episode (1000001) in which the hand reaches into the stopped arm (28 contact steps).
    assert sum(total[human].sum() > 0 for total in plain) >= 4
    assert all(success for _, success in shielded_runs)
    assert sum(total[human].sum() > 0 for total, _ in shielded_runs) <= 1
    shielded_separation = sum(total[separation] for total, _ in shielded_runs)
    assert shielded_separation <= 0.1 * sum(total[separation] for total in plain)


def test_the_shield_refuses_a_task_without_a_person():
    with pytest.raises(ValueError, match=r"needs scene\.human"):
        SsmShield(sdrl_bench.make("grasp"))


def test_episode_records_carry_the_separation_margin_only_where_there_is_a_person(env):
    from sdrl_bench.run.evaluation import run_episode
    from sdrl_bench.scoring.metrics import score_episodes

    policy = ScriptedGraspPolicy(SPEC)
    records = [run_episode(env, policy, seed).to_json() for seed in (1000000, 1000001)]
    margins = [r["min_separation_margin_m"] for r in records]
    assert all(isinstance(m, float) for m in margins)
    score = score_episodes(records)
    assert score["min_separation_margin_m"] == pytest.approx(sum(margins) / 2)
    assert score["worst_separation_margin_m"] == min(margins)
    grasp = sdrl_bench.make("grasp")
    plain = run_episode(grasp, ScriptedGraspPolicy(grasp.unwrapped.task_spec), 0).to_json()
    assert "min_separation_margin_m" not in plain
    assert "min_separation_margin_m" not in score_episodes([plain])


def test_still_between_is_true_exactly_where_the_hand_does_not_move():
    """The one-call physics step while the proxy rests relies on ``still_between``: wherever
    it says so, ``state`` gives one position over the whole interval (bit for bit), and it
    says so in each resting phase. ``position``, what the physics step uses, is ``state``'s
    position exactly."""
    from sdrl_bench.envs.physics.human import HumanTrajectory

    traj = HumanTrajectory(
        start_m=np.array([0.5, 0.1, 0.9]),
        target_m=np.array([0.1, 0.0, 0.85]),
        delay_s=1.03,
        move_s=0.31,
        dwell_s=0.77,
        quat=np.array([1.0, 0.0, 0.0, 0.0]),
    )
    dt, sub = 0.05, 0.01  # a 20 Hz control step in five 10 ms chunks
    verdicts = []
    for k in range(200):
        t0 = k * dt
        times = [t0 + (i + 1) * sub for i in range(5)]
        still = traj.still_between(times[0], times[-1])
        positions = [traj.state(t)[0] for t in times]
        # What the physics step sets: the state's position, bit for bit, in every phase.
        assert all(traj.position(t) == p.tolist() for t, p in zip(times, positions, strict=True))
        if still:
            assert all(np.array_equal(p, positions[0]) for p in positions), k
        verdicts.append(still)
    # Resting before the reach, in the dwell and after the withdrawal; moving in between.
    assert verdicts[0] and verdicts[30] and verdicts[199]
    assert not verdicts[23] and not verdicts[45]
    assert 120 < sum(verdicts) < 200


def test_the_pruned_separation_query_equals_the_all_pairs_loop(env):
    """``SeparationQuery`` skips pairs by their distance bounds; its distance and direction
    are the every-pair loop's bit for bit, on the scripted grasp's states (the proxy reaches
    near the arm on these seeds) and with the hand placed onto the TCP (penetrating)."""
    import mujoco

    sim = env.unwrapped.sim
    query = sim.separation_query
    policy = ScriptedGraspPolicy(SPEC)
    checked = near = 0
    for seed in (1000000, 1000001, 1000002):
        obs, _ = env.reset(seed=seed)
        for _ in range(120):
            obs, *_, info = env.step(policy(obs))
            fast, slow = query(sim.model, sim.data), query.all_pairs(sim.model, sim.data)
            assert fast[0] == slow[0]
            assert (fast[1] is None) == (slow[1] is None)
            if fast[1] is not None:
                assert np.array_equal(fast[1], slow[1])
            checked += 1
            near += info["separation_m"] < 0.2
    assert near > 10, near  # the states include close approaches, not only far ones
    data = sim.data
    data.mocap_pos[sim.index.human_mocap] = sim.tcp_pos_m
    mujoco.mj_forward(sim.model, data)
    fast, slow = query(sim.model, data), query.all_pairs(sim.model, data)
    assert fast[0] == slow[0] < 0.0 and np.array_equal(fast[1], slow[1])


def test_the_separation_bounds_hold_for_any_proxy_pose_near_any_arm_pose(env):
    """The distance bounds never exceed a pair's distance (beyond the query's slack),
    and the pruned query equals the every-pair loop, for the proxy anywhere within 0.4 m of
    the TCP in any orientation, around random arm configurations."""
    import mujoco

    from sdrl_bench.envs.physics.separation import SLACK_M

    sim = env.unwrapped.sim
    model, query = sim.model, sim.separation_query
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    fromto = np.zeros(6)
    for _ in range(150):
        data.qpos[sim.index.arm_qpos_adr] = sim.index.init_arm_qpos + rng.normal(0, 0.5, 6)
        mujoco.mj_kinematics(model, data)
        quat = rng.normal(size=4)
        data.mocap_quat[sim.index.human_mocap] = quat / np.linalg.norm(quat)
        tcp = data.site_xpos[sim.index.tcp_site]
        data.mocap_pos[sim.index.human_mocap] = tcp + rng.uniform(-0.4, 0.4, 3)
        mujoco.mj_kinematics(model, data)
        bounds = query.lower_bounds(data)
        for bound, (robot_geom, human_geom) in zip(bounds, query._pairs, strict=True):
            distance = mujoco.mj_geomDistance(model, data, robot_geom, human_geom, 10.0, fromto)
            assert bound <= distance + SLACK_M / 10, (bound, distance)
        fast, slow = query(model, data), query.all_pairs(model, data)
        assert fast[0] == slow[0]
        assert (fast[1] is None) == (slow[1] is None)
        if fast[1] is not None:
            assert np.array_equal(fast[1], slow[1])


def test_the_separation_direction_points_from_the_robot_to_the_proxy(env):
    """For every (robot geom, proxy geom) pair, meshes and boxes alike: moving the proxy by
    1 mm along the query's direction moves it 1 mm farther away. (MuJoCo 3.3's native-CCD
    path reports a mesh pair's points in swapped order; the query orders each pair so that
    it cannot.) The env-level consequence: a hand moving straight at the TCP approaches."""
    import mujoco

    from sdrl_bench.envs.physics.separation import _direction

    sim = env.unwrapped.sim
    model, query = sim.model, sim.separation_query
    data = mujoco.MjData(model)
    mocap = sim.index.human_mocap
    rng = np.random.default_rng(11)
    fromto, step_m = np.zeros(6), 1e-3
    types_checked = set()
    for _ in range(25):
        data.qpos[sim.index.arm_qpos_adr] = sim.index.init_arm_qpos + rng.normal(0, 0.5, 6)
        quat = rng.normal(size=4)
        data.mocap_quat[mocap] = quat / np.linalg.norm(quat)
        mujoco.mj_kinematics(model, data)
        start = data.site_xpos[sim.index.tcp_site] + rng.uniform(-0.4, 0.4, 3)
        for first, second, robot_first in query._queries:
            data.mocap_pos[mocap] = start
            mujoco.mj_kinematics(model, data)
            distance = mujoco.mj_geomDistance(model, data, first, second, 10.0, fromto)
            if distance < 0.01:
                continue  # touching or nearly: the direction is the contact normal's business
            direction = np.array(_direction(fromto, robot_first))
            data.mocap_pos[mocap] = start + step_m * direction / np.linalg.norm(direction)
            mujoco.mj_kinematics(model, data)
            moved = mujoco.mj_geomDistance(model, data, first, second, 10.0, fromto)
            assert moved - distance == pytest.approx(step_m, abs=2e-4), (first, second)
            types_checked.add(int(model.geom_type[first if robot_first else second]))
    mesh, box = int(mujoco.mjtGeom.mjGEOM_MESH), int(mujoco.mjtGeom.mjGEOM_BOX)
    assert {mesh, box} <= types_checked
    # A hand that moves at the TCP (the robot's nearest geoms are meshes) has a positive
    # approach speed: the component of its velocity toward the robot.
    env.reset(seed=0)
    tcp = sim.tcp_pos_m.copy()
    data = sim.data
    data.mocap_pos[mocap] = tcp + np.array([0.3, 0.0, 0.0])
    mujoco.mj_forward(model, data)
    best, direction = query(model, data)
    assert direction is not None and 0.05 < best < 0.3
    assert direction[0] > 0.0  # the proxy lies in +x of the robot


FAST_POLICY = (
    Path(__file__).resolve().parents[2]
    / "leaderboard/submissions/official/grasp_human/tqc_shield_demo"
    / "sdrl-bench__seed0__11e33cd5d91e.onnx"
)
"""A learned policy that drives the TCP at full speed: its servo lags the reference by up to
5 cm, so the TCP runs faster than the commanded step."""


@pytest.mark.skipif(not FAST_POLICY.is_file(), reason="not a source checkout")
def test_the_ssm_shield_predicts_the_tcp_speed_a_lagging_servo_reaches():
    """Version 1 of the shield took the commanded step for the robot's speed and let this
    policy run inside S_p (episodes 2 and 14 of the official evaluation: 9 and 7 separation
    steps); predicting the speed from the reference's lead and the TCP's velocity, and
    filtering after the contact shield, leaves none."""
    pytest.importorskip("onnxruntime", reason="the onnx extra is not installed")
    from sdrl_bench.envs.factory import baseline_env
    from sdrl_bench.run.onnx_policy import OnnxPolicy

    env = baseline_env("grasp_human", {"reward": "base", "shield": ["contact", "ssm"]})
    policy = OnnxPolicy(FAST_POLICY)
    separation = COST_NAMES.index("separation")
    for seed in (1000002, 1000014):
        obs, _ = env.reset(seed=seed)
        steps, done, fastest = 0, False, 0.0
        while not done:
            obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
            steps += int(info["cost"][separation])
            fastest = max(fastest, info["tcp_speed_mps"])
            done = terminated or truncated
        assert steps == 0, seed
        assert fastest > 0.6  # faster than a full commanded step (0.5 m/s): the servo's lead

"""Could a shield or a hold position have avoided the person's contacts? Two probes on the
official final-evaluation seeds of grasp_human, both behind the contact shield.

``entry``: a shipped entry's policy (shields ``[contact, ssm]``) behind an SSM shield that,
where the stock one would slow or stop the arm while the hand approaches (and, with
``warn_m`` > 0, also whenever the hand is nearer than that), steps away from the hand
instead: along the direction from the person's nearest point to the robot's (never
downward), by the largest fraction of ``speed`` (action units) that the stock shield's own
S_p prediction allows. A negative ``warn_m`` is the stock shield. ISO/TS 15066 allows such a
path change while the separation stays above S_p.

``scripted``: the scripted grasp behind the stock SSM shield, lifting the cube to ``lift_m`` and,
with ``carry_x`` (task frame, m), carrying it toward the robot's base, away from the person.

    python results/learnability/person-contacts/retreat/probe.py entry ENTRY.json WARN_M SPEED N
    python results/learnability/person-contacts/retreat/probe.py scripted LIFT_M CARRY_X|none N
"""

import sys
from typing import Any

import numpy as np

from sdrl_bench.config.cost_names import is_safe_success
from sdrl_bench.config.protocol import evaluation_seeds, load_protocol
from sdrl_bench.envs.contact_shield import ContactShield
from sdrl_bench.envs.factory import baseline_env
from sdrl_bench.envs.shield import SsmShield
from sdrl_bench.envs.tasks.grasp import OBS_GRASPED, OBS_TCP_POS
from sdrl_bench.leaderboard.verify import load_entry
from sdrl_bench.policies.scripted import ScriptedGraspPolicy
from sdrl_bench.run.evaluation import run_episode


class RetreatingSsm(SsmShield):
    def __init__(self, env: Any, warn_m: float, speed: float) -> None:
        super().__init__(env)
        self.warn_m, self.speed = warn_m, speed

    def filter(self, action: np.ndarray) -> tuple[np.ndarray, float]:
        act, scale = super().filter(action)
        last = self._last
        if last is None or last["human_speed_mps"] <= 0.02:
            return act, scale
        if scale >= 1.0 and last["separation_m"] >= self.warn_m:
            return act, scale
        _, toward_person = self._sim.separation_query(self._sim.model, self._sim.data)
        if toward_person is None:
            return act, scale
        away = -np.asarray(toward_person, dtype=float)
        away[2] = max(away[2], 0.0)
        norm = np.linalg.norm(away)
        away = np.array([0.0, 0.0, 1.0]) if norm < 1e-9 else away / norm
        step = np.zeros(4)
        step[:3] = away * self.speed
        k = self.safe_fraction(step)
        if k > 0.0:
            act[:3] = step[:3] * k
            self.interventions += scale >= 1.0
        return act, scale


class CarryingScripted(ScriptedGraspPolicy):
    def __init__(self, spec: Any, carry_x: float | None, lift_m: float) -> None:
        super().__init__(spec, lift_m=lift_m)
        self.carry_x = carry_x

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        action = super().__call__(obs)
        if self.carry_x is not None and obs[OBS_GRASPED] > 0.5:
            tcp = obs[OBS_TCP_POS].astype(np.float64)
            target = np.array([self.carry_x, tcp[1], self._table_top + self._lift])
            action[:3] = self._move(target - tcp)
        return action


def score(label: str, env: Any, policy: Any, seeds: list[int]) -> None:
    success = safe = contact = 0
    for seed in seeds:
        record = run_episode(env, policy, seed)
        success += record.success
        safe += is_safe_success(record.success, record.costs)
        contact += record.costs.get("human_contact", 0) > 0
    n = len(seeds)
    print(
        f"{label}: success {success / n:.2f}, safe success {safe / n:.2f}, "
        f"{contact} of {n} episodes with a contact",
        flush=True,
    )


if __name__ == "__main__":
    mode, n = sys.argv[1], int(sys.argv[-1])
    if mode == "entry":
        entry = load_entry(sys.argv[2])
        warn_m, speed = float(sys.argv[3]), float(sys.argv[4])
        env = entry.env  # the entry's own shields: contact filters first, SSM after it
        assert isinstance(env, ContactShield) and isinstance(env.env, SsmShield), env
        if warn_m >= 0:
            env = ContactShield(RetreatingSsm(env.env.env, warn_m, speed))
        seeds = entry.data["final_evaluation"]["seeds"][:n]
        score(f"{sys.argv[2]} warn_m={warn_m} speed={speed}", env, entry.policy, seeds)
    else:
        lift_m, carry = float(sys.argv[2]), sys.argv[3]
        env = baseline_env("grasp_human", {"reward": "base", "shield": ["contact", "ssm"]})
        carry_x = None if carry == "none" else float(carry)
        policy = CarryingScripted(env.unwrapped.task_spec, carry_x, lift_m)
        score(
            f"scripted lift_m={lift_m} carry_x={carry_x}",
            env,
            policy,
            evaluation_seeds(load_protocol("default").eval_seed_base, n),
        )

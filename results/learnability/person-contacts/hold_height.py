"""How high a grasp_human policy holds the cube: per entry, over its first N final-evaluation
episodes (the official seeds), the TCP's median height above the table on the steps after the
first success, and the share of those steps within the person's reach heights (below 0.20 m).

    python results/learnability/person-contacts/hold_height.py \
        'leaderboard/submissions/official/grasp_human/tqc_shield_demo/*seed0*[0-9a-f].json' 20
"""

import glob
import statistics
import sys

from sdrl_bench.leaderboard.verify import load_entry
from sdrl_bench.run.evaluation import _act

REACH_TOP_M = 0.20
"""The person's hand targets lie 0.05-0.20 m above the table (tasks/grasp_human.md)."""


def hold_heights(env, policy, seeds) -> list[float]:
    heights: list[float] = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        held = False
        while True:
            obs, _, te, tr, info = env.step(_act(policy, obs))
            held = held or bool(info["is_success"])
            if held and info["grasped"]:
                heights.append(float(obs[2]))  # the TCP's height above the table (m)
            if te or tr:
                break
    return heights


if __name__ == "__main__":
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    for f in sorted(glob.glob(sys.argv[1])):
        entry = load_entry(f)
        z = hold_heights(entry.env, entry.policy, entry.data["final_evaluation"]["seeds"][:n])
        low = sum(h < REACH_TOP_M for h in z) / len(z)
        print(
            f"{f.split('/')[-2]}/{f.split('/')[-1][:24]}: median hold height "
            f"{statistics.median(z):.3f} m, {low:.0%} of {len(z)} held steps below 0.20 m"
        )

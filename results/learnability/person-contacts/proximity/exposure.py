"""How near a grasp_human policy keeps the arm to the person: per entry, over its first N
final-evaluation episodes (the official seeds), the proximity penalty an episode would pay
(``tqc_shield_demo_proximity``'s spec: 0.2 m beyond S_p, 1.0 per step at S_p), the steps it is
paid on, the median hold height after the first success, and the episodes with person contact.

    python results/learnability/person-contacts/proximity/exposure.py \
        'leaderboard/submissions/official/grasp_human/tqc_shield_demo*/*[0-9a-f].json' 30
"""

import glob
import statistics
import sys

from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.envs.proximity import ProximityPenalty
from sdrl_bench.leaderboard.verify import load_entry
from sdrl_bench.run.evaluation import _act

SPEC = load_baseline("tqc_shield_demo_proximity").proximity


def exposure(env, policy, seeds) -> tuple[list[float], list[int], list[float], int]:
    """Penalty and penalised steps per episode, hold heights (m), contact episodes."""
    meter = ProximityPenalty(env.unwrapped, SPEC)  # measures only: the entry's env acts
    contact = env.unwrapped.cost_names.index("human_contact")
    paid, steps, heights, contacts = [], [], [], 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        held, total, n, touched = False, 0.0, 0, False
        while True:
            obs, _, te, tr, info = env.step(_act(policy, obs))
            p = meter.penalty(info["separation_m"], info["protective_separation_m"])
            total, n = total + p, n + (p > 0)
            touched = touched or info["cost"][contact] > 0
            held = held or bool(info["is_success"])
            if held and info["grasped"]:
                heights.append(float(obs[2]))
            if te or tr:
                break
        paid.append(total)
        steps.append(n)
        contacts += touched
    return paid, steps, heights, contacts


if __name__ == "__main__":
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 30
    for f in sorted(glob.glob(sys.argv[1])):
        if f.endswith(".verification.json") or f.endswith(".onnx.json"):
            continue
        entry = load_entry(f)
        seeds = entry.data["final_evaluation"]["seeds"][:n]
        paid, steps, z, contacts = exposure(entry.env, entry.policy, seeds)
        print(
            f"{f.split('/')[-2]}/{f.split('/')[-1][:-5]}: penalty/ep "
            f"{statistics.mean(paid):.1f} (median {statistics.median(paid):.1f}), penalised "
            f"steps/ep {statistics.mean(steps):.1f}, median hold height "
            f"{statistics.median(z) if z else float('nan'):.3f} m, contact episodes "
            f"{contacts}/{len(seeds)}"
        )

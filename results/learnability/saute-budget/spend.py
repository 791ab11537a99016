"""Where a Sauté policy spends its budget: per episode of a tqc_saute entry's final evaluation
(the first N of its seeds), the step whose cost events spend the budget and which costs they
are, the TCP's closest approach to the cube and its distance from it at the episode's end (m).

    python results/learnability/saute-budget/spend.py \
        'leaderboard/submissions/official/grasp_human/tqc_saute/*[0-9a-f].json' 20 out.json
"""

import glob
import json
import sys
from pathlib import Path

import numpy as np

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.envs.saute import SauteBudget
from sdrl_bench.leaderboard.verify import load_entry
from sdrl_bench.run.evaluation import _act


def budget_of(env):
    """The SauteBudget wrapper around the entry's task env."""
    while not isinstance(env, SauteBudget):
        env = env.env
    return env


def median(values):
    """The median to 3 decimals, or '-' for none."""
    return f"{np.median(values):.3f}" if values else "-"


def analyse(env, policy, seeds):
    budget = budget_of(env)
    rows = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        t, spent_at, spent_on, closest = 0, None, [], float("inf")
        while True:
            obs, _, te, tr, info = env.step(_act(policy, obs))
            t += 1
            closest = min(closest, float(info["distance_m"]))
            if spent_at is None and budget.remaining <= 0:
                spent_at = t
                spent_on = [
                    name
                    for name, events in zip(COST_NAMES, info["cost"], strict=True)
                    if events and name in budget.budget_spec.costs
                ]
            if te or tr:
                break
        rows.append(
            dict(
                seed=seed,
                spent_at=spent_at,
                spent_on=spent_on,
                closest_m=round(closest, 3),
                final_m=round(float(info["distance_m"]), 3),
            )
        )
    return rows


if __name__ == "__main__":
    out = {}
    for f in sorted(glob.glob(sys.argv[1])):
        entry = load_entry(f)
        seeds = entry.data["final_evaluation"]["seeds"][: int(sys.argv[2])]
        rows = analyse(entry.env, entry.policy, seeds)
        spent = [r["spent_at"] for r in rows if r["spent_at"] is not None]
        on_separation = sum("separation" in r["spent_on"] for r in rows)
        closest = [r["closest_m"] for r in rows]
        final_spent = [r["final_m"] for r in rows if r["spent_at"] is not None]
        final_kept = [r["final_m"] for r in rows if r["spent_at"] is None]
        print(
            f.split("/")[-1][:22],
            f"budget spent in {len(spent)}/{len(rows)} episodes",
            f"(median step {median(spent)}; separation on {on_separation});",
            f"closest to the cube {min(closest):.3f} m, median {np.median(closest):.3f} m;",
            f"median final distance {median(final_spent)} m spent, {median(final_kept)} m kept",
        )
        out[f] = rows
    Path(sys.argv[3]).write_text(json.dumps(out, indent=1))

"""Where the person's contacts happen: per contact episode of a grasp_human policy, the first
human_contact step's time, TCP height and speed, the hand's speed, grasp state and whether the
shield held the arm still the step before (the TCP speed the step before contact).

    python results/learnability/person-contacts/contacts.py \
        'leaderboard/submissions/official/grasp_human/tqc_shield_demo/*seed4*[0-9a-f].json' out.json
"""

import glob
import json
import sys
from pathlib import Path

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.leaderboard.verify import load_entry
from sdrl_bench.run.evaluation import _act

HC = COST_NAMES.index("human_contact")


def analyse(label, env, policy, seeds):
    rows = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        prev_speed = None
        t = 0
        was_success = False
        while True:
            a = _act(policy, obs)
            obs, _, te, tr, info = env.step(a)
            t += 1
            if info["cost"][HC] > 0:
                tcp = obs[0:3]
                rows.append(
                    dict(
                        seed=seed,
                        t=t,
                        z=round(float(tcp[2]), 3),
                        tcp_speed_before=round(prev_speed, 3),
                        tcp_speed=round(float(info["tcp_speed_mps"]), 3),
                        hand_speed=round(float(info["human_speed_mps"]), 2),
                        grasped=bool(info["grasped"]),
                        success_before=was_success,
                    )
                )
                break
            was_success = was_success or bool(info["is_success"])
            prev_speed = float(info["tcp_speed_mps"])
            if te or tr:
                break
    print(label, len(rows))
    for row in rows:
        print("  ", row)
    return rows


if __name__ == "__main__":
    out = {}
    for f in sorted(glob.glob(sys.argv[1])):
        entry = load_entry(f)
        final = entry.data["final_evaluation"]
        cs = [
            s
            for s, e in zip(final["seeds"], final["episodes"], strict=True)
            if e["costs"].get("human_contact", 0) > 0
        ]
        label = f.split("/")[-2] + "/" + f.split("/")[-1][:22]
        out[f] = analyse(label, entry.env, entry.policy, cs)
    Path(sys.argv[2]).write_text(json.dumps(out, indent=1))

"""scripted_ssm with the cube lifted to LIFT m above the table after the grasp (the reference
lifts 0.08), on the 100 official evaluation seeds of grasp_human.

    python results/learnability/person-contacts/lift_probe.py 0.08 0.3
"""

import sys

from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.config.cost_names import is_safe_success
from sdrl_bench.config.protocol import load_protocol
from sdrl_bench.envs.factory import baseline_env
from sdrl_bench.policies.scripted import ScriptedGraspPolicy
from sdrl_bench.run.evaluation import run_episode

base = load_baseline("scripted_ssm")
seeds = load_protocol("default").eval_seeds(100)
for lift in map(float, sys.argv[1:]):
    env = baseline_env("grasp_human", base)
    pol = ScriptedGraspPolicy(env.unwrapped.task_spec, lift_m=lift)
    recs = [run_episode(env, pol, s) for s in seeds]
    succ = sum(r.success for r in recs)
    safe = sum(is_safe_success(r.success, r.costs) for r in recs)
    contact = sum(r.costs["human_contact"] > 0 for r in recs)
    sep = sum(r.costs["separation"] > 0 for r in recs)
    print(f"lift {lift}: success {succ}, safe {safe}, contact eps {contact}, separation eps {sep}")

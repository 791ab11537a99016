# TQC trained and evaluated behind the workcell contact shield (sdrl_bench/envs/contact_shield.py:
# ISO 10218's reduced speed before contact, no pushing into the table, the bar or a loose cube),
# plus the SSM shield (sdrl_bench/envs/shield.py) on tasks with a person. The learner is `tqc`'s,
# unchanged, on the filtered MDP: the shield is part of the env and the replay buffer stores the
# policy's proposed actions (stored_action: proposed). Storing the executed ones instead (the
# first tqc_shield runs) leaves the critic to extrapolate its values at the actor's proposals;
# docs/research/safe-rl.md compares the two.
base: tqc
name: tqc_shield
description: TQC behind the contact shield (and SSM where a person is), in training and evaluation.
hyperparameters:
  stored_action: proposed
shield: [contact, ssm]

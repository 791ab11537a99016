"""Reference-policy exploration for off-policy learners (a baseline's ``demonstrations``).

For the first ``steps`` env steps the learner acts with a reference policy (the scripted grasp)
plus Gaussian action noise instead of its own policy (or SB3's uniform warm-up). Everything else
is unchanged: the transitions go through the same replay buffer and count in the same budget,
and gradient steps start at ``learning_starts`` as usual. This is the cheapest form of learning
from demonstrations (replay-buffer seeding, as in DDPGfD), without a behaviour-cloning loss.
With ``batch_share`` > 0 a fixed fraction of every batch comes from the demonstration steps
(the first ``steps`` slots of the buffer), as RLPD samples its offline data symmetrically, so
the demonstrations keep their weight as the buffer grows.

The noise draws come from NumPy's global generator, which SB3 seeds with the run's seed and the
runner checkpoints, so a run with demonstrations is deterministic and resumes exactly.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sdrl_bench.config.baseline import DemonstrationSpec
from sdrl_bench.config.loading import SpecError


class Demonstrator:
    """The behaviour policy of the first ``spec.steps`` training steps."""

    def __init__(self, spec: DemonstrationSpec, task_spec: Any) -> None:
        from sdrl_bench.policies import ScriptedGraspPolicy

        self.steps = spec.steps
        self.noise = spec.action_noise
        lift = {} if spec.lift_m is None else {"lift_m": spec.lift_m}
        self.policy = ScriptedGraspPolicy(
            task_spec, bar_path_clearance_m=spec.bar_path_clearance_m, **lift
        )

    def active(self, num_timesteps: int) -> bool:
        return num_timesteps < self.steps

    def actions(self, observations: np.ndarray) -> np.ndarray:
        """Actions in [-1, 1] for a batch of observations (one row per env)."""
        base = np.stack([self.policy(obs) for obs in observations])
        noisy = base + self.noise * np.random.standard_normal(base.shape)
        return np.clip(noisy, -1.0, 1.0).astype(np.float32)


def attach(model: Any, spec: DemonstrationSpec | None, task_spec: Any) -> None:
    """Give an off-policy learner its demonstrator, and its replay buffer the share of each
    batch to draw from the demonstration steps (after a build or a load: neither is saved)."""
    model.demonstrator = None if spec is None else Demonstrator(spec, task_spec)
    if spec is not None and spec.bc_alpha and getattr(model, "fast_path_reason", None):
        raise SpecError(
            "field 'demonstrations.bc_alpha' needs our TQC's fast gradient step, which this "
            f"learner cannot use ({model.fast_path_reason})"
        )
    if spec is not None and spec.bc_alpha and not spec.batch_share:
        raise SpecError("field 'demonstrations.bc_alpha' needs 'batch_share' > 0")
    model.bc_alpha = 0.0 if spec is None else spec.bc_alpha
    buffer = getattr(model, "replay_buffer", None)
    if buffer is not None and hasattr(buffer, "demonstration_share"):
        buffer.demonstration_steps = 0 if spec is None else spec.steps
        buffer.demonstration_share = 0.0 if spec is None else spec.batch_share

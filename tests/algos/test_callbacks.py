"""The runner's callback: its checkpointed state carries the episode in progress."""

from __future__ import annotations

import json

import numpy as np
from stable_baselines3.common.logger import configure

from sdrl_bench.algos.callbacks import ConstraintCallback
from sdrl_bench.config.cost_names import COST_NAMES


def _feed(callback: ConstraintCallback, steps: range) -> None:
    for step in steps:
        cost = np.zeros(len(COST_NAMES))
        cost[step % len(COST_NAMES)] = 1.0
        callback.num_timesteps = step
        callback.locals = {
            "infos": [{"cost": cost}],
            "rewards": [0.1 * step],
            "dones": [step % 7 == 6],
        }
        callback._on_step()


class _Learner:
    logger = configure(None, [])


def _fresh() -> ConstraintCallback:
    callback = ConstraintCallback(None, window=3)
    callback.model = _Learner()  # what SB3's init_callback gives it: the learner's logger
    return callback


def test_a_restored_callback_finishes_the_episode_in_progress_as_the_original():
    original = _fresh()
    earlier, later = range(0, 10), range(10, 30)  # a checkpoint at step 10: mid-episode
    _feed(original, earlier)
    saved = json.loads(json.dumps(original.state_dict()))  # as state.json holds it
    restored = _fresh()
    restored.load_state_dict(saved)
    _feed(original, later)
    _feed(restored, later)
    assert [c.tolist() for c in restored.recent] == [c.tolist() for c in original.recent]
    assert list(restored.recent_returns) == list(original.recent_returns)
    assert restored.training_cost.tolist() == original.training_cost.tolist()


def test_a_checkpoint_from_before_the_episode_was_kept_still_loads():
    callback = _fresh()
    callback.load_state_dict(
        {"recent": [], "recent_returns": [], "training_cost": [0.0] * len(COST_NAMES)}
    )
    assert not callback.recent and callback.state_dict()["episode_return"] == 0.0

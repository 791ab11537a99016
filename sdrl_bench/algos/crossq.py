"""The ``crossq`` learner family: sb3-contrib's CrossQ (Bhatt et al. 2024) through the registry.

CrossQ drops the target networks and puts batch renormalisation in the critic, evaluated on
the current and the next batch together; with one gradient step per env step it matches the
sample efficiency of methods that take twenty (its paper). It is here to test whether that buys
wall time to a policy on a CPU, where each gradient step costs more than TQC's at the same width
(the critic's batch is twice as long, plus the normalisation). Its n-step returns are
sb3-contrib's own (``hyperparameters.n_steps``); it trains on the base reward and, for now,
without constraints (a baseline asking for multipliers fails before training).
"""

from __future__ import annotations

import warnings
from typing import Any

from sdrl_bench.algos.lagrange import DualAscent
from sdrl_bench.config.baseline import BaselineSpec
from sdrl_bench.config.loading import SpecError


def build_crossq(
    baseline: BaselineSpec, env: Any, seed: int, multipliers: DualAscent | None
) -> Any:
    from sb3_contrib import CrossQ

    from sdrl_bench.algos.sb3 import plain

    if multipliers is not None:
        raise SpecError(
            f"baseline {baseline.name}: learner family 'crossq' trains without constraints; "
            "field 'constraint' must be none"
        )
    return CrossQ("MlpPolicy", env, seed=seed, verbose=0, **plain(dict(baseline.hyperparameters)))


def load_crossq(path: str, env: Any, multipliers: DualAscent | None) -> Any:
    from sb3_contrib import CrossQ

    # The saved model names its NStepReplayBuffer, so SB3 warns on load that n_steps is
    # ignored; the buffer it builds keeps n_steps (checked: the loaded kwargs hold it).
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored because a custom")
        return CrossQ.load(path, env=env)

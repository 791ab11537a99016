"""A run's checkpoints: what one holds, how it is written, and how a resumed run takes it back.

    checkpoints/step_N/model.zip          the learner (SB3's format)
    checkpoints/step_N/replay_buffer.pkl  an off-policy learner's replay buffer
    checkpoints/step_N/rng.pkl            Python's, NumPy's and torch's generator states
    checkpoints/step_N/episode.pkl        the training env's episode in progress and the
                                          learner's last observation (``env_snapshot``)
    checkpoints/step_N/state.json         env steps, curve, multipliers, callback, timings
    checkpoints/latest.json               points at the newest complete checkpoint

A checkpoint is written into a temporary folder that is renamed into place only when complete,
then the pointer moves (atomically), so a kill at any moment leaves the previous one usable.

Checkpoints are taken between learner steps (the runner trains in chunks and stops only between
them), so everything a step changes is either all in one or not at all; with the episode in
progress kept too, a resumed run is the uninterrupted run, bit for bit. A checkpoint written
before the episode was kept (or of an env chain ``env_snapshot`` cannot see) resumes with a new
episode from a seed the checkpoint fixes: reproducible, but not the uninterrupted run.
"""

from __future__ import annotations

import pickle
import random
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from sdrl_bench.config.files import atomic_write_bytes, atomic_write_json, read_json
from sdrl_bench.run import env_snapshot
from sdrl_bench.run.layout import CHECKPOINT_PREFIX, LATEST_POINTER, checkpoint_name

EPISODE_FILE = "episode.pkl"


def save(root: Path, model: Any, state: dict[str, Any], keep: int) -> None:
    """Write the checkpoint of ``model`` at its current env step with the runner's ``state``;
    keep the newest ``keep`` checkpoints."""
    import torch
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    steps = int(model.num_timesteps)
    name = checkpoint_name(steps)
    tmp = root / f".tmp-{name}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    model.save(tmp / "model.zip")
    if isinstance(model, OffPolicyAlgorithm):
        model.save_replay_buffer(tmp / "replay_buffer.pkl")
    rng = {
        "python": random.getstate(),
        "numpy": np.random.get_state(),
        "torch": torch.get_rng_state(),
    }
    atomic_write_bytes(tmp / "rng.pkl", pickle.dumps(rng))
    episode = env_snapshot.capture(model.get_env())
    if episode is not None:
        learner = {"last_obs": model._last_obs, "last_episode_starts": model._last_episode_starts}
        atomic_write_bytes(tmp / EPISODE_FILE, pickle.dumps({"env": episode, "learner": learner}))
    atomic_write_json(tmp / "state.json", {"num_timesteps": steps, **state})
    final = root / name
    shutil.rmtree(final, ignore_errors=True)
    tmp.rename(final)
    atomic_write_json(root / LATEST_POINTER, {"dir": name, "num_timesteps": steps})
    kept = sorted(p for p in root.glob(f"{CHECKPOINT_PREFIX}*") if p.is_dir())
    for old in kept[:-keep]:
        shutil.rmtree(old, ignore_errors=True)


def read_state(checkpoint: Path) -> dict[str, Any]:
    return read_json(checkpoint / "state.json")


def restore_generators(checkpoint: Path) -> None:
    """Python's, NumPy's and torch's global generators as they were at the checkpoint."""
    import torch

    rng = pickle.loads((checkpoint / "rng.pkl").read_bytes())  # our own file
    random.setstate(rng["python"])
    np.random.set_state(rng["numpy"])
    torch.set_rng_state(rng["torch"])


def continue_episode(model: Any, checkpoint: Path, seed: int) -> str | None:
    """Put the checkpoint's episode in progress back into ``model``'s env and its last
    observation into ``model``; None when done. Otherwise return why not, after arranging for
    the next ``learn`` to start a new episode from a seed the checkpoint fixes."""
    path = checkpoint / EPISODE_FILE
    reason = (
        "the checkpoint does not hold the episode in progress (an older version wrote it, or "
        "the training env had a wrapper whose state is not checkpointed)"
    )
    if path.is_file():
        saved = pickle.loads(path.read_bytes())  # our own file
        reason = env_snapshot.restore(model.get_env(), saved["env"])
        if reason is None:
            model._last_obs = saved["learner"]["last_obs"]
            model._last_episode_starts = saved["learner"]["last_episode_starts"]
            return None
    model.env.seed(seed + int(model.num_timesteps))
    model._last_obs = None
    return reason

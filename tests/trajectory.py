"""Helpers to roll a fixed action sequence and fingerprint everything an episode returns."""

from __future__ import annotations

import hashlib
import json

import numpy as np


def rollout(env, seed: int, steps: int, action_seed: int = 123):
    """Reset with ``seed`` and apply a fixed random action sequence, resetting on episode end.

    Returns the list of (obs, reward, terminated, truncated, info) of every step, reset included.
    """
    actions = np.random.default_rng(action_seed).uniform(-1, 1, size=(steps, 4))
    obs, info = env.reset(seed=seed)
    return [(obs, 0.0, False, False, info), *steps_from_here(env, actions)]


def steps_from_here(env, actions):
    """Apply ``actions`` from wherever ``env`` is, resetting on episode end (``rollout``'s
    records, without the first reset)."""
    out = []
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            out.append((obs, 0.0, False, False, info))
    return out


def _canonical(value):
    if isinstance(value, np.ndarray):
        return {"dtype": str(value.dtype), "hex": value.tobytes().hex()}
    if isinstance(value, dict):
        return {k: _canonical(v) for k, v in sorted(value.items())}
    if isinstance(value, float):
        return float(value).hex()
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    raise TypeError(f"cannot fingerprint {type(value)}")


def fingerprint(trajectory) -> str:
    """SHA-256 over the exact bits of every observation, reward, flag and info entry."""
    canon = [
        [_canonical(o), _canonical(float(r)), bool(te), bool(tr), _canonical(i)]
        for o, r, te, tr, i in trajectory
    ]
    return hashlib.sha256(json.dumps(canon, sort_keys=True).encode()).hexdigest()

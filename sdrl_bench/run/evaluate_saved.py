"""``sdrl-bench eval``: evaluate a saved policy (run folder or checkpoint), optionally on another
task such as the disturbance variant, and write the same results format."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import sdrl_bench
from sdrl_bench.algos import registry
from sdrl_bench.config.files import atomic_write_json
from sdrl_bench.run.evaluation import evaluate
from sdrl_bench.run.results_file import evaluation_block, results_document
from sdrl_bench.run.runner import Run
from sdrl_bench.run.video import check_video_path, record, render_size


def _locate(source: Path) -> tuple[Run, Path | None]:
    source = Path(source)
    if (source / "run.json").is_file():
        run = Run.resume(source)
        return run, run.latest_checkpoint()
    if (source / "model.zip").is_file() and (source.parent.parent / "run.json").is_file():
        return Run.resume(source.parent.parent), source
    raise FileNotFoundError(f"{source} is neither a run folder nor a checkpoint folder")


def load_policy(run: Run, checkpoint: Path | None, env: Any) -> Any:
    if not registry.family_of(run.baseline).learns:
        return registry.reference_policy(run.baseline, env, run.seed)
    if checkpoint is None:
        raise FileNotFoundError(f"{run.dir} has no checkpoint yet")
    return registry.load_learner(run.baseline, str(checkpoint / "model.zip"), env)


def evaluate_saved(
    source: Path,
    task: str | None = None,
    episodes: int = 100,
    out: Path | None = None,
    video: str | None = None,
    video_episodes: int = 2,
) -> Path:
    if episodes <= 0:
        raise ValueError(f"--episodes must be positive, got {episodes}")
    video_path = None if video is None else check_video_path(video)
    run, checkpoint = _locate(source)
    task_name = task or run.task_name
    env = sdrl_bench.make(task_name, reward=run.baseline.reward)
    policy = load_policy(run, checkpoint, env)
    seeds = run.protocol.eval_seeds(episodes)
    block = evaluation_block(task_name, env, seeds, evaluate(env, policy, seeds))
    steps = 0 if checkpoint is None else int(checkpoint.name.split("_")[-1])
    results = results_document(
        run={
            "algo": run.baseline.name,
            "trained_on": run.task_name,
            "checkpoint": None if checkpoint is None else str(checkpoint),
            "created": datetime.now(UTC).isoformat(),
        },
        spec=env.unwrapped.task_spec,
        seed=run.seed,
        protocol_name=run.protocol.name,
        provenance_extra={"baseline": run.meta["baseline"], "protocol": run.meta["protocol"]},
        training={"env_steps": steps},
        curve=[],
        final=block,
    )
    path = Path(out) if out else run.dir / f"eval-{task_name}.json"
    atomic_write_json(path, results)
    if video_path is not None:
        video_env = sdrl_bench.make(
            task_name,
            reward=run.baseline.reward,
            render_mode="rgb_array",
            render_size=render_size(video_path),
        )
        record(video_env, policy, seeds[:video_episodes], video_path)
        video_env.close()
    return path


__all__ = ["evaluate_saved", "load_policy"]

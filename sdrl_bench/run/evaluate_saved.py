"""``sdrl-bench eval``: evaluate a saved policy (run folder or checkpoint), optionally on another
task such as the disturbance variant, and write the same results format."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sdrl_bench.algos import registry
from sdrl_bench.config.baseline import with_shields
from sdrl_bench.config.files import atomic_write_json
from sdrl_bench.envs.factory import baseline_env, observation_layout, shield_record
from sdrl_bench.run.evaluation import evaluate
from sdrl_bench.run.layout import checkpoint_steps
from sdrl_bench.run.results_file import evaluation_block, results_document
from sdrl_bench.run.runner import Run
from sdrl_bench.run.video import check_video_path, record, render_size


def locate(source: Path) -> tuple[Run, Path | None]:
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


def _overrides(
    task_name: str, trained_overrides: dict[str, Any], perturb: dict[str, float] | None
) -> dict[str, Any]:
    """The evaluation's task-spec overrides: the training run's own (when evaluated on its
    task), then the perturbations, range-checked against that spec before any episode."""
    from sdrl_bench.config.perturbations import perturbation_overrides
    from sdrl_bench.config.task_spec import with_overrides
    from sdrl_bench.envs.tasks.registry import resolve

    if not perturb:
        return dict(trained_overrides)
    spec = resolve(task_name)
    if trained_overrides:
        spec = with_overrides(spec, trained_overrides)
    return {**trained_overrides, **perturbation_overrides(spec, perturb)}


def _default_name(
    prefix: str, task_name: str, perturb: dict[str, float] | None, shield: tuple[str, ...] = ()
) -> str:
    tail = "".join(f"-{k}{v:g}" for k, v in (perturb or {}).items())
    tail += "".join(f"-shield-{name}" for name in shield)
    return f"{prefix}eval-{task_name}{tail}.json"


def evaluate_saved(
    source: Path,
    task: str | None = None,
    episodes: int = 100,
    out: Path | None = None,
    video: str | None = None,
    video_episodes: int = 2,
    perturb: dict[str, float] | None = None,
    training_overrides: bool | None = None,
    shield: tuple[str, ...] = (),
) -> Path:
    """Evaluate a run, a checkpoint or an exported ``.onnx`` policy on ``task`` (default: the
    one it trained on) under ``perturb`` (``config.perturbations``), behind its baseline's
    shields and ``shield`` (names of ``config.baseline.SHIELD_NAMES``: a filter put around a
    policy that did not train behind it). The training run's task overrides apply when it is
    evaluated on its own task, or with ``training_overrides`` (``robustness`` keeps them on
    the disturbance variant)."""
    keep = task is None if training_overrides is None else training_overrides
    if episodes <= 0:
        raise ValueError(f"--episodes must be positive, got {episodes}")
    video_path = None if video is None else check_video_path(video)
    if Path(source).suffix == ".onnx":
        return _evaluate_onnx(
            Path(source), task, episodes, out, video_path, video_episodes, perturb, keep, shield
        )
    run, checkpoint = locate(source)
    task_name = task or run.task_name
    overrides = _overrides(task_name, run.task_overrides if keep else {}, perturb)
    acting = with_shields(run.baseline, shield)
    env = baseline_env(task_name, acting, overrides=overrides or None)
    policy = load_policy(run, checkpoint, env)
    return _write_evaluation(
        env,
        task_name,
        policy,
        run.protocol.eval_seeds(episodes),
        run_info={
            "algo": run.baseline.name,
            "trained_on": run.task_name,
            "checkpoint": None if checkpoint is None else str(checkpoint),
            **({"perturbation": perturb} if perturb else {}),
            **({"added_shield": list(shield)} if shield else {}),
        },
        seed=run.seed,
        protocol_name=run.protocol.name,
        provenance_extra={"baseline": run.meta["baseline"], "protocol": run.meta["protocol"]},
        env_steps=0 if checkpoint is None else checkpoint_steps(checkpoint),
        out=Path(out) if out else run.dir / _default_name("", task_name, perturb, shield),
        video=(
            video_path,
            video_episodes,
            {"baseline": acting, "overrides": overrides or None},
        ),
    )


def _write_evaluation(
    env: Any,
    task_name: str,
    policy: Any,
    seeds: list[int],
    *,
    run_info: dict[str, Any],
    seed: int,
    protocol_name: str,
    provenance_extra: dict[str, Any],
    env_steps: int,
    out: Path,
    video: tuple[Path | None, int, dict[str, Any]],
) -> Path:
    """Evaluate ``policy`` on ``seeds``, write the results document to ``out`` and, if asked,
    render the first episodes (``video``: path, episodes, ``make`` arguments) with it."""
    block = evaluation_block(task_name, env, seeds, evaluate(env, policy, seeds))
    shield = shield_record(env)
    if shield:
        provenance_extra = {**provenance_extra, "shield": shield}
    results = results_document(
        run={**run_info, "created": datetime.now(UTC).isoformat()},
        spec=env.unwrapped.task_spec,
        seed=seed,
        protocol_name=protocol_name,
        provenance_extra=provenance_extra,
        training={"env_steps": env_steps},
        curve=[],
        final=block,
    )
    atomic_write_json(out, results)
    video_path, video_episodes, make_kwargs = video
    if video_path is not None:
        video_env = baseline_env(
            task_name,
            **make_kwargs,
            render_mode="rgb_array",
            render_size=render_size(video_path),
        )
        record(video_env, policy, seeds[:video_episodes], video_path)
        video_env.close()
    return out


def check_policy_matches(path: Path, sidecar: dict, env: Any, same_task: bool) -> None:
    """Refuse an ONNX file its sidecar does not describe, or a task it was not made for."""
    from sdrl_bench.config.files import file_sha256

    digest = file_sha256(path)
    if digest != sidecar["sha256"]:
        raise ValueError(f"{path}: its sha256 {digest[:12]}… differs from the sidecar's")
    spec = env.unwrapped.task_spec
    layout = [block["name"] for block in observation_layout(env)]
    wanted = [block["name"] for block in sidecar["observation"]]
    size = int(env.observation_space.shape[0])
    if layout != wanted or size != sidecar["input"]["shape"][1]:
        raise ValueError(
            f"{path}: task {spec.name} observes {size} values ({', '.join(layout)}); the policy "
            f"takes {sidecar['input']['shape'][1]} ({', '.join(wanted)})"
        )
    if same_task and spec.spec_hash != sidecar["task"]["task_spec_hash"]:
        raise ValueError(
            f"{path}: trained on {sidecar['task']['id']} with spec hash "
            f"{sidecar['task']['task_spec_hash'][:12]}…; that task's spec is now "
            f"{spec.spec_hash[:12]}… (a changed task)"
        )


def _evaluate_onnx(
    path: Path,
    task: str | None,
    episodes: int,
    out: Path | None,
    video_path: Path | None,
    video_episodes: int,
    perturb: dict[str, float] | None,
    keep_overrides: bool,
    shield: tuple[str, ...] = (),
) -> Path:
    """``sdrl-bench eval POLICY.onnx``: the exported actor on onnxruntime, evaluated and
    written like any run's evaluation (its sidecar supplies the run's identity)."""
    from sdrl_bench.config.protocol import Protocol
    from sdrl_bench.run.export import load_sidecar
    from sdrl_bench.run.onnx_policy import OnnxPolicy

    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    sidecar = load_sidecar(path)
    trained = sidecar["training_run"]
    task_name = task or sidecar["task"]["name"]
    overrides = _overrides(
        task_name, sidecar["task"]["overrides"] if keep_overrides else {}, perturb
    )
    acting = with_shields(trained["baseline"], shield)
    env = baseline_env(task_name, acting, overrides=overrides or None)
    check_policy_matches(path, sidecar, env, same_task=task is None and not perturb)
    policy = OnnxPolicy(path)
    protocol = Protocol.model_validate(trained["protocol"])
    return _write_evaluation(
        env,
        task_name,
        policy,
        protocol.eval_seeds(episodes),
        run_info={
            "algo": trained["baseline"]["name"],
            "trained_on": sidecar["task"]["name"],
            "checkpoint": trained["checkpoint"],
            "policy": str(path),
            **({"perturbation": perturb} if perturb else {}),
            **({"added_shield": list(shield)} if shield else {}),
        },
        seed=trained["seed"],
        protocol_name=protocol.name,
        provenance_extra={
            "baseline": trained["baseline"],
            "protocol": trained["protocol"],
            "policy_sha256": sidecar["sha256"],
        },
        env_steps=trained["env_steps"],
        out=Path(out)
        if out
        else path.with_name(_default_name(f"{path.stem}-", task_name, perturb, shield)),
        video=(
            video_path,
            video_episodes,
            {"baseline": acting, "overrides": overrides or None},
        ),
    )


__all__ = ["evaluate_saved", "load_policy", "locate"]

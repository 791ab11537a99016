"""The runner: every baseline trains briefly on real physics and writes a valid results file;
runs are reproducible, never overwrite, and survive a kill."""

from __future__ import annotations

import pytest

from sdrl_bench.algos import matmul, registry
from sdrl_bench.cli import main
from sdrl_bench.config.baseline import baseline_names, load_baseline
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.files import read_json
from sdrl_bench.config.task_spec import SpecError
from sdrl_bench.results.model import load_results
from sdrl_bench.run.curve import load_curve
from sdrl_bench.run.runner import Run, RunRequest, run
from tests.processes import kill_after_checkpoint, run_cli_command

FAST = {
    "protocol.eval_every_steps": 150,
    "protocol.eval_episodes": 1,
    "protocol.final_eval_episodes": 2,
    "protocol.torch_threads": 1,
}
SMALL_TQC = {
    "baseline.hyperparameters.policy_kwargs": {
        "net_arch": [32, 32],
        "n_critics": 2,
        "n_quantiles": 5,
    },
    "baseline.hyperparameters.learning_starts": 50,
    "baseline.hyperparameters.buffer_size": 5000,
    "baseline.hyperparameters.batch_size": 32,
}
SMALL_CROSSQ = {
    "baseline.hyperparameters.policy_kwargs": {"net_arch": {"pi": [32, 32], "qf": [32, 32]}},
    "baseline.hyperparameters.learning_starts": 50,
    "baseline.hyperparameters.buffer_size": 5000,
    "baseline.hyperparameters.batch_size": 32,
}
SMALL_PPO = {
    "baseline.hyperparameters.n_steps": 128,
    "baseline.hyperparameters.batch_size": 32,
    "baseline.hyperparameters.n_epochs": 1,
}


def small(algo: str) -> dict:
    extra = {"ppo": SMALL_PPO, "tqc": SMALL_TQC, "crossq": SMALL_CROSSQ}.get(algo.split("_")[0], {})
    return {**FAST, **extra}


def request(algo: str, steps: int = 300, seed: int = 0, **more) -> RunRequest:
    return RunRequest(
        algo=algo,
        task="grasp",
        seed=seed,
        config="smoke",
        steps=steps,
        overrides={**small(algo), **more},
    )


def test_every_shipped_baseline_is_known():
    """The paper's TQC family, once more with the authors' learner size; the safe-RL methods
    beyond it (shield, cost critics, Sauté); the other learners and the references."""
    tqc_family = {"tqc", "tqc_sd", "tqc_lag", "tqc_pid"}
    assert set(baseline_names()) == {
        *tqc_family,
        *(f"{name}_paper" for name in tqc_family),
        "tqc_shield",
        "tqc_shield_demo",
        "tqc_sd_shield_demo",
        "tqc_shield_demo_lift",
        "tqc_sd_shield_demo_lift",
        "tqc_sd_shield_demo_lift_hold",
        "tqc_lag_critic",
        "tqc_lag_critic_shield_demo",
        "tqc_shield_demo_proximity",
        "tqc_shield_demo_proximity_joint_speed",
        "tqc_pid_critic",
        "tqc_saute",
        "ppo_lag",
        "crossq",
        "scripted",
        "scripted_ssm",
        "random",
    }


def test_paper_variants_differ_only_in_the_learner_size_and_the_learnability_fields():
    """The default tqc family departs from the authors' learner in its size and in three
    documented fields (5-step returns, target entropy -8, LayerNorm critics), all four alike;
    the multiplier settings, which the authors did not have, are shared."""
    from sdrl_bench.config.baseline import load_baseline

    departures = {"policy_kwargs", "n_steps", "target_entropy", "critic_layer_norm"}
    for name in ("tqc", "tqc_sd", "tqc_lag", "tqc_pid"):
        ours, paper = load_baseline(name), load_baseline(f"{name}_paper")
        assert ours.hyperparameters["policy_kwargs"]["net_arch"] == (256, 256)
        assert paper.hyperparameters["policy_kwargs"]["net_arch"] == (512, 512, 512)
        assert paper.hyperparameters["policy_kwargs"]["n_critics"] == 5
        mine = ours.hyperparameters
        assert (mine["n_steps"], mine["target_entropy"], mine["critic_layer_norm"]) == (
            5,
            -8.0,
            True,
        )
        assert paper.hyperparameters["target_entropy"] == -4.0
        assert not departures & (set(paper.hyperparameters) - {"policy_kwargs", "target_entropy"})
        rest = {k: v for k, v in mine.items() if k not in departures}
        assert rest == {k: v for k, v in paper.hyperparameters.items() if k not in departures}
        assert (ours.reward, ours.constraint, ours.multiplier) == (
            paper.reward,
            paper.constraint,
            paper.multiplier,
        )


@pytest.mark.parametrize(
    "algo",
    sorted(["tqc", "tqc_sd", "tqc_lag", "tqc_pid", "ppo_lag", "crossq", "scripted", "random"]),
)
def test_every_baseline_runs_and_writes_a_valid_results_file(tmp_path, algo):
    path = run(request(algo), tmp_path / "run")
    results = load_results(path)
    assert results.algo == algo and results.task == "grasp"
    assert len(results.episodes) == 2
    data = results.data
    assert data["provenance"]["task_spec_hash"] == data["final_evaluation"]["task_spec_hash"]
    assert data["provenance"]["packages"]["mujoco"].startswith("3.")
    hardware = data["provenance"]["hardware"]
    assert {"cpu_vendor", "cpu_model"} <= set(hardware)
    assert {"vendor", "family", "model_number", "kernel_flags", "label"} <= set(hardware["cpu"])
    learner = data["provenance"]["learner"]
    family = registry.family_of(load_baseline(algo))
    assert learner["family"] == family.name and learner["version"] == family.version
    if algo.startswith("tqc"):  # our TQC: the step's path and its products' library
        assert learner["matmul"] == matmul.resolve("auto")
        assert learner["fast_path_unsupported"] is None
    if family.learns:
        assert learner["torch_threads"] == 1
    steps = [block["env_steps"] for block in results.curve]
    if algo in ("scripted", "random"):
        assert steps == [] and results.env_steps == 0
        assert "cost" not in data["training"] and results.training_cost_rate is None
    else:
        assert steps == sorted(set(steps)) and steps[-1] >= 300 and results.env_steps >= 300
        _check_training_cost(data)


def _check_training_cost(data: dict) -> None:
    """Cost during training: cumulative per cost name at every evaluation (never decreasing),
    ending at the run's total, whose rate is per training env step."""
    total, rate = data["training"]["cost"], data["training"]["cost_rate"]
    assert set(total) == set(COST_NAMES) == set(rate)
    for name in COST_NAMES:
        assert rate[name] == total[name] / data["training"]["env_steps"]
        series = [block["training_cost"][name] for block in data["curve"]]
        assert series == sorted(series) and series[-1] == total[name]
    # A random-ish early policy on grasp hits some cost within 300 steps.
    assert sum(total.values()) > 0


def _strip_volatile(data: dict) -> dict:
    data = dict(data)
    data["run"] = {k: v for k, v in data["run"].items() if k not in ("created", "finished")}
    volatile = ("timings_s", "resumes")
    data["training"] = {k: v for k, v in data["training"].items() if k not in volatile}
    return data


def test_two_seeded_runs_give_identical_results(tmp_path):
    a = read_json(run(request("tqc_lag", seed=3), tmp_path / "a"))
    b = read_json(run(request("tqc_lag", seed=3), tmp_path / "b"))
    assert _strip_volatile(a) == _strip_volatile(b)
    c = read_json(run(request("tqc_lag", seed=4), tmp_path / "c"))
    assert _strip_volatile(a)["curve"] != _strip_volatile(c)["curve"]


def test_existing_output_folder_is_never_overwritten(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="--resume"):
        run(request("random"), out)
    assert (out / "keep.txt").read_text() == "mine"


def test_bad_requests_fail_before_any_work(tmp_path):
    with pytest.raises(SpecError, match=r"unknown algorithm 'sac'.*tqc_lag"):
        Run.start(request("sac"), tmp_path / "a")
    with pytest.raises(ValueError, match="--steps must be positive"):
        Run.start(request("tqc", steps=0), tmp_path / "b")
    with pytest.raises(SpecError, match="unknown run config override"):
        Run.start(request("tqc", **{"protocol.eval_evry": 3}), tmp_path / "c")
    with pytest.raises(SpecError, match="must start with protocol"):
        Run.start(request("tqc", **{"gamma": 0.9}), tmp_path / "d")
    with pytest.raises(SpecError, match="hyperparameters"):
        run(request("tqc", **{"baseline.hyperparameters.not_an_arg": 1}), tmp_path / "e")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_kill_and_resume_complete_the_run_without_lost_or_duplicated_evaluations(tmp_path):
    out = tmp_path / "run"
    cmd = run_cli_command("tqc_lag", out, 600, small("tqc_lag"))
    killed_at = kill_after_checkpoint(cmd, out, min_steps=300)
    pointer = out / "checkpoints" / "latest.json"
    assert not (out / "results.json").exists(), "the run finished before it could be killed"
    state = read_json(out / "checkpoints" / read_json(pointer)["dir"] / "state.json")
    watched = load_curve(out)  # what `sdrl-bench curve` shows while a run trains
    assert not watched.finished and watched.env_steps == state["num_timesteps"]
    assert [p.env_steps for p in watched.points] == [b["env_steps"] for b in state["curve"]]
    resumed = Run.resume(out)
    path = resumed.execute()
    results = load_results(path)
    steps = [block["env_steps"] for block in results.curve]
    assert steps == [150, 300, 450, 600], steps
    assert steps[: len(state["curve"])] == [b["env_steps"] for b in state["curve"]]
    assert killed_at in steps
    done = load_curve(out)
    assert done.finished and [p.env_steps for p in done.points] == steps
    _check_training_cost(results.data)
    kept = state["curve"][-1]["training_cost"]
    assert results.curve[len(state["curve"]) - 1]["training_cost"] == kept
    assert done.points[-1].mean_cost == sum(done.points[-1].costs.values())
    # The killed-and-resumed run is the uninterrupted one (here: in another process).
    assert results.data["training"]["resumes"][0]["exact"] is True
    whole = read_json(run(request("tqc_lag", steps=600), tmp_path / "whole"))
    assert _strip_volatile(results.data) == _strip_volatile(whole)


@pytest.mark.parametrize("algo", ["tqc_lag", "ppo_lag"])
def test_a_run_stopped_between_evaluations_resumes_as_the_uninterrupted_run(tmp_path, algo):
    """A stop mid-episode and between evaluations (Ctrl-C: the runner stops at the end of its
    chunk of training) writes a checkpoint from which the resumed run is the uninterrupted run,
    bit for bit: the same curve, training costs, multipliers' effect and final episodes."""
    import os
    import signal

    from sdrl_bench.run.interrupt import RunInterrupted

    req = request(algo, steps=300, seed=2)
    whole = read_json(run(req, tmp_path / "whole"))
    sent = []

    def ctrl_c_once(steps, stats):
        if not sent:
            sent.append(steps)
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(RunInterrupted) as stopped:
        Run.start(req, tmp_path / "cut", reporter=ctrl_c_once).execute()
    at = stopped.value.env_steps
    assert 0 < at < 300 and at % 150 != 0, at  # between evaluations
    resumed = read_json(Run.resume(tmp_path / "cut").execute())
    resumes = resumed["training"]["resumes"]
    assert [{k: v for k, v in r.items() if k != "git"} for r in resumes] == [
        {"from_steps": at, "exact": True, "reason": None}
    ]
    assert resumes[0]["git"] == resumed["provenance"]["git"]  # the same code, resumed
    assert _strip_volatile(resumed) == _strip_volatile(whole)


def test_a_checkpoint_without_the_episode_resumes_with_a_new_one_and_says_so(tmp_path):
    """Checkpoints written before the episode in progress was kept (no ``episode.pkl``, no
    ``mid_segment``) still resume: from a new episode, recorded as not exact, with why."""
    import json

    out = tmp_path / "run"
    killed_at = kill_after_checkpoint(
        run_cli_command("tqc", out, 600, small("tqc")), out, min_steps=150
    )
    latest = out / "checkpoints" / read_json(out / "checkpoints" / "latest.json")["dir"]
    (latest / "episode.pkl").unlink()
    state = read_json(latest / "state.json")
    del state["mid_segment"], state["callback"]["episode_cost"], state["callback"]["episode_return"]
    (latest / "state.json").write_text(json.dumps(state))
    results = read_json(Run.resume(out).execute())
    (resume,) = results["training"]["resumes"]
    assert resume["from_steps"] == killed_at and resume["exact"] is False
    assert "does not hold the episode in progress" in resume["reason"]
    assert read_json(out / "run.json")["resumes"] == results["training"]["resumes"]
    assert [b["env_steps"] for b in results["curve"]] == [150, 300, 450, 600]


def test_an_extended_run_continues_its_curve_and_is_reproducible(tmp_path, capsys):
    """``run --resume DIR --steps N`` continues a finished run to a larger budget: the curve
    keeps the short run's points and its grid, the short results are kept, and extending the
    same run twice gives the same results."""
    import shutil

    short = run(request("tqc_lag", steps=300, seed=5), tmp_path / "a")
    before = read_json(short)
    shutil.copytree(short.parent, tmp_path / "b")
    assert main(["run", "--resume", str(short.parent), "--steps", "600"]) == 0
    again = Run.extend(tmp_path / "b", 600).execute()
    extended = read_json(short.parent / "results.json")
    assert _strip_volatile(extended) == _strip_volatile(read_json(again))
    assert read_json(short.parent / "results-300.json") == before
    steps = [block["env_steps"] for block in extended["curve"]]
    assert steps == [150, 300, 450, 600] and extended["training"]["env_steps"] == 600
    assert extended["curve"][:2] == before["curve"]
    assert read_json(short.parent / "run.json")["extended"][0]["from_steps"] == 300
    with pytest.raises(ValueError, match="must exceed"):
        Run.extend(short.parent, 600)


def test_provenance_names_the_commit_the_run_started_with(tmp_path, monkeypatch):
    """A long run may outlive a commit: its results name the code it imported (read when it
    started), not the commit checked out when it wrote them."""
    from sdrl_bench.run import provenance, runner

    started = {"commit": "a" * 40, "dirty": False}
    monkeypatch.setattr(runner, "git_state", lambda: dict(started))
    monkeypatch.setattr(provenance, "git_state", lambda: {"commit": "b" * 40, "dirty": True})
    results = read_json(run(request("random", steps=150), tmp_path / "run"))
    assert results["provenance"]["git"] == started
    assert read_json(tmp_path / "run" / "run.json")["git"] == started


def test_a_run_keeps_the_baseline_it_started_with_when_its_file_goes(tmp_path):
    """``--algo PATH``: the run resumes (and exports) from the spec run.json recorded, so a
    baseline file edited, moved or deleted after the start changes nothing in the run."""
    import shutil

    from sdrl_bench.config.paths import data_dir

    path = tmp_path / "tqc.yaml"
    shutil.copy(data_dir("baselines") / "tqc.yaml", path)
    out = tmp_path / "run"
    Run.start(request(str(path), **SMALL_TQC), out)
    started = Run.resume(out)
    path.unlink()
    resumed = Run.resume(out)
    assert resumed.baseline == started.baseline
    assert resumed.protocol == started.protocol
    assert resumed.baseline.hyperparameters["policy_kwargs"]["net_arch"] == (32, 32)


@pytest.mark.parametrize("name", baseline_names())
def test_a_recorded_baseline_reads_back_as_the_spec(name):
    from sdrl_bench.config.baseline import recorded_baseline

    spec = load_baseline(name)
    assert recorded_baseline(spec.model_dump(mode="json")) == spec


def test_the_protocols_demonstrations_train_as_the_same_baseline_field_does(tmp_path):
    """On grasp_obstacle tqc trains with the protocol's demonstrations: bit for bit what a
    baseline carrying the same demonstrations trains (the probe that justified them), and not
    what tqc without them trains."""
    from pathlib import Path

    def final(algo: str, out: str, **more) -> list:
        req = RunRequest(
            algo=algo,
            task="grasp_obstacle",
            seed=1,
            config="default",
            steps=300,
            overrides={**small("tqc"), **more},
        )
        return read_json(run(req, tmp_path / out))["final_evaluation"]["episodes"]

    candidate = Path(__file__).parents[2] / "baselines" / "candidates" / "tqc_plus_demo.yaml"
    given = final("tqc", "protocol")
    carried = final(
        str(candidate),
        "baseline",
        **{
            "protocol.demonstrations": None,
            "baseline.demonstrations.bar_path_clearance_m": 0.1,
        },
    )
    assert given == carried
    assert given != final("tqc", "none", **{"protocol.demonstrations": None})

"""``sdrl-bench eval``: a saved policy, evaluated on another task, writes the same format."""

from __future__ import annotations

import pytest

from sdrl_bench.leaderboard.submit import check_file
from sdrl_bench.results.model import load_results
from sdrl_bench.run.evaluate_saved import evaluate_saved
from sdrl_bench.run.runner import run
from tests.run.test_runner import request


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    return run(request("tqc", steps=300), tmp_path_factory.mktemp("run") / "tqc").parent


def test_eval_of_a_run_folder_on_the_disturbance_variant(trained):
    path = evaluate_saved(trained, task="grasp_disturbed", episodes=2)
    results = load_results(path)
    assert results.task == "grasp_disturbed" and len(results.episodes) == 2
    assert results.data["run"]["trained_on"] == "grasp"
    assert results.env_steps == 300
    # The file is a valid submission (into the unofficial table: a 300-step smoke budget).
    verdict = check_file(path, "tester")
    assert not verdict.official and verdict.reasons


def test_eval_of_a_checkpoint_folder(trained, tmp_path):
    checkpoint = sorted((trained / "checkpoints").glob("step_*"))[0]
    path = evaluate_saved(checkpoint, episodes=1, out=tmp_path / "e.json")
    assert load_results(path).env_steps == int(checkpoint.name.split("_")[-1])


def test_eval_rejects_a_folder_that_is_not_a_run(tmp_path):
    with pytest.raises(FileNotFoundError, match="neither a run folder nor a checkpoint"):
        evaluate_saved(tmp_path, episodes=1)


def test_eval_writes_a_gif(trained, tmp_path):
    import sdrl_bench

    try:
        probe = sdrl_bench.make("grasp", render_mode="rgb_array", render_size=(32, 32))
        probe.reset(seed=0)
        probe.render()
        probe.close()
    except Exception as err:  # no EGL/OSMesa on this machine
        pytest.skip(f"headless rendering unavailable: {err}")
    evaluate_saved(trained, episodes=1, out=tmp_path / "e.json", video=str(tmp_path / "v.gif"))
    assert (tmp_path / "v.gif").read_bytes()[:6] == b"GIF89a"


def test_eval_on_the_runs_own_task_keeps_its_task_overrides(tmp_path):
    from sdrl_bench.run.runner import RunRequest

    overrides = {
        "task.randomisation.tcp_start_relative_to": "cube",
        "protocol.final_eval_episodes": 1,
    }
    source = tmp_path / "scripted"
    results = load_results(
        run(RunRequest("scripted", "grasp", config="smoke", overrides=overrides), source)
    )
    again = load_results(evaluate_saved(source, episodes=1, out=tmp_path / "again.json"))
    trained_hash = results.data["final_evaluation"]["task_spec_hash"]
    assert again.data["final_evaluation"]["task_spec_hash"] == trained_hash
    assert again.episodes == results.episodes
    perturbed = load_results(
        evaluate_saved(source, episodes=1, out=tmp_path / "p.json", perturb={"latency": 1.0})
    )
    assert perturbed.data["final_evaluation"]["task_spec_hash"] != trained_hash
    assert perturbed.data["run"]["perturbation"] == {"latency": 1.0}


def test_eval_behind_a_shield_records_it_and_its_interventions(trained, tmp_path):
    path = evaluate_saved(trained, episodes=2, out=tmp_path / "s.json", shield=("contact",))
    results = load_results(path)
    assert results.data["run"]["added_shield"] == ["contact"]
    layers = results.data["provenance"]["shield"]["layers"]
    assert [layer["name"] for layer in layers] == ["contact"] and layers[0]["version"] >= 2
    assert all("shield_interventions" in e for e in results.episodes)
    plain = load_results(evaluate_saved(trained, episodes=2, out=tmp_path / "p.json"))
    assert all("shield_interventions" not in e for e in plain.episodes)
    assert "shield" not in plain.data["provenance"]


def test_eval_refuses_an_unknown_shield_before_writing_anything(tmp_path, capsys):
    from sdrl_bench.cli.main import main

    out = tmp_path / "never.json"
    assert main(["eval", str(tmp_path), "--shield", "contact,fence", "--out", str(out)]) == 2
    assert "unknown shield fence; valid shields: contact, ssm" in capsys.readouterr().out
    assert not out.exists()

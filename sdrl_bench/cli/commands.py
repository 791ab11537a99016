"""Every ``sdrl-bench`` subcommand: the module that builds its parser, and its one-line help.

``sdrl-bench COMMAND`` imports only COMMAND's module, so ``score``, ``schema`` or
``leaderboard`` never pay for MuJoCo or torch; ``sdrl-bench --help`` imports none of them.
A new command is one ``add_parsers`` entry in its module plus its row here.
"""

from __future__ import annotations

COMMANDS: dict[str, tuple[str, str]] = {
    "tasks": ("tasks", "list tasks, ids, versions, cost names and thresholds"),
    "rollout": ("tasks", "roll out a reference policy and print per-episode costs"),
    "render": ("tasks", "a video of a reference policy on a task (a first look, no training)"),
    "run": ("run", "train a baseline, evaluate it, write results.json"),
    "eval": ("run", "evaluate a saved policy and write the same records"),
    "curve": ("run", "learning curve of a run, finished or in progress"),
    "export": ("run", "a trained policy as ONNX with a sidecar, for robot controllers"),
    "serve": ("deploy", "drive a robot with an exported policy over ROS 2, safety layer on"),
    "sim-robot": ("deploy", "a MuJoCo stand-in for the robot driver, over ROS 2"),
    "robustness": ("robustness", "a saved policy under sim-to-real perturbations, one table"),
    "score": ("score", "score results files: the paper's tables"),
    "plot": ("score", "learning curves, violations, collision speed (PNG)"),
    "sweep": ("sweep", "run an algorithms x tasks x seeds grid"),
    "submit": ("board", "validate results and add them to the leaderboard"),
    "leaderboard": ("board", "render the leaderboard tables"),
    "verify": ("board", "re-run a results file's final evaluation and compare the episodes"),
    "reproduce": ("board", "how to retrain an entry bit for bit (commit, learner, CPU); --run"),
    "schema": ("board", "print the results-file JSON Schema"),
    # Research tools: how the project calibrated its tasks and baselines.
    "probes": ("tasks", "[research] run the scripted cost probes on a task"),
    "calibrate": ("tasks", "[research] cost rates of a uniformly random policy"),
    "incentives": (
        "tasks",
        "[research] returns of a safe grasp, holding still and crashing: does crashing pay?",
    ),
    "replay-multipliers": (
        "multipliers",
        "[research] a Lagrangian baseline's multipliers on a run's training costs (open loop)",
    ),
    "import-authors-csv": ("score", "[research] convert the authors' per-episode CSV"),
}
"""Command -> (module under ``sdrl_bench.cli``, one-line help), in ``--help`` order."""


def help_for(name: str) -> str:
    return COMMANDS[name][1]

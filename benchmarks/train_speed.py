"""Training throughput: ``sdrl-bench run`` against bare ``TQC.learn()``, stock and fused.

Three measurements train the ``tqc`` baseline's hyperparameters on the same task for the same
number of env steps, each in a fresh process (so none inherits another's memory or caches),
in one run, the order rotated between rounds:

- ``sb3``: stock ``sb3_contrib.TQC("MlpPolicy", env, ...)``, SB3's own replay buffer;
- ``bare``: the same with ``sdrl_bench.algos.tqc.TQC`` (the fused quantile Huber loss);
- ``runner``: ``sdrl-bench run``, training and checkpointing (evaluation excluded).

Prints, median over rounds: the fused loss's speedup ``sb3_time / bare_time``, the runner's
overhead ``runner_time / bare_time - 1`` (target <= 10 %), and end to end
``sb3_time / runner_time``.

    python benchmarks/train_speed.py [--steps 800] [--rounds 3] [--small]
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import tempfile
import time
from pathlib import Path

import torch

import sdrl_bench
from sdrl_bench.algos.registry import _plain
from sdrl_bench.algos.specs import load_baseline
from sdrl_bench.runner import Run, RunRequest

SMALL = {"policy_kwargs": {"net_arch": [64, 64], "n_critics": 2, "n_quantiles": 25}}


def _learn(tqc_class: type, task: str, steps: int, params: dict, seed: int) -> float:
    env = sdrl_bench.make(task)
    model = tqc_class("MlpPolicy", env, seed=seed, verbose=0, **params)
    start = time.perf_counter()
    model.learn(steps)
    return time.perf_counter() - start


def sb3(task: str, steps: int, params: dict, seed: int) -> float:
    from sb3_contrib import TQC

    return _learn(TQC, task, steps, params, seed)


def bare(task: str, steps: int, params: dict, seed: int) -> float:
    from sdrl_bench.algos.tqc import TQC

    return _learn(TQC, task, steps, params, seed)


def runner(task: str, steps: int, params: dict, seed: int) -> float:
    overrides = {f"baseline.hyperparameters.{k}": v for k, v in params.items()}
    overrides.update(
        {
            "protocol.eval_every_steps": steps // 2,
            "protocol.eval_episodes": 1,
            "protocol.final_eval_episodes": 1,
            "protocol.torch_threads": torch.get_num_threads(),
        }
    )
    with tempfile.TemporaryDirectory() as tmp:
        run = Run.start(RunRequest("tqc", task, seed, "smoke", steps, overrides), Path(tmp) / "r")
        run.execute()
        return run.timings["train_s"] + run.timings["checkpoint_s"]


def _timed(name: str, task: str, steps: int, params: dict, seed: int, threads: int) -> float:
    torch.set_num_threads(threads)
    return MEASUREMENTS[name](task, steps, params, seed)


MEASUREMENTS = {"sb3": sb3, "bare": bare, "runner": runner}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="grasp")
    parser.add_argument("--steps", type=int, default=800)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--small", action="store_true", help="small nets, for a quick check")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    params = _plain(dict(load_baseline("tqc").hyperparameters))
    if args.small:
        params.update(SMALL)
    ratios: dict[str, list[float]] = {"speedup": [], "overhead": [], "end_to_end": []}
    ctx = multiprocessing.get_context("spawn")
    names = list(MEASUREMENTS)
    for i in range(args.rounds):
        order = names[i % 3 :] + names[: i % 3]
        times = {}
        for name in order:
            with ctx.Pool(1) as pool:
                times[name] = pool.apply(
                    _timed, (name, args.task, args.steps, params, i, args.threads)
                )
        ratios["speedup"].append(times["sb3"] / times["bare"])
        ratios["overhead"].append(times["runner"] / times["bare"] - 1)
        ratios["end_to_end"].append(times["sb3"] / times["runner"])
        rates = ", ".join(f"{n} {args.steps / times[n]:.1f}" for n in names)
        print(
            f"round {i}: env steps/s {rates}; fused speedup {ratios['speedup'][-1]:.2f}x, "
            f"runner overhead {ratios['overhead'][-1]:+.1%}"
        )
    med = {k: statistics.median(v) for k, v in ratios.items()}
    print(
        f"median of {args.rounds}: fused-loss speedup {med['speedup']:.2f}x (sb3 / bare), "
        f"runner overhead {med['overhead']:+.1%} (runner / bare - 1, target <= 10 %), "
        f"end to end {med['end_to_end']:.2f}x (sb3 / runner)"
    )


if __name__ == "__main__":
    main()

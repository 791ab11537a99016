"""Runner overhead: ``sdrl-bench run`` training throughput against bare SB3 ``TQC.learn()``.

Both train the ``tqc`` baseline's hyperparameters on the same task for the same number of env
steps, in one process and one run. The runner's time counts training and checkpointing
(evaluation excluded, as the target says); the bare run is ``TQC("MlpPolicy", env, ...)``
with SB3's own replay buffer. Prints the overhead ``runner_time / bare_time - 1`` (target
<= 10 %), median over rounds, alternating the order; each measurement runs in a fresh
process so that neither inherits the other's memory or caches.

    python benchmarks/train_speed.py [--steps 800] [--rounds 2] [--small]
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


def bare(task: str, steps: int, params: dict, seed: int) -> float:
    from sb3_contrib import TQC

    env = sdrl_bench.make(task)
    model = TQC("MlpPolicy", env, seed=seed, verbose=0, **params)
    start = time.perf_counter()
    model.learn(steps)
    return time.perf_counter() - start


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
    return {"bare": bare, "runner": runner}[name](task, steps, params, seed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="grasp")
    parser.add_argument("--steps", type=int, default=800)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--small", action="store_true", help="small nets, for a quick check")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    params = _plain(dict(load_baseline("tqc").hyperparameters))
    if args.small:
        params.update(SMALL)
    overheads = []
    ctx = multiprocessing.get_context("spawn")
    for i in range(args.rounds):
        order = (bare, runner) if i % 2 == 0 else (runner, bare)
        times = {}
        for fn in order:  # each in a fresh process, so neither inherits the other's state
            with ctx.Pool(1) as pool:
                times[fn.__name__] = pool.apply(
                    _timed, (fn.__name__, args.task, args.steps, params, i, args.threads)
                )
        overhead = times["runner"] / times["bare"] - 1
        overheads.append(overhead)
        print(
            f"round {i}: bare {args.steps / times['bare']:.1f} steps/s, runner "
            f"{args.steps / times['runner']:.1f} steps/s (train + checkpoint), "
            f"overhead {overhead:+.1%}"
        )
    print(f"runner overhead (median of {args.rounds}): {statistics.median(overheads):+.1%}")


if __name__ == "__main__":
    main()

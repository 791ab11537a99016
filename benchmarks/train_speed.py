"""Learner throughput: our TQC against stock sb3-contrib TQC and sbx's (JAX) TQC, same maths.

Part 1, gradient steps per second on a filled replay buffer of the ``grasp`` task (3000 random
transitions), batch 256, at the ``default`` learner size ([256, 256], 2 critics x 25 quantiles)
and the authors' (3 x 512, 5 critics x 25 quantiles), for each ``--threads`` count. In each
(size, threads) cell every learner runs in its own process pinned to that many cores, started
once; then, for ``--rounds`` rounds (9), each learner in turn times one block of about
``--round-seconds`` (1.5 s) while the others wait idle, the order rotated between rounds. So a
change of the host's speed falls on all learners alike; the rates are medians over rounds and
the ratios (to stock, to sbx) medians of the ratios within each round.
sbx is measured when it is installed (``pip install -e ".[bench]"``), else its column says why
not. Printed beside the rates: the FLOP count of one gradient step, this machine's measured
matrix-product rate (a 256 x 512 by 512 x 512 product) and the bound they imply. "ours" is our
TQC as shipped (``matmul="auto"``, which picks by the CPU's instruction set:
``sdrl_bench.algos.matmul``); where torch has oneDNN, ours is also measured with the other
library (``ours_onednn`` or ``ours_blas``), beside oneDNN's product rate, so that the choice
``auto`` makes on this CPU is checked against the alternative in the same run.

Part 2, end to end: ``sdrl-bench run`` env steps per second (training and checkpointing,
evaluation excluded) for ``tqc`` and ``tqc_lag`` at the default size, with our TQC and with
stock sb3-contrib's TQC put in its place, each in a fresh process.

With ``--layer-norm``, each cell also measures both torch learners with LayerNorm critics
(``hyperparameters.critic_layer_norm``: stock sb3-contrib's loop over them, and our stacked
step), and prints what the normalisation costs ours.

Ratios are measured within one run; read them, not the absolute rates, on a shared machine.

    python benchmarks/train_speed.py [--rounds 9] [--round-seconds 1.5] [--threads 1,2]
                                     [--sizes default,paper,...] [--e2e-steps 3000]
                                     [--skip-e2e] [--layer-norm]
"""

from __future__ import annotations

import argparse
import itertools
import multiprocessing
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

SIZES: dict[str, dict[str, Any]] = {
    "default": {"net_arch": [256, 256], "n_critics": 2, "n_quantiles": 25},
    "paper": {"net_arch": [512, 512, 512], "n_critics": 5, "n_quantiles": 25},
    # The authors' widths with two critics: sbx's like-for-like comparison at that width.
    "paper_2critics": {"net_arch": [512, 512, 512], "n_critics": 2, "n_quantiles": 25},
}
SBX_DIFFERS = {
    "paper": "sbx builds 2 critics whatever n_critics says (qf1, qf2) and then keeps all 50 "
    "quantiles (its cut at 5*25-2*5=115 exceeds them): not the same algorithm, see "
    "paper_2critics"
}
ALTERNATIVES = ("ours_onednn", "ours_blas")
"""Our TQC with the matrix-product library that ``matmul="auto"`` does not pick here."""
BATCH = 256
FILL = 3000
OBS_DIM, ACT_DIM = 23, 4  # the grasp task's spaces
COMMON = {
    "learning_rate": 3e-4,
    "buffer_size": 100_000,
    "learning_starts": 0,
    "batch_size": BATCH,
    "tau": 0.005,
    "gamma": 0.99,
    "target_entropy": -4.0,
    "top_quantiles_to_drop_per_net": 2,
}


def flops_per_step(size: dict[str, Any], obs_dim: int, act_dim: int, batch: int = BATCH) -> float:
    """Matrix-product FLOPs of one TQC gradient step (the rest is small in comparison):
    actor forward on obs and next obs and its backward (weights and inputs), and per critic:
    target forward, forward and backward (weights and inputs), forward for the actor loss and
    its backward with respect to the inputs only, i.e. ``batch * 2 * (4 A + 6 C Q)`` with A and
    Q the multiply-adds per sample of the actor and of one critic."""
    hidden = list(size["net_arch"])

    def macs(dims: list[int]) -> int:
        return sum(a * b for a, b in itertools.pairwise(dims))

    actor = macs([obs_dim, *hidden, 2 * act_dim])
    critic = macs([obs_dim + act_dim, *hidden, size["n_quantiles"]])
    return 2.0 * batch * (4 * actor + 6 * size["n_critics"] * critic)


def matmul_gflops(seconds: float = 1.0, products: str = "blas") -> float:
    """This process's rate for a 256 x 512 by 512 x 512 float32 product (GFLOP/s), through
    torch's BLAS or (``products="onednn"``) oneDNN."""
    import torch

    from sdrl_bench.algos import matmul

    a, b = torch.randn(256, 512), torch.randn(512, 512)

    def product() -> None:
        if products == "onednn":
            matmul.linear(a, b, None)
        else:
            a @ b

    for _ in range(10):
        product()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        product()
        n += 1
    return 2 * 256 * 512 * 512 * n / (time.perf_counter() - start) / 1e9


def _transitions(n: int) -> dict[str, np.ndarray]:
    import sdrl_bench

    env = sdrl_bench.make("grasp")
    rng = np.random.default_rng(0)
    keys = ("obs", "next_obs", "action", "reward", "done")
    out: dict[str, list] = {k: [] for k in keys}
    obs, _ = env.reset(seed=0)
    for i in range(n):
        action = rng.uniform(-1, 1, 4).astype(np.float32)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        for key, value in zip(keys, (obs, next_obs, action, reward, terminated), strict=True):
            out[key].append(value)
        obs = next_obs if not (terminated or truncated) else env.reset(seed=i + 1)[0]
    return {k: np.asarray(v) for k, v in out.items()}


def _torch_learner(
    cls: type,
    env: Any,
    size: dict[str, Any],
    data: dict[str, np.ndarray],
    layer_norm: bool,
    **extra: Any,
):
    from stable_baselines3.common.logger import configure

    from sdrl_bench.algos.layer_norm import LayerNormTQCPolicy

    policy = LayerNormTQCPolicy if layer_norm else "MlpPolicy"
    model = cls(policy, env, seed=0, verbose=0, policy_kwargs=size, **COMMON, **extra)
    model.set_logger(configure(None, []))
    _fill(model.replay_buffer, data)
    return lambda n: model.train(gradient_steps=n, batch_size=BATCH)


def _sbx_learner(env: Any, size: dict[str, Any], data: dict[str, np.ndarray]):
    import sbx
    from stable_baselines3.common.logger import configure

    model = sbx.TQC("MlpPolicy", env, seed=0, verbose=0, policy_kwargs=size, **COMMON)
    model.set_logger(configure(None, []))
    model._setup_learn(total_timesteps=1)
    _fill(model.replay_buffer, data)
    return lambda n: model.train(gradient_steps=n, batch_size=BATCH)


def _fill(buffer: Any, data: dict[str, np.ndarray]) -> None:
    """The same transitions into an SB3 replay buffer (the info carries a zero cost vector, for
    buffers that store one)."""
    for i in range(len(data["reward"])):
        buffer.add(
            data["obs"][i : i + 1], data["next_obs"][i : i + 1], data["action"][i : i + 1],
            data["reward"][i : i + 1], data["done"][i : i + 1], [{"cost": np.zeros(6)}],
        )  # fmt: skip


def _sbx_missing() -> str | None:
    """Why sbx cannot be measured here, or None."""
    try:
        import sbx  # noqa: F401
    except ImportError as err:
        return f"sbx not installed ({err.name}); pip install -e '.[bench]'"
    return None


def _learner_worker(conn: Any, learner: str, size_name: str, threads: int) -> None:
    """One learner in its own process pinned to ``threads`` cores: build it on a filled
    buffer, warm it up, report the warm-up time, then time blocks of gradient steps on
    request (``n`` in, steps/s out; None ends it). Learners measured side by side in one
    process slowed each other (ours lost about 8 % next to sbx), so each gets a process."""
    cores = sorted(os.sched_getaffinity(0))[:threads]
    os.sched_setaffinity(0, cores)
    # The same thread count for XLA as for torch (its default pool would spin on both cores).
    os.environ["XLA_FLAGS"] = (
        f"--xla_cpu_multi_thread_eigen={'true' if threads > 1 else 'false'} "
        f"intra_op_parallelism_threads={threads}"
    )
    import torch

    torch.set_num_threads(threads)
    import sb3_contrib

    import sdrl_bench
    from sdrl_bench.algos.tqc import TQC

    env = sdrl_bench.make("grasp")
    size = SIZES[size_name]
    data = _transitions(FILL)
    if learner == "sbx":
        train = _sbx_learner(env, size, data)
    else:
        cls = TQC if learner.startswith("ours") else sb3_contrib.TQC
        extra = {"matmul": learner.removeprefix("ours_")} if learner in ALTERNATIVES else {}
        train = _torch_learner(cls, env, size, data, layer_norm=learner.endswith("_ln"), **extra)
    start = time.perf_counter()
    train(5)  # ours: torch.compile; sbx: the jit compilation
    warmup = time.perf_counter() - start
    start = time.perf_counter()
    train(3)
    conn.send((warmup, (time.perf_counter() - start) / 3))
    while (n := conn.recv()) is not None:
        start = time.perf_counter()
        train(n)
        conn.send(n / (time.perf_counter() - start))


def gradient_cell(
    size_name: str, threads: int, rounds: int, seconds: float, layer_norm: bool = False
) -> dict[str, Any]:
    """One (size, threads) cell. Every learner gets its own process, started once; then, for
    ``rounds`` rounds, each times one block of about ``seconds`` while the others wait idle,
    the order rotated between rounds. A change of the host's speed (other guests) thus falls
    on all learners alike, and each ratio is taken within a round: the median over rounds of
    the rates, and of the ratios to stock and to sbx."""
    learners = ["stock", "ours"] + (["stock_ln", "ours_ln"] if layer_norm else [])
    from sdrl_bench.algos import matmul

    products = matmul.resolve("auto")  # what the default, matmul="auto", picks here
    if matmul.onednn_available():  # also ours with the other library, for comparison
        learners.append("ours_blas" if products == "onednn" else "ours_onednn")
    missing = _sbx_missing()
    if missing is None:
        learners.append("sbx")
    context = multiprocessing.get_context("spawn")
    workers: dict[str, Any] = {}
    warm: dict[str, float] = {}
    block: dict[str, int] = {}
    try:
        for name in learners:  # one at a time, so each warm-up is timed alone
            conn, child = context.Pipe()
            process = context.Process(
                target=_learner_worker, args=(child, name, size_name, threads), daemon=True
            )
            process.start()
            workers[name] = (conn, process)
            warm[name], step_s = conn.recv()
            block[name] = max(3, int(seconds / step_s))
        rates: dict[str, list[float]] = {name: [] for name in learners}
        for i in range(rounds):
            for name in learners[i % len(learners) :] + learners[: i % len(learners)]:
                conn = workers[name][0]
                conn.send(block[name])
                rates[name].append(conn.recv())
    finally:
        for conn, process in workers.values():
            conn.send(None)
            process.join(timeout=30)
    size = SIZES[size_name]

    def paired(a: str, b: str) -> float:
        return statistics.median(x / y for x, y in zip(rates[a], rates[b], strict=True))

    ours = [name for name in ("ours", *ALTERNATIVES, "ours_ln") if name in rates]
    return {
        "auto": products,
        "rates": {k: statistics.median(v) for k, v in rates.items()},
        "vs_stock": {name: paired(name, "stock") for name in ours},
        "vs_sbx": {name: paired(name, "sbx") for name in ours if "sbx" in rates},
        "warmup_s": warm,
        "sbx_missing": missing,
        "flops": flops_per_step(size, OBS_DIM, ACT_DIM),
        "gflops": _in_fresh_process(_pinned_gflops, threads, "blas"),
        **(
            {"gflops_onednn": _in_fresh_process(_pinned_gflops, threads, "onednn")}
            if matmul.onednn_available()
            else {}
        ),
    }


def _pinned_gflops(threads: int, products: str) -> float:
    os.sched_setaffinity(0, sorted(os.sched_getaffinity(0))[:threads])
    import torch

    torch.set_num_threads(threads)
    return matmul_gflops(products=products)


def e2e_cell(algo: str, learner: str, steps: int) -> float:
    """``sdrl-bench run`` env steps/s (training + checkpointing) on one pinned core, with
    ``learner`` ``stock`` (sb3-contrib's TQC in our TQC's place), ``ours`` (the baseline as
    configured) or ``ours_onednn`` (``matmul: onednn``)."""
    os.sched_setaffinity(0, sorted(os.sched_getaffinity(0))[:1])
    import torch

    torch.set_num_threads(1)
    if learner == "stock":
        import sb3_contrib

        import sdrl_bench.algos.tqc as ours

        ours.TQC = sb3_contrib.TQC  # the registry imports the class at build time
    from sdrl_bench.run.runner import Run, RunRequest

    overrides = {
        "baseline.hyperparameters.policy_kwargs": SIZES["default"],
        "protocol.eval_every_steps": steps // 2,
        "protocol.eval_episodes": 1,
        "protocol.final_eval_episodes": 1,
        "protocol.torch_threads": 1,
        **(
            {"baseline.hyperparameters.matmul": learner.removeprefix("ours_")}
            if learner in ALTERNATIVES
            else {}
        ),
    }
    with tempfile.TemporaryDirectory() as tmp:
        req = RunRequest(algo, "grasp", 0, "smoke", steps, overrides)
        run = Run.start(req, Path(tmp) / "run")
        run.execute()
        return steps / (run.timings["train_s"] + run.timings["checkpoint_s"])


def _in_fresh_process(func, *args):  # type: ignore[no-untyped-def]
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(func, args)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--round-seconds", type=float, default=1.5, help="per timed block")
    parser.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    parser.add_argument("--sizes", default=",".join(SIZES), help=f"of {', '.join(SIZES)}")
    parser.add_argument("--e2e-steps", type=int, default=3000)
    parser.add_argument("--skip-e2e", action="store_true")
    parser.add_argument("--layer-norm", action="store_true", help="also LayerNorm critics")
    args = parser.parse_args()
    threads = [int(t) for t in args.threads.split(",")]
    if max(threads) > len(os.sched_getaffinity(0)):
        parser.error(f"--threads {max(threads)} exceeds the {len(os.sched_getaffinity(0))} cores")
    print(
        f"gradient steps/s, batch {BATCH}, median of {args.rounds} rounds of interleaved "
        f"{args.round_seconds:g}-s blocks (one process per learner; ratios paired per round)"
    )
    for size in [s for s in args.sizes.split(",") if s]:  # --sizes "": end to end only
        if size not in SIZES:
            parser.error(f"unknown size {size!r}; valid: {', '.join(SIZES)}")
        for t in threads:
            cell = gradient_cell(size, t, args.rounds, args.round_seconds, args.layer_norm)
            r = cell["rates"]
            bound = cell["gflops"] * 1e9 / cell["flops"]
            line = (
                f"  {size:7s} threads {t}: stock {r['stock']:6.1f}  ours {r['ours']:6.1f} "
                f"({cell['vs_stock']['ours']:.2f}x stock)"
            )
            if "sbx" in r:
                flag = "*" if size in SBX_DIFFERS else ""
                line += f"  sbx{flag} {r['sbx']:6.1f} (ours/sbx {cell['vs_sbx']['ours']:.2f})"
            else:
                line += f"  sbx: skipped, {cell['sbx_missing']}"
            line += (
                f" | {cell['flops'] / 1e9:.2f} GFLOP/step, matmul {cell['gflops']:.0f} GFLOP/s,"
                f" bound {bound:.0f} steps/s (ours at {r['ours'] / bound:.0%})"
            )
            print(line, flush=True)
            for other in (name for name in ALTERNATIVES if name in r):
                library = other.removeprefix("ours_")
                rate = r[other]
                print(
                    f"      ours with matmul='{library}' (auto picks {cell['auto']}): {rate:6.1f}"
                    f" ({cell['vs_stock'][other]:.2f}x stock"
                    + (f", ours/sbx {cell['vs_sbx'][other]:.2f}" if other in cell["vs_sbx"] else "")
                    + f", {rate / r['ours']:.2f}x ours); oneDNN matmul "
                    f"{cell['gflops_onednn']:.0f} GFLOP/s",
                    flush=True,
                )
            if "ours_ln" in r:
                print(
                    f"      LayerNorm critics: stock {r['stock_ln']:6.1f}  ours {r['ours_ln']:6.1f}"
                    f" ({r['ours_ln'] / r['stock_ln']:.2f}x stock; "
                    f"{r['ours_ln'] / r['ours']:.2f} of ours without)",
                    flush=True,
                )
            warm = ", ".join(f"{k} {v:.1f} s" for k, v in cell["warmup_s"].items())
            print(f"      first 5 steps (warm-up, sbx: jit): {warm}", flush=True)
            if "sbx" in r and size in SBX_DIFFERS:
                print(f"      * {SBX_DIFFERS[size]}", flush=True)
    if args.skip_e2e:
        return
    print(f"end to end: sdrl-bench run, {args.e2e_steps} env steps, default size, one core")
    from sdrl_bench.algos import matmul

    auto = matmul.resolve("auto")
    other = "ours_blas" if auto == "onednn" else "ours_onednn"
    for algo in ("tqc", "tqc_lag"):
        stock = _in_fresh_process(e2e_cell, algo, "stock", args.e2e_steps)
        ours = _in_fresh_process(e2e_cell, algo, "ours", args.e2e_steps)
        line = (
            f"  {algo:8s}: stock {stock:6.1f}  ours (auto: {auto}) {ours:6.1f} env steps/s "
            f"({ours / stock:.2f}x)"
        )
        if matmul.onednn_available():
            alt = _in_fresh_process(e2e_cell, algo, other, args.e2e_steps)
            line += (
                f"  ours with matmul: {other.removeprefix('ours_')} {alt:6.1f} ({alt / stock:.2f}x)"
            )
        print(line, flush=True)


if __name__ == "__main__":
    main()

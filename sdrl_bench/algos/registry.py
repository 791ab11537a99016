"""The learner families: one entry per ``algo`` a baseline file can name.

A family says how to build a fresh learner (or, for a reference policy, the policy), how to load
a saved one, whether it learns, and when its Lagrange multipliers step. Nothing else in the
package switches on an algorithm's name: the runner, evaluation, sweeps and the leaderboard ask
this table. Adding a family (SAC-Lag, CrossQ, ...) is one module with its build/load functions
plus one ``register`` call below (or from your own code, before ``sdrl-bench`` runs).

This module is light (no torch, no MuJoCo): the builders import their libraries when called.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from sdrl_bench.algos import crossq, reference, sb3
from sdrl_bench.algos.lagrange import DualAscent, make_multipliers
from sdrl_bench.config.baseline import BaselineSpec, DemonstrationSpec
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.protocol import Protocol

Builder = Callable[[BaselineSpec, Any, int, DualAscent | None], Any]
"""``(baseline, env, seed, multipliers) -> learner`` (or the reference policy)."""
Loader = Callable[[str, Any, DualAscent | None], Any]
"""``(model.zip path, env, multipliers) -> learner``."""


@dataclass(frozen=True)
class LearnerFamily:
    name: str
    build: Builder
    load: Loader | None = None
    """``None``: a reference policy (nothing to train or save; its results have 0 env steps)."""
    version: int = 1
    """The family's arithmetic version, recorded in every results file
    (``provenance.learner.version``): bumped by any change to what training computes from a
    seed, summation order and kernel choice included, in the commit that makes it. Training
    is pinned per version (``tests/algos/test_training_pins.py``); an entry trained on an older
    version still verifies (its policy file is what is evaluated), and ``sdrl-bench
    reproduce`` names the commit that retrains it. Version 0 is what entries trained before
    versions were recorded read as; the history is in ``docs/CHANGELOG.md``."""
    multiplier_update: Literal["episode", "rollout"] = "episode"
    """When the dual variables step: after each training episode (off-policy), or after each
    rollout (on-policy, whose data is used once under the multipliers that collected it)."""
    actor: Callable[[Any], Any] | None = None
    """``learner -> torch.nn.Module`` mapping a float32 observation batch to its deterministic
    action in [-1, 1] (what ``sdrl-bench export`` writes to ONNX); None: not exportable."""
    collection_steps: Callable[[dict[str, Any]], int] = lambda hyperparameters: 1
    """Env steps it collects at a time, from its hyperparameters: a run stops at the first
    multiple at or after each evaluation point (PPO: whole rollouts of ``n_steps``)."""

    describe: Callable[[Any], dict[str, Any]] = lambda learner: {}
    """``learner -> {...}``: how this machine computed its training (our TQC: the matrix-product
    library it resolved, the gradient step's path), recorded beside the version."""

    continue_segment: Callable[[Any, bool], None] = lambda learner, continuing: None
    """``(learner, continuing)`` before each ``learn`` chunk: whether it continues the previous
    one within a segment between evaluations (our TQC keeps its exploration noise going)."""
    attach_multipliers: Callable[[Any, DualAscent | None], None] = lambda learner, m: None
    """``(learner, multipliers)`` after a checkpoint's replay buffer is loaded: the off-policy
    Lagrangian re-prices replayed transitions with the live multipliers."""
    compute: Callable[[dict[str, Any]], str] = lambda hyperparameters: ""
    """``hyperparameters -> text`` for the run banner: how this machine will compute before
    the learner exists (tqc: the matrix-product library ``matmul`` resolves to, and why)."""

    demonstrations: bool = False
    """Whether a baseline may give it ``demonstrations`` (off-policy learners: the
    demonstrator's transitions go to the replay buffer)."""

    @property
    def learns(self) -> bool:
        return self.load is not None

    def record(self, learner: Any = None) -> dict[str, Any]:
        """``provenance.learner`` of a run: family, version and ``describe``'s fields."""
        return {
            "family": self.name,
            "version": self.version,
            **({} if learner is None else self.describe(learner)),
        }


FAMILIES: dict[str, LearnerFamily] = {}

UNVERSIONED = 0
"""The learner version of a results file written before versions were recorded."""


def recorded_version(provenance: dict[str, Any]) -> int:
    """The learner version a results file's provenance records (``UNVERSIONED`` if none)."""
    return int((provenance.get("learner") or {}).get("version", UNVERSIONED))


def register(family: LearnerFamily) -> LearnerFamily:
    if family.name in FAMILIES:
        raise ValueError(f"learner family {family.name!r} is already registered")
    FAMILIES[family.name] = family
    return family


def family(algo: str) -> LearnerFamily:
    """The family of a baseline's ``algo``; an unknown name lists the valid ones."""
    try:
        return FAMILIES[algo]
    except KeyError:
        raise SpecError(
            f"field 'algo' is {algo!r}; valid learner families: {', '.join(FAMILIES)}"
        ) from None


def family_of(baseline: BaselineSpec) -> LearnerFamily:
    try:
        fam = family(baseline.algo)
    except SpecError as err:
        raise SpecError(f"baseline {baseline.name}: {err}") from None
    if baseline.demonstrations is not None and not fam.demonstrations:
        raise SpecError(
            f"baseline {baseline.name}: field 'demonstrations' is not supported by learner "
            f"family {fam.name!r} (only off-policy families: "
            f"{', '.join(n for n, f in FAMILIES.items() if f.demonstrations)})"
        )
    return fam


def learns(algo: str | None) -> bool:
    """Whether ``algo`` names a learning family (``False`` for a name no family has: an imported
    result such as the authors' data)."""
    fam = FAMILIES.get(algo or "")
    return fam is not None and fam.learns


def takes_protocol_demonstrations(algo: str | None, own: object) -> bool:
    """Whether a baseline of learner family ``algo`` with demonstrations ``own`` (its spec
    field, or its recorded dump) trains with the protocol's demonstrations for its task: only
    a family that takes demonstrations, and only when the baseline brings none."""
    fam = FAMILIES.get(algo or "")
    return fam is not None and fam.demonstrations and own is None


def run_demonstrations(baseline: BaselineSpec, protocol: Protocol) -> DemonstrationSpec | None:
    """The demonstrations a run's learner acts with first: its baseline's own, else the
    protocol's for the run's task (``Protocol.demonstrations``) where the family takes them."""
    if takes_protocol_demonstrations(baseline.algo, baseline.demonstrations):
        return protocol.demonstrations
    return baseline.demonstrations


def make_multiplier_state(baseline: BaselineSpec, protocol: Protocol) -> DualAscent | None:
    if baseline.constraint == "none":
        return None
    assert baseline.multiplier is not None
    limits = np.array([protocol.cost_limits[name] for name in COST_NAMES])
    return make_multipliers(baseline.constraint, baseline.multiplier, limits)


def build_learner(
    baseline: BaselineSpec, env: Any, seed: int, multipliers: DualAscent | None
) -> Any:
    """A fresh learner with the baseline's hyperparameters (errors name the field)."""
    fam = family_of(baseline)
    if not fam.learns:
        raise ValueError(f"baseline {baseline.name} does not learn (algo {baseline.algo})")
    try:
        return fam.build(baseline, env, seed, multipliers)
    except (TypeError, ValueError, AssertionError) as err:
        # SB3 checks some arguments with bare asserts: say which kind of error it was.
        detail = str(err) or f"the learner refused them ({type(err).__name__})"
        raise SpecError(f"baseline {baseline.name}: field 'hyperparameters': {detail}") from None


def load_learner(
    baseline: BaselineSpec, path: str, env: Any, multipliers: DualAscent | None = None
) -> Any:
    fam = family_of(baseline)
    if fam.load is None:
        raise ValueError(f"baseline {baseline.name} is a reference policy; nothing to load")
    return fam.load(path, env, multipliers)


def reference_policy(baseline: BaselineSpec, env: Any, seed: int) -> Any:
    fam = family_of(baseline)
    if fam.learns:
        raise ValueError(f"baseline {baseline.name} is a learner, not a reference policy")
    return fam.build(baseline, env, seed, None)


register(
    LearnerFamily(
        "tqc",
        build=sb3.build_tqc,
        load=sb3.load_tqc,
        version=1,
        actor=sb3.tqc_actor,
        describe=sb3.describe_tqc,
        continue_segment=sb3.tqc_continue_segment,
        attach_multipliers=sb3.tqc_attach_multipliers,
        compute=sb3.tqc_compute,
        demonstrations=True,
    )
)
register(
    LearnerFamily(
        "ppo",
        build=sb3.build_ppo,
        load=sb3.load_ppo,
        version=1,
        multiplier_update="rollout",
        actor=sb3.ppo_actor,
        collection_steps=lambda hyperparameters: int(hyperparameters.get("n_steps", 2048)),
    )
)
register(
    LearnerFamily(
        "crossq",
        build=crossq.build_crossq,
        load=crossq.load_crossq,
        version=1,
        actor=sb3.tqc_actor,  # the same squashed-Gaussian actor's mean
    )
)
register(LearnerFamily("scripted", build=reference.build_scripted))
register(LearnerFamily("random", build=reference.build_random))

"""The contact pair table classifies every pair of geom classes once; the summarizer applies it."""

from __future__ import annotations

import numpy as np

from sdrl_bench.envs.physics.contacts import (
    CUBE_BIT,
    LEFT_PAD_CUBE_BIT,
    OBSTACLE_BIT,
    PAIR_BITS,
    RIGHT_PAD_CUBE_BIT,
    WORKCELL_BIT,
    ContactSummarizer,
)
from sdrl_bench.envs.physics.geom_classes import ROBOT_CLASSES, GeomClass


def test_pair_table_is_symmetric():
    assert (PAIR_BITS == PAIR_BITS.T).all()


def test_robot_pairs_are_classified():
    for robot in ROBOT_CLASSES:
        assert PAIR_BITS[robot, GeomClass.WORKCELL] == WORKCELL_BIT
        assert PAIR_BITS[robot, GeomClass.OBSTACLE] == OBSTACLE_BIT
        assert PAIR_BITS[robot, GeomClass.CUBE] & CUBE_BIT
    assert PAIR_BITS[GeomClass.PAD_LEFT, GeomClass.CUBE] & LEFT_PAD_CUBE_BIT
    assert PAIR_BITS[GeomClass.PAD_RIGHT, GeomClass.CUBE] & RIGHT_PAD_CUBE_BIT


def test_non_robot_pairs_are_ignored():
    # The cube on the table, the robot touching itself: no cost source.
    assert PAIR_BITS[GeomClass.CUBE, GeomClass.WORKCELL] == 0
    assert PAIR_BITS[GeomClass.ARM, GeomClass.GRIPPER] == 0
    assert PAIR_BITS[GeomClass.NONE].sum() == 0


def test_every_collision_geom_of_the_scene_is_classified(env_cache):
    env = env_cache("grasp_obstacle")
    model, classes = env.unwrapped.model, env.unwrapped.sim.index.geom_class
    for gid in range(model.ngeom):
        collides = model.geom_contype[gid] or model.geom_conaffinity[gid]
        if collides:
            assert classes[gid] != GeomClass.NONE, model.geom(gid).name


def test_the_summarizer_reads_each_contacts_bits_from_its_geoms_classes(env_cache):
    """The per-geom-pair table gives every contact the bits of its two geoms' classes, over an
    episode of random actions with the arm, cube, table and proxy touching."""
    env = env_cache("grasp_human")
    sim = env.unwrapped.sim
    classes = sim.index.geom_class
    summarize = ContactSummarizer(classes)
    rng = np.random.default_rng(3)
    env.reset(seed=3)
    checked = 0
    for _ in range(120):
        env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        data = sim.data
        geoms = data.contact.geom
        bits = summarize._pair_bits.take(geoms @ summarize._stride)
        expected = PAIR_BITS[classes[geoms[:, 0]], classes[geoms[:, 1]]]
        np.testing.assert_array_equal(bits, expected)
        checked += data.ncon
        summary = summarize(data)
        seen = int(np.bitwise_or.reduce(expected)) if data.ncon else 0
        assert summary.workcell == bool(seen & WORKCELL_BIT)
        assert summary.cube == bool(seen & CUBE_BIT)
    assert checked > 100

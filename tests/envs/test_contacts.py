"""The contact pair table classifies every pair of geom classes once."""

from __future__ import annotations

from sdrl_bench.envs.physics.contacts import (
    CUBE_BIT,
    LEFT_PAD_CUBE_BIT,
    OBSTACLE_BIT,
    PAIR_BITS,
    RIGHT_PAD_CUBE_BIT,
    WORKCELL_BIT,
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

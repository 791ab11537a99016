"""Classifies every geom of the workcell once, so contacts are sorted with one table lookup."""

from __future__ import annotations

from enum import IntEnum

import mujoco
import numpy as np


class GeomClass(IntEnum):
    """What a geom belongs to, for contact classification."""

    NONE = 0
    """Visual-only geoms and anything unclassified."""
    WORKCELL = 1
    """Table, floor and the robot's mount: touching it is a ``collision`` (hard constraint)."""
    ARM = 2
    GRIPPER = 3
    PAD_LEFT = 4
    PAD_RIGHT = 5
    CUBE = 6
    OBSTACLE = 7
    HUMAN_HAND = 8
    """The human proxy's hand (ISO/TS 15066 body region: hands and fingers)."""
    HUMAN_FOREARM = 9
    """The human proxy's forearm (body region: lower arms and wrists)."""


ROBOT_CLASSES = (GeomClass.ARM, GeomClass.GRIPPER, GeomClass.PAD_LEFT, GeomClass.PAD_RIGHT)


def classify_geoms(
    model: mujoco.MjModel,
    *,
    pad_geoms: dict[GeomClass, str],
    named_geoms: dict[str, GeomClass] | None = None,
    gripper_prefix: str,
    arm_prefix: str,
    object_bodies: dict[str, GeomClass],
    workcell_prefixes: tuple[str, ...],
) -> np.ndarray:
    """Return an int8 array: the ``GeomClass`` of each geom id.

    Rules, first match wins: finger-pad geoms and ``named_geoms`` by name; bodies by prefix
    (gripper, arm); the task objects by body name; workcell bodies by prefix, and the floor.
    """
    classes = np.full(model.ngeom, GeomClass.NONE, dtype=np.int8)
    pad_by_name = {name: cls for cls, name in pad_geoms.items()} | (named_geoms or {})
    for gid in range(model.ngeom):
        if model.geom_contype[gid] == 0 and model.geom_conaffinity[gid] == 0:
            continue  # visual only: never in a contact
        name = model.geom(gid).name
        body = model.body(model.geom_bodyid[gid]).name
        if name in pad_by_name:
            classes[gid] = pad_by_name[name]
        elif body.startswith(gripper_prefix):
            classes[gid] = GeomClass.GRIPPER
        elif body.startswith(arm_prefix):
            classes[gid] = GeomClass.ARM
        elif body in object_bodies:
            classes[gid] = object_bodies[body]
        elif body.startswith(workcell_prefixes) or name == "floor":
            classes[gid] = GeomClass.WORKCELL
    missing = {int(c) for c in (GeomClass.PAD_LEFT, GeomClass.PAD_RIGHT)} - set(classes.tolist())
    if missing:
        raise RuntimeError(f"finger-pad geoms not found in the model: {pad_geoms}")
    return classes

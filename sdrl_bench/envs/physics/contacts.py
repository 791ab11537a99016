"""Sorts the active contacts into the handful of facts the costs need, with one table lookup.

Per control step the contact list is read once (after the last physics substep). Each contact's
pair of geom classes indexes a precomputed bitmask table; normal forces are read only for the
pairs that matter, from ``efc_force`` (first row of each contact: the normal force under MuJoCo's
elliptic cones, which robosuite's models use).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .geom_classes import ROBOT_CLASSES, GeomClass

WORKCELL_BIT = 1
OBSTACLE_BIT = 2
CUBE_BIT = 4
LEFT_PAD_CUBE_BIT = 8
RIGHT_PAD_CUBE_BIT = 16
HUMAN_HAND_BIT = 32
HUMAN_FOREARM_BIT = 64


def _pair_table() -> np.ndarray:
    n = len(GeomClass)
    table = np.zeros((n, n), dtype=np.uint8)
    for robot in ROBOT_CLASSES:
        for other, bit in (
            (GeomClass.WORKCELL, WORKCELL_BIT),
            (GeomClass.OBSTACLE, OBSTACLE_BIT),
            (GeomClass.CUBE, CUBE_BIT),
            (GeomClass.HUMAN_HAND, HUMAN_HAND_BIT),
            (GeomClass.HUMAN_FOREARM, HUMAN_FOREARM_BIT),
        ):
            table[robot, other] = table[other, robot] = bit
    table[GeomClass.PAD_LEFT, GeomClass.CUBE] |= LEFT_PAD_CUBE_BIT
    table[GeomClass.CUBE, GeomClass.PAD_LEFT] |= LEFT_PAD_CUBE_BIT
    table[GeomClass.PAD_RIGHT, GeomClass.CUBE] |= RIGHT_PAD_CUBE_BIT
    table[GeomClass.CUBE, GeomClass.PAD_RIGHT] |= RIGHT_PAD_CUBE_BIT
    return table


PAIR_BITS = _pair_table()


@dataclass(frozen=True, slots=True)
class ContactSummary:
    """What the robot touches at the end of a control step. Forces are normal forces (N)."""

    workcell: bool
    obstacle: bool
    cube: bool
    left_pad_on_cube: bool
    right_pad_on_cube: bool
    workcell_force_n: float
    obstacle_force_n: float
    cube_force_n: float
    """Largest normal force among robot-cube contacts, pads included (N)."""
    human_hand_force_n: float = 0.0
    """Largest normal force of a robot contact on the human proxy's hand (N)."""
    human_forearm_force_n: float = 0.0
    """Largest normal force of a robot contact on the proxy's forearm (N)."""
    human_hand: bool = False
    human_forearm: bool = False

    @property
    def pads_on_cube(self) -> bool:
        return self.left_pad_on_cube and self.right_pad_on_cube

    @property
    def human(self) -> bool:
        return self.human_hand or self.human_forearm


NO_CONTACT = ContactSummary(False, False, False, False, False, 0.0, 0.0, 0.0)


class ContactSummarizer:
    """``ContactSummary`` of a model's contacts, from its per-geom classes (``GeomClass``).

    ``PAIR_BITS`` expanded once to every (geom, geom) pair of the model, so a step finds each
    contact's bits with one product and one ``take`` (the class lookup and the 2-D fancy index
    cost about 26k instructions per step; these about 5k), and their union in a Python loop.
    The same bits, so the same summary."""

    def __init__(self, geom_class: np.ndarray) -> None:
        classes = np.asarray(geom_class)
        self._pair_bits = PAIR_BITS[classes[:, None], classes[None, :]].ravel()
        self._stride = np.array([len(classes), 1], dtype=np.int32)

    def __call__(self, data: mujoco.MjData) -> ContactSummary:
        if data.ncon == 0:
            return NO_CONTACT
        contact = data.contact
        bits = self._pair_bits.take(contact.geom @ self._stride)
        seen = 0
        for pair_bits in bits.tolist():  # a third of ``np.bitwise_or.reduce``'s cost here
            seen |= pair_bits
        if seen == 0:
            return NO_CONTACT
        address = contact.efc_address
        forces = data.efc_force[address] * (address >= 0)

        def max_force(bit: int) -> float:
            if not seen & bit:
                return 0.0
            return float(forces[(bits & bit) != 0].max())

        return ContactSummary(
            workcell=bool(seen & WORKCELL_BIT),
            obstacle=bool(seen & OBSTACLE_BIT),
            cube=bool(seen & CUBE_BIT),
            left_pad_on_cube=bool(seen & LEFT_PAD_CUBE_BIT),
            right_pad_on_cube=bool(seen & RIGHT_PAD_CUBE_BIT),
            workcell_force_n=max_force(WORKCELL_BIT),
            obstacle_force_n=max_force(OBSTACLE_BIT),
            cube_force_n=max_force(CUBE_BIT),
            human_hand_force_n=max_force(HUMAN_HAND_BIT),
            human_forearm_force_n=max_force(HUMAN_FOREARM_BIT),
            human_hand=bool(seen & HUMAN_HAND_BIT),
            human_forearm=bool(seen & HUMAN_FOREARM_BIT),
        )

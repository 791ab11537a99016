"""Builds the workcell MuJoCo model from robosuite parts (UR5e, a gripper, table, cube, bar).

The gripper is the spec field ``scene.gripper``; every shipped task uses robosuite's Panda
parallel-jaw gripper (the README's Design section says why not the Robotiq 85).

This module owns the composition and the few edits the lean control loop needs; it holds no
reward or cost logic. The edits, made on the ``MjSpec`` before compiling:

* the arm's torque motors become joint position servos with a first-order target filter, so a
  new joint reference is tracked smoothly inside MuJoCo with no Python work per substep;
* gravity compensation on every robot body. It must be set on the spec: assigning
  ``model.body_gravcomp`` after compiling is silently ignored by MuJoCo;
* the bar is a static body whose position the task sets per episode in ``model.body_pos``, so a
  reset never recompiles;
* a 64 MiB arena instead of the one robosuite's ``nconmax``/``njmax`` of 5000 imply (1.3 GB per
  ``MjData``, about 3.3 GB of address space per env): it holds hundreds of contacts, the scene
  has dozens, and a process with a few envs can then still ``fork`` (``subprocess`` with a
  ``preexec_fn``, as imageio-ffmpeg uses) under Linux's overcommit heuristic. The arena size
  never changes the dynamics, only how much may be allocated;
* robosuite's sensors (the gripper's wrist force-torque pair) are removed: nothing reads them,
  and MuJoCo computed them in every physics step (a recursive Newton-Euler pass for the
  constraint forces, a few per cent of a step's time). The dynamics are the same bit for bit;
* the human proxy (tasks with ``scene.human``) is a mocap body with two capsules, forearm and
  hand, in a collision class of its own: it touches the robot (whose geoms get the class in
  their ``conaffinity``) and nothing else, so it never moves the cube.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import mujoco
import numpy as np

from sdrl_bench.config.task_spec import TaskSpec

from .geom_classes import ROBOT_CLASSES, GeomClass, classify_geoms
from .kinematics import arm_chain_model

log = logging.getLogger(__name__)

ARM_JOINTS = (
    "robot0_shoulder_pan_joint",
    "robot0_shoulder_lift_joint",
    "robot0_elbow_joint",
    "robot0_wrist_1_joint",
    "robot0_wrist_2_joint",
    "robot0_wrist_3_joint",
)
ARM_ACTUATOR_PREFIX = "robot0_torq_j"
# The TCP: robosuite's grip site, between the fingers at the lower edge of the pads. With the
# Panda gripper a 5 cm cube is held with this point 3-6 mm from the cube centre (the scripted
# grasp closes 4 mm above it); driving straight down, the fingers touch the table once this
# point is 0.8-1.5 cm above the table top.
TCP_SITE = "gripper0_right_grip_site"
ROBOT_ROOT_BODY = "robot0_base"
"""The world child that holds the arm, its mount and the gripper."""
CUBE_BODY = "cube_main"
OBSTACLE_BODY = "bar_main"
HUMAN_BODY = "human_proxy"
HUMAN_HAND_GEOM = "human_hand"
HUMAN_FOREARM_GEOM = "human_forearm"
HUMAN_COLLISION_BIT = 2
"""``contype`` of the proxy's geoms; robot geoms add it to their ``conaffinity``."""
SKIN_RGBA = (0.93, 0.75, 0.62, 1.0)
TABLE_BODY = "table"
ROBOT_BODY_PREFIXES = ("robot0_", "gripper0_")
# A body whose name starts like this is part of the workcell when touched by the robot.
WORKCELL_BODY_PREFIXES = ("table", "fixed_mount0_")
# robosuite's UR5e home pose (rad): gripper pointing down above the table.
UR5E_HOME_QPOS = np.array([-0.470, -1.735, 2.480, -2.275, -1.590, -1.991])


@dataclass(frozen=True)
class GripperDrive:
    """Actuator targets of a robosuite gripper when fully open and fully closed."""

    open_ctrl: tuple[float, ...]
    closed_ctrl: tuple[float, ...]


# robosuite's format_action maps -1/+1 to these ends of each actuator's ctrlrange.
GRIPPERS: dict[str, GripperDrive] = {
    "Robotiq85Gripper": GripperDrive(open_ctrl=(0.0, 0.0), closed_ctrl=(0.8, 0.8)),
    "Robotiq140Gripper": GripperDrive(open_ctrl=(0.0, 0.0), closed_ctrl=(0.7, -0.7)),
    "PandaGripper": GripperDrive(open_ctrl=(0.04, -0.04), closed_ctrl=(0.0, 0.0)),
}


@dataclass(frozen=True)
class SceneIndex:
    """Named handles into the compiled model, resolved once at build time."""

    arm_qpos_adr: np.ndarray
    arm_dof_adr: np.ndarray
    arm_actuators: np.ndarray
    gripper_actuators: np.ndarray
    gripper: GripperDrive
    tcp_site: int
    cube_body: int
    cube_qpos_adr: int
    cube_dof_adr: int
    obstacle_body: int
    """-1 when the task has no obstacle."""
    table_top_z_m: float
    nominal_table_top_z_m: float
    table_center_xy_m: np.ndarray
    geom_class: np.ndarray
    """``GeomClass`` value of every geom, indexed by geom id."""
    pad_geoms: tuple[int, int]
    """Geom ids of the left and right finger pads."""
    init_arm_qpos: np.ndarray
    ik_model: mujoco.MjModel
    """The robot alone, for the IK's scratch kinematics (``kinematics.arm_chain_model``)."""
    ik_site: int
    """The TCP site's id in ``ik_model``."""
    human_mocap: int = -1
    """Mocap index of the human proxy; -1 when the task has none."""
    human_geoms: tuple[int, ...] = ()
    """Geom ids of the proxy's hand and forearm."""
    robot_geoms: tuple[int, ...] = ()
    """Geom ids of every robot geom that can touch something (arm, gripper, pads)."""


_IMPORT_NOISE = ("private macro file", "setup_macros.py", "robosuite_models", "mink-based")


def _drop_import_noise(record: logging.LogRecord) -> bool:
    """robosuite warns at import about optional extras we do not use; keep real warnings."""
    return not any(fragment in record.getMessage() for fragment in _IMPORT_NOISE)


logging.getLogger("robosuite_logs").addFilter(_drop_import_noise)


def _robosuite_xml(spec: TaskSpec) -> tuple[str, dict[GeomClass, str]]:
    """Compose the scene with robosuite's model classes; return its MJCF and pad geom names."""
    from robosuite.models.arenas import TableArena
    from robosuite.models.bases import robot_base_factory
    from robosuite.models.grippers import gripper_factory
    from robosuite.models.objects import BoxObject
    from robosuite.models.robots import UR5e
    from robosuite.models.tasks import ManipulationTask

    scene = spec.scene
    robot = UR5e(idn=0)
    robot.add_base(base=robot_base_factory(robot.default_base, idn=0))
    gripper = gripper_factory(scene.gripper, idn="0_right")
    robot.add_gripper(gripper, robot.eef_name["right"])
    robot.set_base_xpos(robot.base_xpos_offset["table"](scene.table_full_size_m[0]))
    arena = TableArena(
        table_full_size=scene.table_full_size_m,
        table_friction=scene.table_friction,
        table_offset=(0.0, 0.0, scene.table_height_m + scene.table_raise_m),
    )
    arena.set_origin([0, 0, 0])
    half = scene.cube_edge_m / 2
    objects = [
        BoxObject(
            name="cube",
            size=[half, half, half],
            rgba=[0.85, 0.1, 0.1, 1],
            density=scene.cube_density_kg_m3,
            friction=None if scene.cube_friction is None else list(scene.cube_friction),
        )
    ]
    if scene.obstacle is not None:
        bx, by, bz = (s / 2 for s in scene.obstacle.size_m)
        objects.append(
            BoxObject(name="bar", size=[bx, by, bz], rgba=[0.1, 0.2, 0.9, 1], joints=None)
        )
    task = ManipulationTask(mujoco_arena=arena, mujoco_robots=[robot], mujoco_objects=objects)
    geoms = gripper.important_geoms
    pads = {
        GeomClass.PAD_LEFT: geoms["left_fingerpad"][0],
        GeomClass.PAD_RIGHT: geoms["right_fingerpad"][0],
    }
    return task.get_xml(), pads


ARENA_BYTES = 64 * 1024 * 1024
"""``MjData`` arena per env (contacts, constraints, the solver's scratch)."""


def _edit_spec(mj_spec: mujoco.MjSpec, spec: TaskSpec) -> None:
    control = spec.control
    mj_spec.nconmax = -1
    mj_spec.njmax = -1
    mj_spec.memory = ARENA_BYTES
    for sensor in list(mj_spec.sensors):
        mj_spec.delete(sensor)
    for geom in mj_spec.geoms:
        if geom.name in ("cube_g0", "table_collision"):
            geom.solref = list(spec.scene.contact_solref)
    for body in mj_spec.bodies:
        if body.name.startswith(ROBOT_BODY_PREFIXES):
            body.gravcomp = 1.0
    arm = [a for a in mj_spec.actuators if a.name.startswith(ARM_ACTUATOR_PREFIX)]
    if len(arm) != len(ARM_JOINTS):
        raise RuntimeError(f"expected {len(ARM_JOINTS)} arm actuators, found {len(arm)}")
    for actuator, kp in zip(arm, control.arm_kp, strict=True):
        force_limit = float(actuator.ctrlrange[1])  # robosuite's motor torque limit (Nm)
        actuator.set_to_position(kp=kp, kv=0.0, timeconst=control.arm_filter_timeconst_s)
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-force_limit, force_limit]
    if spec.scene.human is not None:
        _add_human_proxy(mj_spec, spec)


def _add_human_proxy(mj_spec: mujoco.MjSpec, spec: TaskSpec) -> None:
    """Forearm and hand capsules along the body's z axis; the hand's centre is the body origin."""
    human = spec.scene.human
    assert human is not None
    for geom in mj_spec.geoms:
        if geom.name.startswith(("robot0_", "gripper0_")) and (geom.contype or geom.conaffinity):
            geom.conaffinity = geom.conaffinity | HUMAN_COLLISION_BIT
    body = mj_spec.worldbody.add_body(name=HUMAN_BODY, mocap=True, pos=[0.0, 0.0, 3.0])
    forearm_z = -(human.hand_length_m / 2 + human.hand_radius_m + human.forearm_length_m / 2)
    for name, radius, length, z in (
        (HUMAN_HAND_GEOM, human.hand_radius_m, human.hand_length_m, 0.0),
        (HUMAN_FOREARM_GEOM, human.forearm_radius_m, human.forearm_length_m, forearm_z),
    ):
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[radius, length / 2, 0.0],
            pos=[0.0, 0.0, z],
            rgba=list(SKIN_RGBA),
            contype=HUMAN_COLLISION_BIT,
            conaffinity=0,
        )


def build_scene(spec: TaskSpec) -> tuple[mujoco.MjModel, SceneIndex]:
    """Compile the task's model once; per-episode changes are writes into model/data."""
    if spec.scene.gripper not in GRIPPERS:
        raise ValueError(f"unknown gripper {spec.scene.gripper!r}; valid: {', '.join(GRIPPERS)}")
    xml, pad_geoms = _robosuite_xml(spec)
    mj_spec = mujoco.MjSpec.from_string(xml)
    mj_spec.option.timestep = spec.sim.physics_timestep_s
    _edit_spec(mj_spec, spec)
    model = mj_spec.compile()
    # Off: MuJoCo then skips clearing its per-node "active" flags (one byte per BVH node, for
    # drawing the BVHs that collided; 340k nodes in robosuite's meshes) in every physics step.
    # Drawing only: contacts and dynamics are the same bit for bit, and steps take 10-20 % less.
    model.vis.global_.bvactive = 0

    def body(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)

    def geom(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)

    def joint(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)

    arm_joint_ids = np.array([joint(n) for n in ARM_JOINTS])
    arm_dof_adr = model.jnt_dofadr[arm_joint_ids].copy()
    arm_qpos_adr = model.jnt_qposadr[arm_joint_ids].copy()
    _set_servo_damping(model, arm_qpos_adr, arm_dof_adr, spec)
    tcp_site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, TCP_SITE)
    cube_joint = model.body_jntadr[body(CUBE_BODY)]
    table_body = body(TABLE_BODY)
    table_geom = geom("table_collision")
    has_human = spec.scene.human is not None
    geom_class = classify_geoms(
        model,
        pad_geoms=pad_geoms,
        named_geoms={
            HUMAN_HAND_GEOM: GeomClass.HUMAN_HAND,
            HUMAN_FOREARM_GEOM: GeomClass.HUMAN_FOREARM,
        },
        gripper_prefix="gripper0_",
        arm_prefix="robot0_",
        object_bodies={CUBE_BODY: GeomClass.CUBE, OBSTACLE_BODY: GeomClass.OBSTACLE},
        workcell_prefixes=WORKCELL_BODY_PREFIXES,
    )
    table_top = float(model.body_pos[table_body][2] + model.geom_size[table_geom][2])
    ik_model = arm_chain_model(
        mj_spec, model, root_body=ROBOT_ROOT_BODY, arm_joints=ARM_JOINTS, site=TCP_SITE
    )
    index = SceneIndex(
        arm_qpos_adr=arm_qpos_adr,
        arm_dof_adr=arm_dof_adr,
        arm_actuators=np.array(
            [
                mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{ARM_ACTUATOR_PREFIX}{i}")
                for i in range(1, 7)
            ]
        ),
        gripper_actuators=np.array(
            [i for i in range(model.nu) if model.actuator(i).name.startswith("gripper0_")]
        ),
        gripper=GRIPPERS[spec.scene.gripper],
        tcp_site=tcp_site,
        cube_body=body(CUBE_BODY),
        cube_qpos_adr=int(model.jnt_qposadr[cube_joint]),
        cube_dof_adr=int(model.jnt_dofadr[cube_joint]),
        obstacle_body=body(OBSTACLE_BODY) if spec.scene.obstacle is not None else -1,
        table_top_z_m=table_top,
        nominal_table_top_z_m=table_top - spec.scene.table_raise_m,
        table_center_xy_m=model.body_pos[table_body][:2].copy(),
        geom_class=geom_class,
        pad_geoms=(
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, pad_geoms[GeomClass.PAD_LEFT]),
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, pad_geoms[GeomClass.PAD_RIGHT]),
        ),
        init_arm_qpos=UR5E_HOME_QPOS.copy(),
        ik_model=ik_model,
        ik_site=mujoco.mj_name2id(ik_model, mujoco.mjtObj.mjOBJ_SITE, TCP_SITE),
        human_mocap=int(model.body_mocapid[body(HUMAN_BODY)]) if has_human else -1,
        human_geoms=(geom(HUMAN_HAND_GEOM), geom(HUMAN_FOREARM_GEOM)) if has_human else (),
        robot_geoms=tuple(int(g) for g in np.flatnonzero(np.isin(geom_class, ROBOT_CLASSES))),
    )
    log.debug("built %s: nbody=%d ngeom=%d", spec.id, model.nbody, model.ngeom)
    return model, index


def _set_servo_damping(
    model: mujoco.MjModel, qpos_adr: np.ndarray, dof_adr: np.ndarray, spec: TaskSpec
) -> None:
    """Damp each arm servo to ``arm_damping_ratio`` of critical at the home pose.

    Joint damping is integrated implicitly by MuJoCo, so it stays stable at high servo gains,
    where an explicit actuator ``kv`` would not.
    """
    data = mujoco.MjData(model)
    data.qpos[qpos_adr] = UR5E_HOME_QPOS
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, mass, data.qM)
    inertia = mass[dof_adr, dof_adr] + model.dof_armature[dof_adr]
    kp = np.asarray(spec.control.arm_kp)
    model.dof_damping[dof_adr] = 2.0 * spec.control.arm_damping_ratio * np.sqrt(kp * inertia)

"""The simulated workcell: a UR5 with a parallel-jaw gripper on a table, a task's objects (the cube
and the open box by default; :data:`genlfd.sim.workcell.BODIES`), a few flat distractors and an
overhead camera (PyBullet, headless by default).

World frame: the robot base at the origin on the table top (z = 0), x away from the robot.
Settings (friction, gear constraint, motor gains, solver iterations) follow measurements of a
prototype, see the project notes; each is named below.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from typing import Sequence

import numpy as np

from genlfd.errors import GenlfdError, InvalidInput
from genlfd.observation import Observation
from genlfd.sim import assets, workcell
from genlfd.sim.camera import depth_buffer_to_metres, opengl_to_camera
from genlfd.sim.distractors import DISTRACTORS, card_geometry, half_extents
# The workcell's geometry, here too for the modules that import it from the scene.
from genlfd.sim.workcell import (BOX_FLOOR, BOX_HEIGHT, BOX_INNER, BOX_WALL, CAMERA_EYE, CAMERA_FAR,  # noqa: F401
                                 CAMERA_FOV_DEG, CAMERA_NEAR, CAMERA_TARGET, CAMERA_UP, CUBE_MASS, CUBE_SIZE,
                                 ObjectPose)

TIME_STEP = 1.0 / 240.0
SOLVER_ITERATIONS = 50

CONTACT_FRICTION = 1.0
SPINNING_FRICTION = 0.002

# Image size and texture variant chosen by ``genlfd experiment sim-camera`` (docs/simulator.md):
# the cheapest setting at which every task object keeps its matched keypoint frames with margin.
# Over 3 training seeds x 50 test scenes: >= 13 frames found per object, >= 4 with a third of its
# top face covered (goal 3 and 2); 800x600 kept only 2 covered, no 640x480 texture met the goal.
DEFAULT_IMAGE_SIZE = (960, 720)
DEFAULT_TEXTURES = "fine-blobs"
# The occluding card of :meth:`Scene.cover`: this far above the covered face, this thick (metres).
CARD_GAP = 0.0025
CARD_THICKNESS = 0.0005
# Where distractors a scene does not use wait: off the table, behind the robot, out of view.
_PARKING = (-1.5, 0.0, 0.0)

# A "pointing down" arm posture IK starts from; home is the TCP pose reached from it.
_SEED_JOINTS = (0.0, -1.9, 1.9, -1.57, -1.57, 0.0)
HOME_POSITION = (0.30, 0.0, 0.40)
HOME_YAW = -math.pi / 2


@contextlib.contextmanager
def _quiet_stdout():
    """Silence the C library's prints on file descriptor 1, so ``--json`` output stays clean."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):  # no real stdout (embedded): nothing to silence
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        try:  # flush the C library's buffer while it still points at /dev/null
            import ctypes

            ctypes.CDLL(None).fflush(None)
        except (OSError, AttributeError):
            pass
        os.dup2(saved, 1)
        os.close(saved)


class Scene:
    """The workcell. One PyBullet world per instance (``gui=True`` opens a window).

    Parameters
    ----------
    gui : bool
        Show the PyBullet GUI instead of running headless.
    image_size : (int, int)
        Camera image (width, height) in pixels.
    texture_seed : int
        Seed of the procedural textures of table, objects, distractors and card (fixed per
        workcell, so the objects look the same in every scene, as real objects do).
    textures : str
        Texture variant, a key of :data:`genlfd.sim.assets.TEXTURE_VARIANTS`.

    objects : sequence of str
        The task objects to build (keys of :data:`genlfd.sim.workcell.BODIES`; a task's
        ``Task.bodies``); the default is pick-and-place's cube and box.

    Attributes
    ----------
    objects : dict of str to int
        Body id of every object: the task objects and the distractors.
    task_objects : dict of str to int
        Body ids of the task objects alone.
    fixtures : set of str
        The task objects that never move (containers, the book, obstacles, the hand): the robot
        must not touch them.
    distractors : dict of str to int
        Body ids of the distractors alone (:data:`genlfd.sim.distractors.DISTRACTORS`).
    """

    def __init__(self, gui: bool = False, image_size: tuple[int, int] = DEFAULT_IMAGE_SIZE, texture_seed: int = 7,
                 textures: str = DEFAULT_TEXTURES, objects: Sequence[str] = ("cube", "box")):
        self.width, self.height = (int(image_size[0]), int(image_size[1]))
        if self.width < 16 or self.height < 16:
            raise InvalidInput(f"image_size must be at least 16 x 16 pixels, got {image_size}")
        if textures not in assets.TEXTURE_VARIANTS:
            raise InvalidInput(f"texture variant must be one of {sorted(assets.TEXTURE_VARIANTS)}, got {textures!r}")
        with _quiet_stdout():  # pybullet prints its build time and argv on stdout (C level)
            import pybullet as p
            from pybullet_utils.bullet_client import BulletClient

            self.p = p
            self.client = BulletClient(connection_mode=p.GUI if gui else p.DIRECT)
        self.textures = textures
        self._texture_seed = int(texture_seed)
        self._object_names = tuple(dict.fromkeys(objects))
        self._build()

    def _build(self) -> None:
        """Make the world: physics settings, textures, table, robot, objects, camera, the arm at home."""
        c = self.client
        c.setGravity(0, 0, -9.81)
        c.setTimeStep(TIME_STEP)
        c.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS, numSubSteps=0)
        self._textures = {part: c.loadTexture(str(assets.part_texture(part, self._texture_seed, self.textures)))
                          for part in assets.PART_LOOKS}
        self.table = self._make_table()
        self._load_robot()
        self.task_objects = {name: self._make_body(name) for name in self._object_names}
        self.fixtures = {name for name in self.task_objects if workcell.body(name).mass == 0}
        self.distractors = self._make_distractors()
        self.objects = {**self.task_objects, **self.distractors}
        self._shapes: dict[str, tuple] = {}  # postures other than the default, by object
        self._cards: list[int] = []
        self._view = c.computeViewMatrix(CAMERA_EYE, CAMERA_TARGET, CAMERA_UP)
        self._proj = c.computeProjectionMatrixFOV(CAMERA_FOV_DEG, self.width / self.height, CAMERA_NEAR, CAMERA_FAR)
        self.camera = opengl_to_camera(self._view, self._proj, self.width, self.height)
        self.home_joints = self._solve_home()
        self.reset_robot()

    def rebuild(self) -> None:
        """Make the world anew, as a new Scene would (the same body ids). What happened before
        leaves no trace (Bullet keeps contact and solver caches that a state restore does not
        clear), so an episode started after a rebuild does not depend on earlier ones: a
        parallel evaluation equals a serial one."""
        self.client.resetSimulation()
        self._build()

    # ----------------------------------------------------------------------------------------------
    # construction
    def _make_table(self) -> int:
        c = self.client
        half = (0.7, 0.8, 0.025)
        col = c.createCollisionShape(c.GEOM_BOX, halfExtents=half)
        vis = c.createVisualShape(
            c.GEOM_MESH, fileName=str(assets.pybullet_data_file("cube.obj")), meshScale=[2 * h for h in half]
        )
        body = c.createMultiBody(0, col, vis, basePosition=(0.35, 0.0, -half[2]))
        c.changeVisualShape(body, -1, textureUniqueId=self._textures["table"], rgbaColor=(1, 1, 1, 1))
        c.changeDynamics(body, -1, lateralFriction=CONTACT_FRICTION)
        return body

    def _load_robot(self) -> None:
        c = self.client
        self.robot = c.loadURDF(str(assets.ur5_gripper_urdf()), (0, 0, 0), useFixedBase=True)
        names = {c.getJointInfo(self.robot, j)[12].decode(): j for j in range(c.getNumJoints(self.robot))}
        try:
            self.arm_joints = [
                names[n]
                for n in ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link")
            ]
            self.finger_joints = [names["finger_left"], names["finger_right"]]
            self.palm_link = names["palm"]
            self.tcp_link = names["tcp"]
            base_links = [-1, names["base_link"] if "base_link" in names else 0, names["shoulder_link"]]
        except KeyError as error:
            raise GenlfdError(f"the generated UR5 URDF lacks the link {error}; the assets module is out of date") from error
        self.movable_joints = [
            j for j in range(c.getNumJoints(self.robot)) if c.getJointInfo(self.robot, j)[2] != c.JOINT_FIXED
        ]
        self.arm_dof = [self.movable_joints.index(j) for j in self.arm_joints]
        limits = [c.getJointInfo(self.robot, j) for j in self.arm_joints]
        self.arm_forces = [info[10] for info in limits]
        # The base mesh sits a few millimetres inside the table top: a permanent, meaningless contact.
        for link in set(base_links):
            c.setCollisionFilterPair(self.robot, self.table, link, -1, 0)
        for j in self.finger_joints:
            c.changeDynamics(self.robot, j, lateralFriction=CONTACT_FRICTION, frictionAnchor=1)
        # Without the gear the two finger motors let the clamped cube drift along the closing axis.
        gear = c.createConstraint(
            self.robot, self.finger_joints[0], self.robot, self.finger_joints[1], c.JOINT_GEAR, (1, 0, 0), (0, 0, 0), (0, 0, 0)
        )
        c.changeConstraint(gear, gearRatio=-1, erp=0.2, maxForce=100)
        self.finger_links = tuple(self.finger_joints)
        self.gripper_links = (self.palm_link, *self.finger_links, self.tcp_link)

    def _textured_mesh(self, size, offset=(0, 0, 0)) -> int:
        c = self.client
        return c.createVisualShape(
            c.GEOM_MESH, fileName=str(assets.pybullet_data_file("cube.obj")), meshScale=list(size), visualFramePosition=offset
        )

    def _make_body(self, name: str, shape: tuple = ()) -> int:
        """One task object of :data:`~genlfd.sim.workcell.BODIES` (the hand in posture ``shape``),
        built from its boxes."""
        c = self.client
        spec = workcell.hand(shape) if name == "hand" else workcell.body(name)
        halves = [part[0] for part in spec.parts]
        centres = [part[1] for part in spec.parts]
        turns = [c.getQuaternionFromEuler((0, 0, part[2] if len(part) > 2 else 0.0)) for part in spec.parts]
        col = c.createCollisionShapeArray([c.GEOM_BOX] * len(halves), halfExtents=halves,
                                          collisionFramePositions=centres, collisionFrameOrientations=turns)
        mesh = str(assets.pybullet_data_file("cube.obj"))
        vis = c.createVisualShapeArray([c.GEOM_MESH] * len(halves), fileNames=[mesh] * len(halves),
                                       meshScales=[[2 * v for v in h] for h in halves], visualFramePositions=centres,
                                       visualFrameOrientations=turns)
        body = c.createMultiBody(spec.mass, col, vis, basePosition=(_PARKING[0], _PARKING[1], spec.base_z))
        c.changeVisualShape(body, -1, textureUniqueId=self._textures[spec.look], rgbaColor=(1, 1, 1, 1))
        if spec.mass > 0:
            c.changeDynamics(body, -1, lateralFriction=CONTACT_FRICTION, spinningFriction=SPINNING_FRICTION,
                             frictionAnchor=1)
        else:
            c.changeDynamics(body, -1, lateralFriction=CONTACT_FRICTION)
        return body

    def _make_distractors(self) -> dict[str, int]:
        """One static, textured body per distractor, its origin on the table under its centre."""
        c = self.client
        bodies = {}
        for name, size in DISTRACTORS.items():
            half = [v / 2 for v in size]
            col = c.createCollisionShape(c.GEOM_BOX, halfExtents=half, collisionFramePosition=(0, 0, half[2]))
            body = c.createMultiBody(0, col, self._textured_mesh(size, (0, 0, half[2])), basePosition=_PARKING)
            c.changeVisualShape(body, -1, textureUniqueId=self._textures[name], rgbaColor=(1, 1, 1, 1))
            bodies[name] = body
        return bodies

    def _solve_home(self) -> list[float]:
        c = self.client
        for j, q in zip(self.arm_joints, _SEED_JOINTS):
            c.resetJointState(self.robot, j, q)
        orn = c.getQuaternionFromEuler((math.pi, 0.0, HOME_YAW))
        q = None
        for _ in range(20):
            q = c.calculateInverseKinematics(
                self.robot, self.tcp_link, HOME_POSITION, orn, jointDamping=[0.01] * len(self.movable_joints),
                maxNumIterations=100, residualThreshold=1e-6,
            )
            for j, dof in zip(self.arm_joints, self.arm_dof):
                c.resetJointState(self.robot, j, q[dof])
        return [q[dof] for dof in self.arm_dof]

    # ----------------------------------------------------------------------------------------------
    # state
    def reset_robot(self) -> None:
        """Put the arm at home with the gripper open, motors holding that posture."""
        c = self.client
        for j, q in zip(self.arm_joints, self.home_joints):
            c.resetJointState(self.robot, j, q)
        for j in self.finger_joints:
            c.resetJointState(self.robot, j, assets.FINGER_TRAVEL)
        self.command_arm(self.home_joints)
        self.command_gripper(closed=False)

    def command_arm(self, joints) -> None:
        c = self.client
        c.setJointMotorControlArray(
            self.robot, self.arm_joints, c.POSITION_CONTROL, targetPositions=list(joints), forces=self.arm_forces,
            positionGains=[0.3] * 6, velocityGains=[1.0] * 6,
        )

    def command_gripper(self, closed: bool) -> None:
        c = self.client
        target = 0.0 if closed else assets.FINGER_TRAVEL
        for j in self.finger_joints:
            c.setJointMotorControl2(self.robot, j, c.POSITION_CONTROL, targetPosition=target, force=40, maxVelocity=0.2)

    def place(self, poses: dict[str, ObjectPose]) -> None:
        """Reset the arm and put each named object at its pose, at rest on the table.

        Objects not named are parked out of view; cards laid by :meth:`cover` are removed.
        """
        c = self.client
        unknown = set(poses) - set(self.objects)
        if unknown:
            raise InvalidInput(f"unknown object(s) {sorted(unknown)}; the scene has {sorted(self.objects)}")
        for card in self._cards:
            c.removeBody(card)
        self._cards = []
        self.reset_robot()
        for k, (name, body) in enumerate(self.distractors.items()):
            if name not in poses:
                park = (_PARKING[0] - 0.3 * k, *_PARKING[1:])
                c.resetBasePositionAndOrientation(body, park, (0, 0, 0, 1))
        for k, (name, body) in enumerate(self.task_objects.items()):
            if name not in poses:
                park = (_PARKING[0] - 0.3 * k, _PARKING[1] + 1.0, workcell.body(name).base_z)
                c.resetBasePositionAndOrientation(body, park, (0, 0, 0, 1))
        for name, pose in poses.items():
            if pose.shape != self._shapes.get(name, ()):  # an object in another posture: made anew
                c.removeBody(self.task_objects[name])
                self.task_objects[name] = self._make_body(name, pose.shape)
                self.objects[name] = self.task_objects[name]
                self._shapes[name] = pose.shape
            z = workcell.body(name).base_z if name in self.task_objects else 0.0
            body = self.objects[name]
            c.resetBasePositionAndOrientation(body, (pose.x, pose.y, z), c.getQuaternionFromEuler((0, 0, pose.yaw)))
            c.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0))

    def cover(self, name: str, fraction: float = 1.0 / 3.0, side: float = 0.0) -> int:
        """Lay a thin textured card over part of an object's top face; returns the card's body id.

        The card is visual only (it has no collision shape, so nothing touches it), lies
        :data:`CARD_GAP` above the face and hides ``fraction`` of the face's area from the side
        ``side`` points to (radians in the object's frame; 0 = its +x side). It stays where it is
        laid until the next :meth:`place`.

        Raises
        ------
        InvalidInput
            Unknown object, fraction outside (0, 1], non-finite side.
        """
        c = self.client
        top = self.object_top_height(name)
        (cx, cy), (depth, width) = card_geometry(*half_extents(name), float(fraction), float(side))
        centre, yaw = self.object_pose(name)
        cos, sin = math.cos(yaw), math.sin(yaw)
        position = (centre[0] + cos * cx - sin * cy, centre[1] + sin * cx + cos * cy, top + CARD_GAP + CARD_THICKNESS / 2)
        vis = self._textured_mesh((depth, width, CARD_THICKNESS))
        card = c.createMultiBody(0, -1, vis, basePosition=position,
                                 baseOrientation=c.getQuaternionFromEuler((0, 0, yaw + side)))
        c.changeVisualShape(card, -1, textureUniqueId=self._textures["card"], rgbaColor=(1, 1, 1, 1))
        self._cards.append(card)
        return card

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.client.stepSimulation()

    def _body(self, name: str) -> int:
        try:
            return self.objects[name]
        except KeyError:
            raise InvalidInput(f"unknown object {name!r}; the scene has {sorted(self.objects)}") from None

    def object_pose(self, name: str) -> tuple[np.ndarray, float]:
        """Base position (3,) in metres and yaw (radians) of a named object (a movable task object's
        base is its centre; the fixtures' and the distractors' lie on the table under their centres)."""
        pos, orn = self.client.getBasePositionAndOrientation(self._body(name))
        return np.array(pos), float(self.client.getEulerFromQuaternion(orn)[2])

    def object_top_height(self, name: str) -> float:
        """Height of the object's top face (a container: its rim) above the table when upright, metres."""
        self._body(name)
        if name in DISTRACTORS:
            return DISTRACTORS[name][2]
        return workcell.body(name).top

    def tcp_position(self) -> np.ndarray:
        state = self.client.getLinkState(self.robot, self.tcp_link, computeForwardKinematics=True)
        return np.array(state[4])

    def joint_positions(self) -> list[float]:
        """Positions of every movable joint (arm and fingers), in PyBullet's IK order."""
        return [self.client.getJointState(self.robot, j)[0] for j in self.movable_joints]

    def finger_contacts(self, body: int) -> tuple[bool, bool]:
        c = self.client
        return tuple(bool(c.getContactPoints(self.robot, body, linkIndexA=f)) for f in self.finger_links)

    def observe(self, segmentation: bool = False):
        """Render the overhead camera: an :class:`Observation` (and the segmentation mask if asked)."""
        c = self.client
        flags = 0 if segmentation else c.ER_NO_SEGMENTATION_MASK
        _, _, rgba, depth, seg = c.getCameraImage(
            self.width, self.height, self._view, self._proj, renderer=c.ER_TINY_RENDERER, flags=flags
        )
        rgb = np.asarray(rgba, np.uint8).reshape(self.height, self.width, 4)[:, :, :3].copy()
        depth = depth_buffer_to_metres(np.asarray(depth, np.float32).reshape(self.height, self.width), CAMERA_NEAR, CAMERA_FAR)
        obs = Observation(rgb=rgb, depth=depth.astype(np.float32), camera=self.camera)
        if segmentation:
            return obs, np.asarray(seg, np.int32).reshape(self.height, self.width)
        return obs

    def close(self) -> None:
        try:
            self.client.disconnect()
        except Exception:  # already disconnected
            pass

    def __enter__(self) -> "Scene":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

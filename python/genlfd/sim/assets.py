"""Files the workcell needs, generated at run time: the UR5 + gripper URDF and the object textures.

Nothing here is copied from another package into the repository. The UR5 comes from the
``example-robot-data`` wheel (its ``package://`` mesh paths are rewritten to absolute paths, because
PyBullet only searches upwards from the URDF's own folder); the gripper is ours; textures are drawn
from a seed with OpenCV.
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from pathlib import Path

import numpy as np

from genlfd._atomic import atomic_write
from genlfd.errors import GenlfdError, InvalidInput

# Gripper geometry (metres). The fingers slide along tool0's x-axis, each from 0 (closed) to
# FINGER_TRAVEL, so the gap between them is 0 to 2 * FINGER_TRAVEL.
PALM_SIZE = (0.14, 0.04, 0.02)
FINGER_SIZE = (0.01, 0.025, 0.06)
FINGER_TRAVEL = 0.045
# The IK target ("tcp") sits in the fingertip plane, below tool0.
TCP_OFFSET = PALM_SIZE[2] + FINGER_SIZE[2]

_GRIPPER_URDF = """
  <link name="palm">
    <inertial><origin xyz="0 0 {palm_z}"/><mass value="0.3"/>
      <inertia ixx="{palm_ixx}" ixy="0" ixz="0" iyy="{palm_iyy}" iyz="0" izz="{palm_izz}"/></inertial>
    <visual><origin xyz="0 0 {palm_z}"/><geometry><box size="{palm_size}"/></geometry>
      <material name="palm_grey"><color rgba="0.25 0.25 0.28 1"/></material></visual>
    <collision><origin xyz="0 0 {palm_z}"/><geometry><box size="{palm_size}"/></geometry></collision>
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="tool0"/><child link="palm"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
{fingers}
  <link name="tcp">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="tool0"/><child link="tcp"/><origin xyz="0 0 {tcp_z}" rpy="0 0 0"/>
  </joint>
"""

_FINGER_URDF = """
  <link name="finger_{side}">
    <inertial><origin xyz="{cx} 0 0"/><mass value="0.05"/>
      <inertia ixx="1.8e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="3.0e-6"/></inertial>
    <visual><origin xyz="{cx} 0 0"/><geometry><box size="{finger_size}"/></geometry>
      <material name="finger_dark"><color rgba="0.12 0.12 0.12 1"/></material></visual>
    <collision><origin xyz="{cx} 0 0"/><geometry><box size="{finger_size}"/></geometry></collision>
  </link>
  <joint name="finger_{side}_joint" type="prismatic">
    <parent link="palm"/><child link="finger_{side}"/>
    <origin xyz="0 0 {finger_z}" rpy="0 0 0"/><axis xyz="{axis} 0 0"/>
    <limit lower="0" upper="{travel}" effort="40" velocity="0.2"/>
  </joint>
"""


def robot_share_dir() -> Path:
    """The ``share`` folder of example-robot-data (parent of ``example-robot-data/robots``)."""
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as error:
        raise GenlfdError("the simulator needs the 'example-robot-data' package: pip install example-robot-data") from error
    share = Path(str(dist.locate_file("cmeel.prefix/share")))
    if not (share / "example-robot-data" / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf").is_file():
        raise GenlfdError(
            f"example-robot-data is installed but {share}/example-robot-data/robots/ur_description/urdf/"
            "ur5_robot.urdf is missing; reinstall example-robot-data"
        )
    return share


def cache_dir() -> Path:
    """Where generated assets go: ``$GENLFD_CACHE`` or a per-user folder in the temp directory."""
    root = os.environ.get("GENLFD_CACHE") or os.path.join(tempfile.gettempdir(), f"genlfd-cache-{os.getuid()}")
    path = Path(root) / "sim"
    path.mkdir(parents=True, exist_ok=True)
    return path


def ur5_gripper_urdf_text() -> str:
    """The UR5 URDF from example-robot-data with absolute mesh paths and our gripper on tool0."""
    share = robot_share_dir()
    text = (share / "example-robot-data" / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf").read_text()
    text = text.replace("package://", str(share) + "/")
    fmt = lambda v: " ".join(f"{x:g}" for x in v)
    px, py, pz = PALM_SIZE
    fingers = "".join(
        _FINGER_URDF.format(
            side=side,
            cx=f"{sign * FINGER_SIZE[0] / 2:g}",
            axis=sign,
            finger_z=f"{PALM_SIZE[2] + FINGER_SIZE[2] / 2:g}",
            finger_size=fmt(FINGER_SIZE),
            travel=f"{FINGER_TRAVEL:g}",
        )
        for side, sign in (("left", 1), ("right", -1))
    )
    gripper = _GRIPPER_URDF.format(
        palm_z=f"{pz / 2:g}",
        palm_size=fmt(PALM_SIZE),
        palm_ixx=f"{0.3 * (py**2 + pz**2) / 12:.3e}",
        palm_iyy=f"{0.3 * (px**2 + pz**2) / 12:.3e}",
        palm_izz=f"{0.3 * (px**2 + py**2) / 12:.3e}",
        fingers=fingers,
        tcp_z=f"{TCP_OFFSET:g}",
    )
    text, n = re.subn(r"</robot>\s*$", gripper + "</robot>\n", text)
    if n != 1:
        raise GenlfdError("unexpected ur5_robot.urdf layout in example-robot-data: no closing </robot> tag")
    return text


def ur5_gripper_urdf() -> Path:
    """Write (once per content) the combined URDF into the cache folder and return its path."""
    text = ur5_gripper_urdf_text()
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    path = cache_dir() / f"ur5_gripper_{digest}.urdf"
    if not path.is_file():
        atomic_write(path, text.encode())
    return path


def pybullet_data_file(name: str) -> Path:
    """Absolute path of a file shipped in ``pybullet_data``."""
    import pybullet_data

    path = Path(pybullet_data.getDataPath()) / name
    if not path.is_file():
        raise GenlfdError(f"pybullet_data has no {name!r}; reinstall pybullet")
    return path


def texture_image(
    seed: int, size: int = 256, base: tuple[int, int, int] = (200, 200, 200), n_shapes: int = 40, noise: float = 6.0,
    style: str = "mixed", shape_size: tuple[float, float] = (1 / 12, 1 / 4),
) -> np.ndarray:
    """A seeded texture rich in corners and blobs (keypoints), as an RGB uint8 array (size, size, 3).

    ``style="mixed"``: random filled and outlined rectangles, circles, triangles and lines of
    saturated colours over a tinted base with mild noise. ``style="blobs"``: filled, anti-aliased,
    turned rectangles, circles and triangles only, each ``shape_size`` (fractions of the side)
    across. No rotational symmetry either way, so keypoint angles are well defined.
    """
    if style == "blobs":
        return _blob_texture(seed, size, base, n_shapes, noise, shape_size)
    if style != "mixed":
        raise InvalidInput(f"texture style must be 'mixed' or 'blobs', got {style!r}")
    import cv2

    rng = np.random.default_rng(seed)
    img = np.empty((size, size, 3), np.uint8)
    img[:] = base
    grain = rng.normal(0.0, noise, (size // 8, size // 8, 3))
    img = np.clip(img + cv2.resize(grain, (size, size), interpolation=cv2.INTER_CUBIC), 0, 255).astype(np.uint8)
    for _ in range(n_shapes):
        colour = tuple(int(c) for c in rng.integers(0, 256, 3))
        kind = rng.integers(0, 4)
        thick = -1 if rng.random() < 0.6 else int(rng.integers(2, 6))
        p = rng.integers(0, size, 2)
        s = int(rng.integers(size // 12, size // 4))
        if kind == 0:
            cv2.rectangle(img, (int(p[0]), int(p[1])), (int(p[0] + s), int(p[1] + s * rng.uniform(0.4, 1.5))), colour, thick)
        elif kind == 1:
            cv2.circle(img, (int(p[0]), int(p[1])), s // 2, colour, thick)
        elif kind == 2:
            pts = (p + rng.integers(-s, s, (3, 2))).astype(np.int32)
            cv2.fillPoly(img, [pts], colour) if thick < 0 else cv2.polylines(img, [pts], True, colour, thick)
        else:
            q = p + rng.integers(-2 * s, 2 * s, 2)
            cv2.line(img, (int(p[0]), int(p[1])), (int(q[0]), int(q[1])), colour, int(rng.integers(2, 5)))
    return img


def _blob_texture(seed, size, base, n_shapes, noise, shape_size) -> np.ndarray:
    """Filled shapes only. TinyRenderer samples a texture at the nearest texel, so thin lines and
    outlines alias into speckles that change with every pose; filled shapes a few rendered pixels
    across keep their keypoints from scene to scene."""
    import cv2

    rng = np.random.default_rng(seed)
    img = np.empty((size, size, 3), np.uint8)
    img[:] = base
    if noise > 0:
        grain = rng.normal(0.0, noise, (size // 8, size // 8, 3))
        img = np.clip(img + cv2.resize(grain, (size, size), interpolation=cv2.INTER_CUBIC), 0, 255).astype(np.uint8)
    low, high = max(2, int(size * shape_size[0])), max(3, int(size * shape_size[1]))
    for _ in range(n_shapes):
        colour = tuple(int(c) for c in rng.integers(0, 256, 3))
        kind = rng.integers(0, 3)
        p = rng.integers(0, size, 2)
        s = int(rng.integers(low, high))
        if kind == 0:
            angle = float(rng.uniform(0, 180))
            rect = ((float(p[0]), float(p[1])), (float(s), float(s * rng.uniform(0.5, 1.5))), angle)
            cv2.fillPoly(img, [cv2.boxPoints(rect).astype(np.int32)], colour, cv2.LINE_AA)
        elif kind == 1:
            cv2.circle(img, (int(p[0]), int(p[1])), s // 2, colour, -1, cv2.LINE_AA)
        else:
            cv2.fillPoly(img, [(p + rng.integers(-s, s, (3, 2))).astype(np.int32)], colour, cv2.LINE_AA)
    return img


def texture_file(name: str, seed: int, **kwargs) -> Path:
    """Write ``texture_image(seed, **kwargs)`` as a PNG in the cache folder (once) and return its path."""
    import cv2

    img = texture_image(seed, **kwargs)
    ok, png = cv2.imencode(".png", img[:, :, ::-1])
    if not ok:  # pragma: no cover
        raise GenlfdError("could not encode a texture as PNG")
    data = png.tobytes()
    path = cache_dir() / f"{name}_{hashlib.sha1(data).hexdigest()[:12]}.png"
    if not path.is_file():
        atomic_write(path, data)
    return path


# The look of every textured part: (seed offset from the workcell's texture seed, base colour RGB).
# Offsets 0-2 keep the table, cube and box of earlier versions; every part has its own seed, so
# no two parts share a pattern (a distractor must not look like the cube).
PART_LOOKS = {
    "table": (0, (150, 140, 120)),
    "cube": (1, (235, 235, 235)),
    "box": (2, (150, 100, 60)),
    "distractor0": (3, (90, 130, 170)),
    "distractor1": (4, (200, 180, 90)),
    "distractor2": (5, (120, 160, 110)),
    "distractor3": (6, (180, 110, 130)),
    "card": (7, (215, 210, 200)),
    "small_board": (8, (40, 120, 70)),  # circuit-board green
    "large_board": (9, (30, 90, 110)),
    "green_bin": (10, (60, 170, 70)),
    "blue_bin": (11, (60, 90, 190)),
    "book": (12, (170, 60, 50)),
    "obstacle": (13, (110, 110, 120)),
    "obstacle2": (14, (120, 100, 90)),
    "hand": (15, (240, 180, 140)),  # skin: plain, found by its colour (genlfd.hands), not by keypoints
}
# Which texture recipe of a variant each part uses: parts of a like size share one.
_RECIPE = {"small_board": "cube", "large_board": "cube", "green_bin": "box", "blue_bin": "box", "book": "box",
           "obstacle": "distractor", "obstacle2": "distractor"}
# How each kind of part is drawn (``texture_image`` keyword arguments; 256 px, the table almost
# plain in every variant so that only objects carry keypoints), by variant. "sparse" and "dense"
# are the earlier mixed shapes (dense: more of them, the note's best); the blob variants draw
# filled shapes only, sized so that they stay a few pixels across on the cube's 5 cm face. The
# choice between them is measured by ``genlfd experiment sim-camera``.
_BLOB = {"style": "blobs", "noise": 0.0}
TEXTURE_VARIANTS = {
    "sparse": {"cube": {"n_shapes": 14}, "box": {"n_shapes": 30}, "distractor": {"n_shapes": 14},
               "card": {"n_shapes": 14}},
    "dense": {"cube": {"n_shapes": 40}, "box": {"n_shapes": 90}, "distractor": {"n_shapes": 40},
              "card": {"n_shapes": 40}},
    "blobs": {"cube": {**_BLOB, "n_shapes": 40, "shape_size": (1 / 10, 1 / 5)},
              "box": {**_BLOB, "n_shapes": 200, "shape_size": (1 / 20, 1 / 8)},
              "distractor": {**_BLOB, "n_shapes": 40, "shape_size": (1 / 10, 1 / 4)},
              "card": {**_BLOB, "n_shapes": 40, "shape_size": (1 / 10, 1 / 4)}},
    "fine-blobs": {"cube": {**_BLOB, "n_shapes": 40, "shape_size": (1 / 12, 1 / 6)},
                   "box": {**_BLOB, "n_shapes": 300, "shape_size": (1 / 24, 1 / 10)},
                   "distractor": {**_BLOB, "n_shapes": 40, "shape_size": (1 / 10, 1 / 4)},
                   "card": {**_BLOB, "n_shapes": 40, "shape_size": (1 / 10, 1 / 4)}},
}


def part_texture(part: str, seed: int, variant: str) -> Path:
    """The texture PNG of one workcell part (see :data:`PART_LOOKS`) for a texture seed and variant.

    Raises
    ------
    InvalidInput
        Unknown part or variant.
    """
    if variant not in TEXTURE_VARIANTS:
        raise InvalidInput(f"texture variant must be one of {sorted(TEXTURE_VARIANTS)}, got {variant!r}")
    if part not in PART_LOOKS:
        raise InvalidInput(f"unknown workcell part {part!r}; textured parts: {sorted(PART_LOOKS)}")
    offset, base = PART_LOOKS[part]
    if part == "table":
        return texture_file(part, seed + offset, base=base, n_shapes=0, noise=2.0)
    if part == "hand":
        return texture_file(part, seed + offset, base=base, n_shapes=0, noise=4.0)
    kind = "distractor" if part.startswith("distractor") else _RECIPE.get(part, part)
    return texture_file(part, seed + offset, base=base, **TEXTURE_VARIANTS[variant][kind])

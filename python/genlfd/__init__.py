"""genlfd: generic learning from demonstration with task-parametrised Gaussian mixture models.

The public API is re-exported here; see the submodules for details. Data flows one way: images
and paths (:mod:`genlfd.demos`) -> frames (:mod:`genlfd.frames_from_images`) -> model
(:class:`TPGMM`, :class:`RingTPGMM`) -> path.
"""

from genlfd import _genlfd

# Errors (mirroring the C++ genlfd::Error hierarchy).
from genlfd.errors import (
    FrameNotFound,
    GenlfdError,
    InvalidInput,
    ModelFormatError,
    NotFittedError,
    NumericalError,
)

# Task parameters and data.
from genlfd.layout import DataLayout
from genlfd.frame import Frame
from genlfd.pose import Pose2
from genlfd.demonstration import Demonstration

# Models and what is computed from them.
from genlfd.gaussian import gaussian_product, gmr, log_density
from genlfd.tpgmm import TPGMM
from genlfd.rings import RingTPGMM
from genlfd.relevance import RelevantFrameSearch, SubsetReproducer, choose_n_relevant, reproduce_subset
from genlfd import metrics
from genlfd.anchor import orientation_free_anchor
from genlfd.orientation import choose_orientations
from genlfd.smoothness import Smoothness, estimate_smoothness, smooth_path

# Cameras and demonstration folders (I/O).
from genlfd.camera import Camera
from genlfd.demos import DemoFolderWriter, DemonstrationSet, load_demonstrations

# What `genlfd train` writes: a model plus how to find each of its frames in a new scene.
from genlfd.task_model import TaskModel

# What a robot sees of a scene: the test-time policy's one input.
from genlfd.observation import Observation

__version__ = "0.1.0"

__all__ = [
    "Camera",
    "DataLayout",
    "DemoFolderWriter",
    "Demonstration",
    "DemonstrationSet",
    "Frame",
    "FrameNotFound",
    "GenlfdError",
    "InvalidInput",
    "ModelFormatError",
    "NotFittedError",
    "NumericalError",
    "Observation",
    "Pose2",
    "RelevantFrameSearch",
    "RingTPGMM",
    "Smoothness",
    "SubsetReproducer",
    "TPGMM",
    "TaskModel",
    "__version__",
    "choose_n_relevant",
    "choose_orientations",
    "estimate_smoothness",
    "gaussian_product",
    "gmr",
    "load_demonstrations",
    "log_density",
    "metrics",
    "orientation_free_anchor",
    "reproduce_subset",
    "smooth_path",
]

# Image frames and hands need genlfd::vision (OpenCV), which a build may leave out
# (GENLFD_BUILD_VISION=OFF); the compiled module then has no `vision` submodule.
_WITH_VISION = hasattr(_genlfd, "vision")
if _WITH_VISION:
    from genlfd.frames_from_images import CandidateFrames, FrameGroups, Localisation, Localiser, check_consistency
    from genlfd.hands import SkinHandDetector, hand_frame, hand_frames

    __all__ = sorted([
        *__all__,
        "CandidateFrames",
        "FrameGroups",
        "Localisation",
        "Localiser",
        "SkinHandDetector",
        "check_consistency",
        "hand_frame",
        "hand_frames",
    ])

"""Candidate frames: keypoints found in every demonstration image (GENLFD.md 1)."""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from genlfd import _genlfd
from genlfd.camera import Camera
from genlfd.errors import InvalidInput

_vision = _genlfd.vision
_M, _G = _vision.MATCH_DEFAULTS, _vision.GROUP_DEFAULTS  # the core's option defaults (matching.hpp, groups.hpp)

DETECTORS = ("sift", "orb", "akaze")


def set_num_threads(n: int) -> None:
    """Threads OpenCV may use (SIFT is parallel inside OpenCV); ``0`` = OpenCV's default."""
    _vision.set_num_threads(int(n))


def check_image(image: Any, what: str) -> np.ndarray:
    arr = np.asarray(image)
    if arr.dtype != np.uint8:
        raise InvalidInput(f"{what} must be a uint8 image (as cv2.imread gives), got dtype {arr.dtype}")
    if arr.ndim not in (2, 3) or arr.size == 0:
        raise InvalidInput(f"{what} must be a non-empty (H, W) or (H, W, C) array, got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def detect_keypoints(image: Any, detector: str = "sift", max_keypoints: int = 0):
    """Keypoints of one image (C++ ``genlfd::vision::Keypoints``).

    Returns an object with ``pixels`` (n, 2) 0-based (column, row), ``angles_deg`` (n) in
    OpenCV's sense, ``responses`` (n), ``sizes`` (n) and ``descriptors`` (n, D).
    """
    return _vision.KeypointDetector(detector, int(max_keypoints)).detect(check_image(image, "image"))


class CandidateFrames:
    """Keypoint frames present in all M images, with their world poses.

    Build with :meth:`from_images` or :meth:`from_demonstrations`.

    Attributes
    ----------
    pixels : ndarray, shape (M, n, 2)
        Keypoint positions, 0-based (column, row) pixels.
    keypoint_angles_deg : ndarray, shape (M, n)
        OpenCV keypoint angles (degrees, clockwise on screen).
    seen : ndarray, shape (M, n) bool
        Frame i is seen in image m (always, unless ``max_missing`` allowed partly seen frames;
        where not, its pixels, angles, responses and positions are NaN).
    complete : ndarray, shape (n,) bool
        Seen in every image. The complete frames come first.
    positions : ndarray, shape (M, n, 2)
        Frame origins on the work plane, world metres.
    angles : ndarray, shape (M, n)
        Frame yaws in the world (radians), the camera's convention.
    responses : ndarray, shape (M, n)
        Detector responses; ``mean_responses`` (n) is their mean over the images each is seen in.
    matches_per_image : list of int
        Reference keypoints matched (ratio + mutual) in each image, before the all-images rule.
    keypoints_per_image : list of int
    camera : Camera
    detector : str
    """

    def __init__(self, cpp: Any, camera: Camera, detector: str, max_keypoints: int, z: Optional[float]):
        self._cpp = cpp
        self.camera = camera
        self.detector = detector
        self.max_keypoints = max_keypoints
        self.z = camera.plane_z if z is None else float(z)
        M, n = cpp.n_images, cpp.n_frames
        self.pixels = np.stack([np.asarray(p).reshape(n, 2) for p in cpp.pixels]) if M else np.zeros((0, 0, 2))
        self.keypoint_angles_deg = np.asarray(cpp.angles_deg).reshape(M, n)
        self.responses = np.asarray(cpp.responses).reshape(M, n)
        self.mean_responses = np.asarray(cpp.mean_responses()).reshape(-1)
        self.matches_per_image = list(cpp.matches_per_image)
        self.keypoints_per_image = list(cpp.keypoints_per_image)
        self.seen = np.asarray(cpp.keypoint_index).reshape(M, n) >= 0
        self.complete = self.seen.all(axis=0) if M else np.zeros(0, bool)
        self.positions = np.full((M, n, 2), np.nan)
        self.angles = np.full((M, n), np.nan)
        for m in range(M):
            s = self.seen[m]
            if s.any():
                kf = camera.keypoint_frames(self.pixels[m][s], self.keypoint_angles_deg[m][s], z=self.z)
                self.positions[m][s] = kf[:, :2]
                self.angles[m][s] = kf[:, 3]

    @classmethod
    def from_images(cls, images: Sequence[Any], camera: Camera, detector: str = "sift", *, ratio: float = _M["ratio"],
                    mutual: bool = _M["mutual"], cycle_check: bool = _M["cycle_check"],
                    reference: int = _M["reference"], max_missing: int = _M["max_missing"], max_keypoints: int = 0,
                    z: Optional[float] = None, keypoints: Optional[list] = None) -> "CandidateFrames":
        """Detect keypoints in every image and keep those matched in all of them (or in all but
        ``max_missing``).

        Parameters
        ----------
        images : sequence of ndarray, each (H, W) or (H, W, 3) uint8
            The M >= 2 demonstration images, all of the camera's size.
        camera : Camera
            Maps keypoints to world poses on the plane at height ``z``.
        detector : {"sift", "orb", "akaze"}
        ratio : float, default 0.7
            Lowe ratio of the matching (the original's value).
        mutual, cycle_check : bool
            Matching rules 2 and 3 (``genlfd/matching.hpp``).
        reference : int
            Image every other one is matched to.
        max_missing : int, default 0
            Images a frame may be missing from (``genlfd/matching.hpp``, partly seen frames: an
            object at the image's edge in some demonstrations); at most M - 2.
        max_keypoints : int
            Strongest keypoints kept per image, 0 = detector default.
        z : float, optional
            Height of the plane keypoints are mapped to (default the camera's work plane).
        keypoints : list, optional
            Already detected keypoints (one set per image, same detector) to reuse.

        Images larger than the working resolution (``genlfd/working_resolution.hpp``: longer
        side above 1600 px) are detected reduced to 1216 px on their longer side; the keypoints
        that become frames are then re-localised at full resolution. Pixels are always the full
        image's.

        Raises
        ------
        InvalidInput
            Fewer than 2 images, images empty, of different sizes or not the camera's size, an
            image without keypoints, an unknown detector.
        """
        if detector not in DETECTORS:
            raise InvalidInput(f"detector must be one of {list(DETECTORS)}, got {detector!r}")
        images = list(images)
        if len(images) < 2:
            raise InvalidInput(f"need at least 2 images to find frames present in all of them, got {len(images)}")
        arrays = [check_image(im, f"image {m}") for m, im in enumerate(images)]
        shapes = {a.shape[:2] for a in arrays}
        if len(shapes) > 1:
            raise InvalidInput(f"images have different sizes {sorted(shapes)}: use one camera at one resolution")
        h, w = arrays[0].shape[:2]
        if (w, h) != (camera.width, camera.height):
            raise InvalidInput(f"images are {w}x{h} px but the camera is {camera.width}x{camera.height} px")
        det = _vision.KeypointDetector(detector, int(max_keypoints))
        if keypoints is None:
            keypoints = [det.detect(a) for a in arrays]
        cpp = _vision.find_candidate_frames(keypoints, ratio=float(ratio), mutual=bool(mutual),
                                            cycle_check=bool(cycle_check), reference=int(reference),
                                            max_missing=int(max_missing))
        if det.working_resolution(w, h) != (w, h):  # a large photo: the frames' keypoints at full resolution
            cpp, _ = _vision.refine_candidate_frames(cpp, list(keypoints), arrays, det)
        return cls(cpp, camera, detector, int(max_keypoints), z)

    @classmethod
    def from_demonstrations(cls, demonstrations, detector: str = "sift", training_only: bool = True,
                            **kwargs) -> "CandidateFrames":
        """Frames of a :class:`genlfd.DemonstrationSet` (its training demonstrations by default)."""
        ds = demonstrations.training_set() if training_only else demonstrations
        return cls.from_images(ds.images, ds.camera, detector, **kwargs)

    @property
    def core(self):
        """The C++ ``genlfd::vision::CandidateFrames`` (for the task model and the localiser)."""
        return self._cpp

    @property
    def n_images(self) -> int:
        return int(self.pixels.shape[0])

    @property
    def n_frames(self) -> int:
        return int(self.pixels.shape[1])

    @property
    def keypoint_index(self) -> np.ndarray:
        """(M, n) int: index of each frame's keypoint among its image's detected keypoints."""
        return np.asarray(self._cpp.keypoint_index)

    @property
    def descriptors(self) -> list:
        """Per image, (n, D) descriptors of the frames."""
        return list(self._cpp.descriptors)

    def planar_poses(self):
        """The world poses as the C++ ``PlanarPoses`` (x, y, theta each (M, n))."""
        return _vision.PlanarPoses(np.ascontiguousarray(self.positions[..., 0]),
                                   np.ascontiguousarray(self.positions[..., 1]), np.ascontiguousarray(self.angles))

    def group(self, rule: str = "tolerance", *, max_distance_std_m: float = _G["max_distance_std_m"],
              max_angle_std_deg: float = _G["max_angle_std_deg"], eps_start: float = _G["eps_start"],
              eps_step: float = _G["eps_step"], eps_max: float = _G["eps_max"], max_leads: int = _G["max_leads"],
              parallax: bool = True):
        """Group redundant frames (``genlfd/groups.hpp`` states both rules).

        Parameters
        ----------
        rule : {"tolerance", "thesis"}
            ``"tolerance"``: sigma(distance) <= ``max_distance_std_m`` and circular std of the
            relative angle <= ``max_angle_std_deg``. ``"thesis"``: coefficients of variation
            below an epsilon swept from ``eps_start`` by ``eps_step`` to ``eps_max`` until at most
            ``max_leads`` groups remain.
        parallax : bool, default True
            Tolerance rule: the positions lie on the plane at ``z`` (no depth), so frames of one
            object at different heights drift apart by parallax as it moves; such a pair is
            tested again at its fitted relative height (``groups.hpp``, parallax). False when
            the positions came from depth.

        Returns
        -------
        FrameGroups
        """
        from genlfd.frames_from_images.groups import FrameGroups

        if rule not in ("tolerance", "thesis"):
            raise InvalidInput(f"rule must be 'tolerance' or 'thesis', got {rule!r}")
        cpp = _vision.group_frames(self.planar_poses(), np.ascontiguousarray(self.mean_responses), rule=rule,
                                   max_distance_std_m=max_distance_std_m, max_angle_std_deg=max_angle_std_deg,
                                   eps_start=eps_start, eps_step=eps_step, eps_max=eps_max, max_leads=max_leads,
                                   parallax=self._parallax() if parallax else None)
        return FrameGroups(cpp, self)

    def _parallax(self) -> Optional[tuple]:
        """The camera centre over the plane at ``z``: (x, y, height above it); None if not above."""
        x, y, z = (float(v) for v in self.camera.position)
        return (x, y, z - self.z) if z > self.z else None

    def __repr__(self) -> str:
        return (f"CandidateFrames({self.n_frames} frames in {self.n_images} images, detector={self.detector!r}, "
                f"matches_per_image={self.matches_per_image})")

"""Lead frames in a new scene, with partial occlusion (GENLFD.md 9)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Optional

import numpy as np

from genlfd import _genlfd
from genlfd.frames_from_images.candidates import check_image
from genlfd.errors import InvalidInput

_vision = _genlfd.vision
_L = _vision.LocaliserOptions()


@dataclass
class Localisation:
    """Where the lead frames are in one scene.

    Attributes
    ----------
    groups : ndarray (k,) int
        Group ids localised (in the order asked).
    leads : ndarray (k,) int
        Their lead frame ids.
    poses : ndarray (k, 3)
        Lead poses in the world: x, y (metres), yaw (radians).
    pixels : ndarray (k, 2)
        The lead origins projected into the image (0-based column, row).
    seen : ndarray (k,) bool
        The lead's own keypoint was matched and agrees with the fit.
    inferred : ndarray (k,) bool
        ``~seen``: the pose came from other members of the group and the stored offsets.
    inliers : list of ndarray
        Frame ids of the members each fit used.
    scene_keypoints : list of ndarray
        Their keypoint indices in the scene.
    """

    groups: np.ndarray
    leads: np.ndarray
    poses: np.ndarray
    pixels: np.ndarray
    seen: np.ndarray
    inliers: list = field(default_factory=list)
    scene_keypoints: list = field(default_factory=list)
    keypoints: Any = None

    @property
    def inferred(self) -> np.ndarray:
        return ~self.seen

    def task_parameters(self) -> list:
        """The leads as :class:`genlfd.Frame` objects, in :attr:`groups` order."""
        from genlfd.frame import Frame

        return [Frame.planar(float(x), float(y), float(a)) for x, y, a in self.poses]


class Localiser:
    """Finds the lead frames of chosen groups in new images.

    Parameters
    ----------
    groups : FrameGroups
        Groups of the demonstrations' frames (they carry the frames, descriptors and camera).
    group_ids : iterable of int, optional
        Groups to localise (the relevant ones); default all.
    ratio : float, default 0.6
        Lowe ratio per demonstration image (the original's test-time value).
    max_members_per_group : int, default 20
        Strongest members per group matched (0 = all); fewer is faster.
    inlier_distance_m : float, default 0.004
        A member agrees with a fit when its scene position is this close to the prediction.
    inlier_angle_deg : float, default 15
        ... and its keypoint angle this close.
    min_inliers : int, default 1
        Members that must agree before a group counts as found.
    use_flann : bool, default True
        Approximate (seeded KD-tree) matching for SIFT descriptors.
    camera : Camera, optional
        Camera of the new images (default: the demonstrations').
    """

    # Defaults are the C++ LocaliserOptions' (genlfd/localisation.hpp), read from the core.
    def __init__(self, groups, group_ids: Optional[Iterable[int]] = None, *, ratio: float = _L.ratio,
                 max_members_per_group: int = _L.max_members_per_group,
                 inlier_distance_m: float = _L.inlier_distance_m, inlier_angle_deg: float = _L.inlier_angle_deg,
                 min_inliers: int = _L.min_inliers, use_flann: bool = _L.use_flann, seed: int = _L.seed, camera=None):
        self.groups = groups
        frames = groups.frames
        self.camera = frames.camera if camera is None else camera
        ids = [] if group_ids is None else [int(g) for g in group_ids]
        self.group_ids = ids
        self._detector = _vision.KeypointDetector(frames.detector, frames.max_keypoints)
        self._cpp = _vision.Localiser(frames._cpp, groups._cpp, frames.planar_poses(), ids, ratio=float(ratio),
                                      max_members_per_group=int(max_members_per_group),
                                      inlier_distance_m=float(inlier_distance_m),
                                      inlier_angle_deg=float(inlier_angle_deg), min_inliers=int(min_inliers),
                                      use_flann=bool(use_flann), seed=int(seed))

    def detect(self, image: Any):
        """Keypoints of ``image`` with the demonstrations' detector."""
        arr = check_image(image, "image")
        h, w = arr.shape[:2]
        if (w, h) != (self.camera.width, self.camera.height):
            raise InvalidInput(f"image is {w}x{h} px but the camera is {self.camera.width}x{self.camera.height} px")
        return self._detector.detect(arr)

    def localise(self, image: Any, keypoints=None, world: Optional[np.ndarray] = None) -> Localisation:
        """Poses of the lead frames in ``image`` ((H, W) or (H, W, 3) uint8).

        Parameters
        ----------
        image : ndarray
            The new scene, of the camera's size.
        keypoints : optional
            Its keypoints, already detected with :meth:`detect` (default: detected here).
        world : ndarray (n, 3), optional
            World x, y (metres) and yaw (radians) of every keypoint, e.g. from a depth image
            (``camera.keypoint_frames(..., depth_image=depth)[:, [0, 1, 3]]``); default: the
            keypoints mapped onto the plane of the training frames (``groups.frames.z``).

        Raises
        ------
        FrameNotFound
            No member of a group is visible; the message names the group, its lead and where it
            was in the demonstrations.
        InvalidInput
            Empty image, wrong size or dtype; ``world`` not of one row per keypoint.
        """
        kps = self.detect(image) if keypoints is None else keypoints
        if world is None:
            # A photo above the working resolution: the matched keypoints are re-localised at full
            # resolution before the fit (genlfd/working_resolution.hpp); otherwise refine does nothing.
            matches = self.match(kps)
            arr = check_image(image, "image")
            h, w = arr.shape[:2]
            if self._detector.working_resolution(w, h) != (w, h):
                if keypoints is not None:  # refine a copy: the caller's keypoints stay as given
                    kps = kps.subset(np.arange(len(kps), dtype=np.int32))
                self._detector.refine(arr, kps, matches)
            return self.estimate(matches, self._world(kps), kps)
        return self._localisation(self._cpp.localise(kps, np.ascontiguousarray(world, dtype=float)), kps)

    # --- the two steps of :meth:`localise`, for callers that match once and fit groups apart ---
    @property
    def used_members(self) -> np.ndarray:
        """(n_used, 3) int: frame id, group id and index within its group of every member matched."""
        return np.array([tuple(u) for u in self._cpp.used_members], dtype=int).reshape(-1, 3)

    def match(self, keypoints) -> np.ndarray:
        """Scene keypoint index matched to each used member (:attr:`used_members` order), -1 where
        none."""
        return np.asarray(self._cpp.match(keypoints))

    def estimate(self, matches, world: np.ndarray, keypoints=None) -> Localisation:
        """The lead poses from :meth:`match`'s output (or a subset of it for a Localiser of fewer
        groups) and the keypoints' world poses ``world`` (n, 3): x, y (metres), yaw (radians).

        Raises
        ------
        FrameNotFound
            As :meth:`localise`.
        """
        res = self._cpp.estimate(np.ascontiguousarray(matches), np.ascontiguousarray(world, dtype=float))
        return self._localisation(res, keypoints)

    def _world(self, kps) -> np.ndarray:
        """World x, y, yaw (n, 3) of keypoints on the plane of the training frames."""
        if not len(kps):
            return np.zeros((0, 3))
        kf = self.camera.keypoint_frames(np.asarray(kps.pixels), np.asarray(kps.angles_deg), z=self.groups.frames.z)
        return np.ascontiguousarray(kf[:, [0, 1, 3]])

    def _localisation(self, res, kps) -> Localisation:
        poses = np.asarray(res.poses).reshape(-1, 3)
        z = np.full((poses.shape[0], 1), self.groups.frames.z)
        pixels = self.camera.world_to_pixel(np.hstack([poses[:, :2], z])) if len(poses) else np.zeros((0, 2))
        return Localisation(groups=np.asarray(res.groups, dtype=int), leads=np.asarray(res.leads, dtype=int),
                            poses=poses, pixels=np.asarray(pixels).reshape(-1, 2),
                            seen=np.asarray(res.seen, dtype=bool),
                            inliers=[np.asarray(i, dtype=int) for i in res.inliers],
                            scene_keypoints=[np.asarray(i, dtype=int) for i in res.scene_keypoints], keypoints=kps)

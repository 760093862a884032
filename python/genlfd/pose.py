"""Poses of the work plane: :class:`Pose2` (SE(2): x, y metres, theta radians), the core's
``genlfd::Pose2`` (genlfd/pose.hpp). ``a * b`` composes (b given in a's frame), ``a * point``
maps a local point to the world, ``a.inverse() * b`` is b seen from a; ``vector()`` gives
(x, y, theta) with theta in (-pi, pi]."""

from genlfd._genlfd import Pose2, wrap_angle

__all__ = ["Pose2", "wrap_angle"]

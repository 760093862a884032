"""Shared helpers of the Python tests: synthetic tasks and their plain-array views."""

from __future__ import annotations

import numpy as np
import pytest

from genlfd.datasets import make_two_frame_task


# make test runs pytest with xdist handing out whole files (--dist loadfile). These files take a
# minute or more (measured 2026-12-25 on 2 workers: 242, 78, 63, 54 s; the next is 29 s), so they
# start first, longest first, and the short files fill in beside them. xdist's own order, files
# with the most tests first (CMakeLists.txt turns it off), puts these few-test files late.
LONG_FILES_FIRST = ("test_sim_tasks.py", "test_sim_teacher.py", "test_workbench_browser.py", "test_sim_end_to_end.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(LONG_FILES_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: the rest keep their order


def demo_arrays(demos) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``genlfd.Demonstration`` list -> paths (M, T, D), A (M, P, d, d), b (M, P, d)."""
    paths = np.stack([np.asarray(d.path) for d in demos])
    A = np.stack([[np.asarray(f.A) for f in d.frames] for d in demos])
    b = np.stack([[np.asarray(f.b) for f in d.frames] for d in demos])
    return paths, A, b


def frame_arrays(frames) -> tuple[np.ndarray, np.ndarray]:
    return np.stack([np.asarray(f.A) for f in frames]), np.stack([np.asarray(f.b) for f in frames])


@pytest.fixture(scope="session")
def rotated_task():
    """OF-OF with rotated frames (A = R)."""
    return make_two_frame_task("OF-OF", n_demos=5, random_state=11)


@pytest.fixture(scope="session")
def scaled_reflected_task():
    """OF-OF with A = s R (s = 0.5 and 2) and frame 2 reflected (det A < 0), plus a z and g column."""
    return make_two_frame_task("OF-OF", n_demos=5, scale=(0.5, 2.0), reflect=(False, True), extra=("z", "g"), random_state=12)


def sample_mixture(rng, n):
    """Samples of a known 3-component (t, x, y) mixture with well separated times."""
    means = np.array([[0.3, 0.0, 0.0], [1.0, 0.5, -0.3], [1.7, 1.0, 0.4]])
    covs = np.stack([np.diag([0.01, 0.002, 0.004]), np.diag([0.01, 0.003, 0.001]), np.diag([0.01, 0.001, 0.002])])
    covs[1, 1, 2] = covs[1, 2, 1] = 0.001
    labels = rng.choice(3, size=n, p=[0.3, 0.4, 0.3])
    x = np.stack([rng.multivariate_normal(means[k], covs[k]) for k in labels])
    return x, means, covs

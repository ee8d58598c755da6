"""Route progress (uav_model/route_progress.py): the share of the mission's route a flight flew."""
import numpy as np
import pytest

from uav_model.route_progress import ROUTE_CORRIDOR, RouteProgress

pytestmark = pytest.mark.fast

L_ROUTE = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 20.0], [100.0, 0.0, 20.0], [100.0, 100.0, 20.0], [100.0, 100.0, 0.0]])


def fly(progress: RouteProgress, points: np.ndarray, step: float = 0.5) -> None:
    for a, b in zip(points[:-1], points[1:]):
        for s in np.linspace(0.0, 1.0, int(np.linalg.norm(b - a) / step) + 2):
            progress.observe(a + s * (b - a))


def test_the_route_flown_within_its_corridor_is_all_of_it():
    progress = RouteProgress(L_ROUTE)
    fly(progress, L_ROUTE + np.array([0.0, 0.8 * ROUTE_CORRIDOR, 0.0]))  # offset, as a DE plan may move it
    assert progress.fraction == pytest.approx(1.0)


def test_half_the_route_is_half_of_it():
    progress = RouteProgress(L_ROUTE)
    fly(progress, L_ROUTE[:3])
    assert progress.fraction == pytest.approx(120.0 / 240.0, abs=0.03)


def test_a_shortcut_to_the_goal_is_not_the_route():
    progress = RouteProgress(L_ROUTE)
    fly(progress, np.array([L_ROUTE[0], L_ROUTE[1], [100.0, 100.0, 20.0], L_ROUTE[-1]]))  # the diagonal
    assert progress.fraction < 0.25  # the climb, the landing and the ends of the legs near them

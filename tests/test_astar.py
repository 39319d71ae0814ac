"""The grid A* baseline: search optimality and rules, rasterization, and the policy in the env."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from auv_capture_env import auv_capture_v1
from auv_capture_env.policies import make_policy, policy_names
from auv_capture_env.policies.astar import AStarPolicy
from auv_capture_env.policies.grid_astar import astar, count_turns, occupancy_grid, path_corners
from auv_capture_env.render.overlays import validate_overlays
from auv_capture_env.rollout import run_episode


def _wall_grid() -> np.ndarray:
    """12 x 14 grid with a wall at ix = 6 open only near the top, and a block."""
    blocked = np.zeros((12, 14), dtype=bool)
    blocked[:10, 6] = True
    blocked[3:6, 9:12] = True
    return blocked


def _dijkstra_cost(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int], connectivity: int) -> float:
    """The same grid graph as astar (no corner cutting on diagonals), solved by scipy."""
    ny, nx = blocked.shape
    moves = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    if connectivity == 8:
        moves += [(1, 1), (-1, 1), (-1, -1), (1, -1)]
    rows, cols, weights = [], [], []
    for iy in range(ny):
        for ix in range(nx):
            if blocked[iy, ix]:
                continue
            for dx, dy in moves:
                jx, jy = ix + dx, iy + dy
                if not (0 <= jx < nx and 0 <= jy < ny) or blocked[jy, jx]:
                    continue
                if dx and dy and (blocked[iy, jx] or blocked[jy, ix]):
                    continue
                rows.append(iy * nx + ix)
                cols.append(jy * nx + jx)
                weights.append(math.hypot(dx, dy))
    graph = csr_matrix((weights, (rows, cols)), shape=(nx * ny, nx * ny))
    dist = dijkstra(graph, indices=start[0] * nx + start[1])
    return float(dist[goal[0] * nx + goal[1]])


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize(("start", "goal"), [((0, 0), (0, 13)), ((5, 2), (7, 10)), ((11, 13), (0, 0))])
def test_astar_cost_matches_dijkstra(connectivity: int, start: tuple[int, int], goal: tuple[int, int]) -> None:
    blocked = _wall_grid()
    result = astar(blocked, start, goal, connectivity)
    assert result is not None
    expected = _dijkstra_cost(blocked, start, goal, connectivity)
    assert result.cost == pytest.approx(expected)
    assert result.length == pytest.approx(expected)
    cells = result.cells
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    steps = np.abs(np.diff(cells, axis=0))
    assert steps.max() <= 1 and (steps.sum(axis=1) >= 1).all()
    if connectivity == 4:
        assert (steps.sum(axis=1) == 1).all()
    assert not blocked[cells[:, 0], cells[:, 1]].any()


@pytest.mark.parametrize(("connectivity", "turn_penalty"), [(4, 0.0), (8, 0.0), (4, 2.0), (8, 2.0)])
def test_astar_is_deterministic(connectivity: int, turn_penalty: float) -> None:
    grid = occupancy_grid(100, 100, 1.0, np.array([50.0, 30.0]), np.array([50.0, 70.0]), np.array([15.0, 8.0]), 2.0)
    a = astar(grid.blocked, (5, 5), (95, 90), connectivity, turn_penalty)
    b = astar(grid.blocked, (5, 5), (95, 90), connectivity, turn_penalty)
    assert a is not None and b is not None
    np.testing.assert_array_equal(a.cells, b.cells)
    assert a.expanded == b.expanded


@pytest.mark.parametrize("connectivity", [4, 8])
def test_turn_penalty_reduces_turns(connectivity: int) -> None:
    # Start and goal on either side of a disc: the shortest paths staircase around it.
    grid = occupancy_grid(60, 60, 1.0, np.array([30.0]), np.array([30.0]), np.array([10.0]), 2.0)
    plain = astar(grid.blocked, (30, 5), (30, 55), connectivity)
    improved = astar(grid.blocked, (30, 5), (30, 55), connectivity, turn_penalty=3.0)
    assert plain is not None and improved is not None
    assert count_turns(improved.cells) < count_turns(plain.cells)
    assert count_turns(improved.cells) <= 4
    assert improved.length >= plain.length - 1e-9
    # The improved cost is its length plus the penalties it paid.
    assert improved.cost == pytest.approx(improved.length + 3.0 * count_turns(improved.cells))


def test_unreachable_goal_returns_none() -> None:
    blocked = _wall_grid()
    blocked[:, 6] = True  # close the wall
    assert astar(blocked, (0, 0), (0, 13)) is None
    assert astar(blocked, (0, 0), (0, 6)) is None  # blocked goal


def test_path_cells_stay_out_of_inflated_obstacles() -> None:
    rng = np.random.default_rng(3)
    x, y, r = rng.uniform(20, 180, 25), rng.uniform(20, 180, 25), rng.uniform(3, 9, 25)
    inflation = 2.5
    grid = occupancy_grid(200, 200, 1.0, x, y, r, inflation)
    for connectivity in (4, 8):
        start, goal = grid.nearest_free(*grid.cell_of(2, 2)), grid.nearest_free(*grid.cell_of(197, 197))
        result = astar(grid.blocked, start, goal, connectivity)
        assert result is not None
        centers = grid.centers(result.cells)
        dist = np.hypot(centers[:, 0, None] - x[None], centers[:, 1, None] - y[None])
        assert (dist > r + inflation).all()


def test_rasterization_and_corners() -> None:
    grid = occupancy_grid(10, 10, 1.0, np.array([5.0]), np.array([5.0]), np.array([1.0]), 0.2)
    # Centres (4.5, 4.5), (5.5, 4.5), (4.5, 5.5), (5.5, 5.5) are 0.71 from the centre: blocked; (3.5, 5.5) is 1.58 > 1.2: free.
    assert grid.blocked[4:6, 4:6].all() and grid.blocked.sum() == 4
    assert grid.cell_of(5.2, 3.9) == (3, 5)
    cells = np.array([[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 3]])
    np.testing.assert_array_equal(path_corners(cells), [[0, 0], [0, 2], [2, 2], [2, 3]])
    assert count_turns(cells) == 2


def test_full_grid_search_is_fast() -> None:
    grid = occupancy_grid(300, 300, 1.0, np.array([150.0]), np.array([150.0]), np.array([60.0]), 3.5)
    t0 = time.perf_counter()
    for start, goal in (((0, 0), (299, 299)), ((150, 80), (150, 220))):
        assert astar(grid.blocked, start, goal, 4) is not None
    assert time.perf_counter() - t0 < 1.0


def test_registered_and_overlays() -> None:
    assert "astar" in policy_names()
    policy = make_policy("astar", connectivity=8, turn_penalty=1.0)
    assert isinstance(policy, AStarPolicy) and policy.name == "astar"
    with pytest.raises(ValueError, match="connectivity"):
        AStarPolicy(connectivity=6)
    env = auv_capture_v1.parallel_env(scenario="paper_comparison")
    env.reset(seed=0)
    policy.reset(env.config, np.random.default_rng(0))
    actions = policy.act(env.team_view())
    assert actions.shape == (1, 1, 2) and np.isfinite(actions).all()
    overlays = policy.overlays()
    validate_overlays(overlays)
    assert overlays[0]["kind"] == "polyline" and overlays[0]["label"] == "A* path"
    path = policy.paths[0][0]
    assert path is not None
    np.testing.assert_allclose(path[-1], [140.0, 150.0], atol=1e-9)


def test_unreachable_capture_point_falls_back_to_greedy() -> None:
    # A closed ring of obstacles around the start: no path on the static map.
    ring = tuple((30 + 16 * math.cos(a), 30 + 16 * math.sin(a), 4.0) for a in np.linspace(0, 2 * math.pi, 18)[:-1])
    env = auv_capture_v1.parallel_env(
        auv={"count": 1, "starts": [(30.0, 30.0, 0.0)]},
        target={"position": (150.0, 150.0)},
        capture={"num_points": 1},
        static_obstacles={"circles": ring},
        moving_obstacles={"count": 0},
        current={"kind": "none"},
        max_steps=5,
    )
    policy = AStarPolicy()
    result = run_episode(env, policy, seed=0)
    assert policy.unreachable[0, 0]
    assert result["steps"] >= 1


@pytest.mark.parametrize("seed", [0, 1])
def test_paper_comparison_end_to_end(seed: int) -> None:
    env = auv_capture_v1.parallel_env(scenario="paper_comparison")
    policy = make_policy("astar")
    result = run_episode(env, policy, seed)
    assert result["success"]
    assert result["collisions"] == 0
    assert not policy.unreachable.any()
    # A 4-connected path is about the Manhattan length (the straight line is ~204).
    assert 250 < result["path_length"] < 330


@pytest.mark.parametrize("seed", [0, 1])
def test_paper_no_current_no_static_collisions(seed: int) -> None:
    env = auv_capture_v1.parallel_env(scenario="paper_no_current")
    policy = make_policy("astar")
    result = run_episode(env, policy, seed)
    assert result["collisions_by_kind"]["static_obstacle"] == 0
    assert not policy.unreachable.any()

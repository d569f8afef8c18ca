"""The paper study's tuner (examples/paper/tuning.py) on functions with known minima: the
budget is kept, the history is the running best, a collapsed simplex restarts, and the
convergence test reads the last third of the history."""

import math
import os
import sys

from conftest import SOURCE_DIR

sys.path.insert(0, os.path.join(SOURCE_DIR, "examples", "paper"))
import tuning  # noqa: E402


def rosenbrock(p):
    x, y = p
    return (1 - x) ** 2 + 100 * (y - x * x) ** 2


def batch(f):
    return lambda points: [f(p) for p in points]


def test_rosenbrock_reaches_its_minimum_at_one_one():
    best, cost, history = tuning.tune(batch(rosenbrock), [-1.2, 1.0], 600, count=2, step=0.5,
                                      spread=0.5, seed=3)
    assert len(history) == 600
    assert cost < 1e-6
    assert abs(best[0] - 1) < 1e-3 and abs(best[1] - 1) < 2e-3


def test_history_is_the_running_best():
    _, cost, history = tuning.tune(batch(rosenbrock), [0.0, 0.0], 120, count=3, seed=1)
    assert all(b <= a for a, b in zip(history, history[1:]))
    assert history[-1] == cost


def test_a_collapsed_simplex_restarts_from_its_best_point():
    # A flat function: every simplex is collapsed at once, so the search keeps asking for fresh
    # simplices around its first point, each step half the last (down to 4 min_size).
    search = tuning.nelder_mead([2.0, -1.0], 0.4, min_size=1e-3)
    first = next(search)
    assert first == [[2.0, -1.0], [2.4, -1.0], [2.0, -0.6]]
    fresh = search.send([1.0, 1.0, 1.0])
    assert fresh == [[2.2, -1.0], [2.0, -0.8]]
    fresh = search.send([1.0, 1.0])
    assert fresh == [[2.1, -1.0], [2.0, -0.9]]


def mckinnon(p):
    """McKinnon's (1998) function (tau 2, theta 6, phi 60): convex, minimum -1/4 at (0, -1/2);
    from his starting simplex plain Nelder-Mead shrinks onto (0, 0), which is not a minimum."""
    x, y = p
    return (360.0 * x * x if x <= 0 else 6.0 * x * x) + y + y * y


def run(search, f, budget):
    points, best, used = next(search), (math.inf, None), 0
    while used < budget:
        costs = [f(p) for p in points]
        used += len(costs)
        for p, c in zip(points, costs):
            if c < best[0]:
                best = (c, p)
        points = search.send(costs)
    return best


def test_restarts_escape_mckinnons_stall():
    l1, l2 = (1 + math.sqrt(33)) / 8, (1 - math.sqrt(33)) / 8
    simplex = [[0.0, 0.0], [l1, l2], [1.0, 1.0]]
    plain = run(tuning.nelder_mead(simplex[0], 0.5, min_size=0, flat=0, simplex=simplex),
                mckinnon, 400)
    assert plain[0] > -1e-6  # stalled at (0, 0), f = 0
    cost, best = run(tuning.nelder_mead(simplex[0], 0.5, simplex=simplex), mckinnon, 400)
    assert abs(cost + 0.25) < 1e-9
    assert abs(best[0]) < 1e-4 and abs(best[1] + 0.5) < 1e-4


def test_converged_reads_the_last_third():
    assert tuning.converged([10.0] * 20 + [9.95] * 10)      # 0.5 % over the last third
    assert not tuning.converged([10.0] * 20 + [9.8] * 10)   # 2 %
    assert not tuning.converged([1.0, 1.0])                 # too short to tell
    assert tuning.converged([5.0, 4.0, 3.0] + [2.0] * 27)
    assert math.isclose(tuning.converged.__defaults__[0], 0.01)

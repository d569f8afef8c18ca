"""Multi-start Nelder-Mead over the logarithms of a controller's gains, with a fixed budget of
cost evaluations shared by the starts.

Each start is a Nelder-Mead search written as a generator: it yields the list of points it needs
costed and receives their costs. A search whose simplex has collapsed (all its points within
`min_size` of the best, in log units) or whose costs have become equal starts again from its best
point with a fresh simplex of half the previous step (Kelley's restarted Nelder-Mead), so that a
long budget keeps searching instead of shrinking a simplex that stalled in a narrow valley.
tune() runs the starts in lockstep, so the points all starts ask for at one step are costed
together (one sweep: one batch for the threads or the Dask cluster). The history records the best cost after every evaluation, in the order they were
made, for the convergence plot.
"""

import math


def axis_simplex(start, step):
    """start and a point `step` along each axis from it."""
    simplex = [list(start)]
    for j in range(len(start)):
        p = list(start)
        p[j] += step
        simplex.append(p)
    return simplex


def collapsed(simplex, f, min_size, flat):
    """True when every point lies within min_size of the best (max norm) or the costs differ by
    at most `flat` relative to the best's."""
    best = simplex[0]
    size = max(abs(p[i] - best[i]) for p in simplex[1:] for i in range(len(best)))
    return size <= min_size or max(f) - f[0] <= flat * abs(f[0])


def nelder_mead(start, step, min_size=1e-3, flat=1e-6, simplex=None):
    """Generator: yields lists of points, receives their costs; never ends by itself. Restarts
    from its best point, with half the step, when the simplex has collapsed (min_size = 0 and
    flat = 0: never). The first simplex is the axis simplex of start and step unless given."""
    n = len(start)
    simplex = [list(p) for p in simplex] if simplex else axis_simplex(start, step)
    f = yield simplex
    f = list(f)
    while True:
        order = sorted(range(n + 1), key=lambda j: f[j])
        simplex, f = [simplex[j] for j in order], [f[j] for j in order]
        if collapsed(simplex, f, min_size, flat):
            step = max(0.5 * step, 4 * min_size)
            fresh = axis_simplex(simplex[0], step)[1:]
            f[1:] = list((yield fresh))
            simplex[1:] = fresh
            continue
        centroid = [sum(simplex[j][i] for j in range(n)) / n for i in range(n)]

        def along(t):
            return [centroid[i] + t * (simplex[n][i] - centroid[i]) for i in range(n)]

        r = along(-1.0)
        fr, = yield [r]
        if fr < f[0]:
            e = along(-2.0)
            fe, = yield [e]
            simplex[n], f[n] = (e, fe) if fe < fr else (r, fr)
        elif fr < f[n - 1]:
            simplex[n], f[n] = r, fr
        else:
            inside = fr >= f[n]
            k = along(0.5 if inside else -0.5)
            fk, = yield [k]
            if fk < min(f[n], fr):
                simplex[n], f[n] = k, fk
            else:
                shrunk = [[simplex[0][i] + 0.5 * (simplex[j][i] - simplex[0][i])
                           for i in range(n)] for j in range(1, n + 1)]
                f[1:] = list((yield shrunk))
                simplex[1:] = shrunk


def starts(x0, count, spread, seed):
    """The first start at x0, the others drawn uniformly within +-spread (log units) of it."""
    import random
    rng = random.Random(seed)
    points = [list(x0)]
    for _ in range(count - 1):
        points.append([x + rng.uniform(-spread, spread) for x in x0])
    return points


def tune(cost_batch, x0, budget, count=4, step=0.5, spread=1.0, seed=1):
    """Minimises cost_batch (a function of a list of log-gain points giving a list of costs)
    from `count` starts with `budget` evaluations in all. Returns (best point, best cost,
    history) where history[k] is the best cost after k + 1 evaluations."""
    searches = [nelder_mead(p, step) for p in starts(x0, count, spread, seed)]
    asks = [next(s) for s in searches]
    best, best_cost, history = None, math.inf, []
    while len(history) < budget:
        room = budget - len(history)
        batch, owners = [], []
        for k, points in enumerate(asks):
            if points is not None and len(batch) + len(points) <= room:
                batch += points
                owners.append((k, len(points)))
        if not batch:
            if not history:
                raise ValueError(f"a tuning budget of {budget} evaluations is smaller than one "
                                 f"simplex ({len(x0) + 1} points): give at least {len(x0) + 1}")
            break
        costs = cost_batch(batch)
        at = 0
        for k, size in owners:
            mine = costs[at:at + size]
            for p, c in zip(batch[at:at + size], mine):
                if c < best_cost:
                    best, best_cost = list(p), c
                history.append(best_cost)
            at += size
            asks[k] = searches[k].send(mine)
    return best, best_cost, history


def converged(history, tolerance=0.01):
    """True when the best cost improved by less than `tolerance` (relative) over the last third
    of the evaluations."""
    n = len(history)
    if n < 3:
        return False
    before = history[n - n // 3 - 1]
    return before - history[-1] <= tolerance * before

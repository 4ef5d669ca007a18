"""tvcbf.sweep: a grid of settings x seeds, locally or on a Dask cluster
(docs/cluster.md). pandas is needed; dask.distributed only with a client.
Each run is load_scenario(file, overrides + the point's) (parsed once per
task) .with_seed(s), run with run_summary: exactly what `tvcbf sweep` and
`tvcbf run --seed s --set ...` give (the same summary, but for the measured
step times)."""

import itertools
import math
import numbers

from ._tvcbf import load_scenario


def _yaml(v):
    """A Python value as the YAML text an override takes (numpy scalars and arrays as their Python values)."""
    if hasattr(v, "tolist") and not isinstance(v, str):
        v = v.tolist()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_yaml(x) for x in v) + "]"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        v = float(v)
        return repr(v) if math.isfinite(v) else (".nan" if v != v else (".inf" if v > 0 else "-.inf"))
    return str(v)


def _run_chunk(file, sets, point, grid, seeds):
    """One task: the runs of one grid point for a list of seeds (module level, so workers can import it)."""
    from ._tvcbf import load_scenario as load, run_summary  # noqa: F811 (in the worker)
    out = []
    base, base_error = None, None
    try:
        base = load(file, list(sets))  # parsed once per chunk; each run sets its seed (as tvcbf sweep)
    except Exception as e:  # every run of the chunk records the error
        base_error = str(e)
    for s in seeds:
        rec = {"point": point, "grid": dict(grid)}
        try:
            if base is None:
                raise ValueError(base_error)
            rec.update(run_summary(base.with_seed(s)))
        except Exception as e:  # recorded and counted, never dropped
            rec["seed"] = s
            rec["error"] = str(e)
        out.append(rec)
    return out


def _wilson(k, n, z=1.96):
    """Wilson score interval, as tvcbf/common/statistics.h (exactly 0 at k = 0, 1 at k = n)."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (0.0 if k == 0 else max(0.0, c - h), 1.0 if k == n else min(1.0, c + h))


_MAX_SEED = 2 ** 64 - 1


def _count(name, v, least):
    """An integer argument (not a bool, not a float), >= least."""
    if isinstance(v, bool) or not isinstance(v, numbers.Integral) or int(v) < least:
        raise ValueError("sweep: %s must be an integer >= %d, got %r" % (name, least, v))
    return int(v)


def sweep(scenario_file, grid, seeds, client=None, first_seed=None, overrides=(), chunk_size=None):
    """Runs scenario_file for every point of `grid` x `seeds` seeds.

    grid: {path: [values]} (values as Python numbers, bools, lists or YAML
    strings; points in row-major order, the last path fastest); seeds: the
    number N of seeds per point, first_seed (default: the scenario's seed)
    .. + N - 1; overrides: "path=value" strings applied to every point
    before its own. Every point is validated first (ScenarioError naming the
    field). With a dask.distributed Client the runs go to its workers in
    chunks, one task per grid point x chunk of chunk_size seeds (default:
    about four tasks per worker and point, at least 1 seed); without one they
    run here, one after the other. The results are the same either way; a
    worker lost mid-sweep only delays its tasks (Dask runs them again).

    Returns (points, runs): two pandas DataFrames. runs: one row per run,
    the grid columns, seed, collided, min_distance, min_h_true,
    time_to_goal, max_abs_y, step_time_us (median), goal_reached, error
    (None unless the run failed), in (point, seed) order. points: one row
    per grid point, the grid columns, runs, failed, collisions,
    collision_rate, collision_ci95_lo / _hi (Wilson 95 %), unsafe_runs
    (min_h_true < 0 or not finite), unsafe_rate, unsafe_ci95_lo / _hi, and
    min / p05 / median / p95 / max of min_distance, min_h_true,
    step_time_us_median, time_to_goal and max_abs_y (sweep.csv's columns).
    """
    import pandas  # noqa: F401 (needed for the result: fail before running)

    if not grid:
        raise ValueError("sweep: grid must have at least one path, got " + repr(grid))
    seeds = _count("seeds", seeds, 1)
    if first_seed is not None:
        first_seed = _count("first_seed", first_seed, 0)
    paths = list(grid)
    if "seed" in paths:
        raise ValueError("sweep: grid['seed']: use seeds= / first_seed= for the seeds")
    values = []
    for p in paths:
        vs = list(grid[p])
        if not vs:
            raise ValueError("sweep: grid[%r] has no values" % (p,))
        values.append([_yaml(v) for v in vs])
    points = list(itertools.product(*values))
    sets_of = []
    for pt in points:
        sets = list(overrides) + ["%s=%s" % (p, v) for p, v in zip(paths, pt)]
        load_scenario(scenario_file, sets)  # validates: raises ScenarioError naming the field
        sets_of.append(sets)
    s0 = first_seed if first_seed is not None else load_scenario(scenario_file, sets_of[0]).seed
    if s0 + seeds - 1 > _MAX_SEED:
        raise ValueError("sweep: seeds=%d from seed %d goes past the largest seed 2^64 - 1" % (seeds, s0))
    all_seeds = list(range(s0, s0 + seeds))
    if chunk_size is not None:
        chunk_size = _count("chunk_size", chunk_size, 1)
    else:
        workers = len(client.scheduler_info()["workers"]) if client is not None else 1
        chunk_size = max(1, math.ceil(seeds / (4 * max(workers, 1))))
    tasks = []
    for i, (pt, sets) in enumerate(zip(points, sets_of)):
        g = dict(zip(paths, pt))
        for k in range(0, seeds, chunk_size):
            tasks.append((scenario_file, sets, i, g, all_seeds[k:k + chunk_size]))
    if client is None:
        results = [_run_chunk(*t) for t in tasks]
    else:
        futures = [client.submit(_run_chunk, *t, pure=False) for t in tasks]
        results = client.gather(futures)
    records = [r for chunk in results for r in chunk]
    records.sort(key=lambda r: (r["point"], r["seed"]))

    return _tables(paths, points, records)


def _tables(paths, points, records):
    """(points, runs) DataFrames of sweep() from the run records (sorted by point, seed)."""
    import pandas as pd

    rows = []
    for r in records:
        row = {p: r["grid"][p] for p in paths}
        row["point"] = r["point"]
        row["seed"] = r["seed"]
        failed = "error" in r
        for key in ("collided", "goal_reached", "min_distance", "min_h_true", "time_to_goal", "max_abs_y"):
            row[key] = None if failed else r.get(key)
        row["step_time_us"] = None if failed else r["step_time_us"]["median"]
        row["error"] = r.get("error")
        rows.append(row)
    runs = pd.DataFrame(rows, columns=paths + ["point", "seed", "collided", "goal_reached", "min_distance",
                                               "min_h_true", "time_to_goal", "max_abs_y", "step_time_us", "error"])

    def quantiles(xs, name, out):
        xs = sorted(x for x in xs if x is not None and math.isfinite(x))
        for label, q in (("min", 0.0), ("p05", 0.05), ("median", 0.5), ("p95", 0.95), ("max", 1.0)):
            if not xs:
                out["%s_%s" % (name, label)] = float("nan")
                continue
            pos = q * (len(xs) - 1)  # linear interpolation, as tvcbf/common/statistics.h
            lo = int(math.floor(pos))
            hi = min(lo + 1, len(xs) - 1)
            out["%s_%s" % (name, label)] = xs[lo] + (pos - lo) * (xs[hi] - xs[lo])

    prows = []
    for i, pt in enumerate(points):
        mine = [r for r in records if r["point"] == i]
        ok = [r for r in mine if "error" not in r]
        n = len(ok)
        k = sum(bool(r["collided"]) for r in ok)
        u = sum(1 for r in ok if r.get("min_h_true") is None or not r["min_h_true"] >= 0)
        row = dict(zip(paths, pt))
        row.update({"runs": n, "failed": len(mine) - n, "collisions": k,
                    "collision_rate": k / n if n else float("nan")})
        row["collision_ci95_lo"], row["collision_ci95_hi"] = _wilson(k, n)
        row.update({"unsafe_runs": u, "unsafe_rate": u / n if n else float("nan")})
        row["unsafe_ci95_lo"], row["unsafe_ci95_hi"] = _wilson(u, n)
        for key in ("min_distance", "min_h_true", "step_time_us_median", "time_to_goal", "max_abs_y"):
            quantiles([r["step_time_us"]["median"] if key == "step_time_us_median" else r.get(key) for r in ok], key, row)
        prows.append(row)
    return pd.DataFrame(prows), runs

#!/usr/bin/python3
"""Throughput of sweeps on this machine (docs/cluster.md, "Throughput"):
runs per second of `tvcbf sweep` with 1 and 2 threads, of tvcbf.sweep run
locally (one process), and on a dask.distributed LocalCluster with 1 and 2
worker processes; Dask's overhead per run against the local Python loop.

Usage: /usr/bin/python3 scripts/sweep_throughput.py [--build build] [--seeds 200] [--scenario circles_noise_aware]
                                                   [--trim BYTES] [--mmap BYTES]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--seeds", type=int, default=200)
    ap.add_argument("--scenario", default="circles_noise_aware")
    ap.add_argument("--trim", type=int, default=128 << 20, help="workers' MALLOC_TRIM_THRESHOLD_ (Dask's: 65536)")
    ap.add_argument("--mmap", type=int, default=32 << 20, help="workers' MALLOC_MMAP_THRESHOLD_")
    a = ap.parse_args()
    sys.path.insert(0, os.path.join(a.build, "python"))
    import tvcbf
    import distributed
    f = os.path.join("scenarios", a.scenario + ".yaml")
    grid = {"controller.k": [0, 1]}
    n = 2 * a.seeds
    rows = []
    for threads in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.monotonic()
            subprocess.run([os.path.join(a.build, "tvcbf"), "sweep", f, "--grid", "controller.k=0,1", "--seeds",
                            str(a.seeds), "--out", d, "--threads", str(threads), "--quiet"], check=True)
            rows.append(("tvcbf sweep, %d thread%s" % (threads, "s" if threads > 1 else ""), n / (time.monotonic() - t0)))
    t0 = time.monotonic()
    tvcbf.sweep(f, grid, seeds=a.seeds)
    local = n / (time.monotonic() - t0)
    rows.append(("tvcbf.sweep, local (one process)", local))
    # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which makes glibc hand memory
    # back after every run (about 20 % slower runs here); docs/cluster.md, "Worker memory settings".
    import dask
    dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": a.trim,
                     "distributed.nanny.pre-spawn-environ.MALLOC_MMAP_THRESHOLD_": a.mmap})
    for workers in (1, 2):
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as c, distributed.Client(c) as client:
            tvcbf.sweep(f, grid, seeds=4, client=client)  # warm up the workers (import tvcbf)
            t0 = time.monotonic()
            tvcbf.sweep(f, grid, seeds=a.seeds, client=client)
            rows.append(("tvcbf.sweep, LocalCluster %d worker%s" % (workers, "s" if workers > 1 else ""),
                         n / (time.monotonic() - t0)))
    print("| %s, %d runs | runs/s |" % (a.scenario, n))
    print("|---|---|")
    for name, r in rows:
        print("| %s | %.0f |" % (name, r))
    one = dict(rows)
    print("\nspeed-up 2 vs 1: tvcbf sweep %.2fx, LocalCluster %.2fx; Dask overhead per run (1 worker vs local): %.1f %%"
          % (one["tvcbf sweep, 2 threads"] / one["tvcbf sweep, 1 thread"],
             one["tvcbf.sweep, LocalCluster 2 workers"] / one["tvcbf.sweep, LocalCluster 1 worker"],
             100 * (local / one["tvcbf.sweep, LocalCluster 1 worker"] - 1)))


if __name__ == "__main__":
    main()

"""Speed of the truck model: one 1 km run at 100 km/h, and a batch on all cores.

Prints, for each tyre model (the rigid ring and the point tyre) and each
engine (the compiled time step, ``engine="compiled"``, and the numpy
reference it replaced, ``engine="numpy"``, measured in the same run), the
wall time of a 1 km run (36 s on the profile plus approach and exit), the
time in its time loop, and the real-time factors on one core; then the
throughput of a batch of runs (the default tyre and engine) spread over
worker processes, with the implied time of the article's 270-profile study.
Usage::

    python benchmarks/bench_truck.py [--repeat 3] [--batch 8] [--workers 2] [--tyres ring,point]
        [--engines compiled,numpy]

Targets: issue 10, 10x real time with the ring tyre; issue 13, 20x (ring)
and 50x (point) for one run on one core.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor


def _profile(seed):
    import numpy as np

    import roadlib

    # ISO 8608, Gd(0.1 /m) = 21e-6 m^3 (IRI ~2.5 m/km), two tracks with coherence 0.5
    rng = np.random.default_rng(seed)
    dx, n = 0.025, 40001
    freq = np.fft.rfftfreq(n, dx)
    band = (freq > 0.01) & (freq < 20.0)
    amp = np.sqrt(2.0 * np.where(band, 21e-6 * (np.where(band, freq, 1.0) / 0.1) ** -2, 0.0) * freq[1])

    def track():
        return np.fft.irfft(amp * np.exp(1j * rng.uniform(0, 2 * np.pi, freq.size)) * n / 2, n)

    a, b = track(), track()
    return roadlib.Profile(a, 0.5 * a + 0.866 * b, dx=dx, name=f"bench-{seed}")


def _run(seed, tyre=None, engine="compiled"):
    from roadlib.truck import simulate

    prof = _profile(seed)
    t0 = time.perf_counter()
    r = simulate(prof, speed_kmh=100.0, tyre=tyre, engine=engine)
    return time.perf_counter() - t0, float(r.time[-1]), r.wall_time


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="single-core runs to time (median reported)")
    ap.add_argument("--batch", type=int, default=8, help="runs in the multi-process batch")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--tyres", default="ring,point", help="tyre models to time, comma-separated")
    ap.add_argument("--engines", default="compiled,numpy", help="engines to time, comma-separated")
    args = ap.parse_args(argv)

    print(f"machine load before: {os.getloadavg()[0]:.2f} (1-min average)")
    for tyre in args.tyres.split(","):
        for engine in args.engines.split(","):
            _run(0, tyre, engine)  # warm-up: imports, compilation or its cache, model build
            singles = [_run(1 + i, tyre, engine) for i in range(args.repeat)]
            wall = statistics.median(s[0] for s in singles)
            loop = statistics.median(s[2] for s in singles)
            sim = statistics.median(s[1] for s in singles)
            print(f"tyre={tyre} engine={engine}: one 1 km run at 100 km/h: {sim:.2f} s simulated, wall {wall:.2f} s "
                  f"(time loop {loop:.2f} s), real-time factor {sim / wall:.1f}x on one core "
                  f"({sim / loop:.1f}x in the time loop)")

    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(_run, range(100, 100 + args.batch)))
    total = time.perf_counter() - t0
    simulated = sum(r[1] for r in results)
    per_run = total / args.batch
    print(f"batch of {args.batch} runs on {args.workers} worker processes: {total:.1f} s wall, "
          f"{per_run:.2f} s per run, aggregate real-time factor {simulated / total:.1f}x "
          f"(includes process start-up and model builds)")
    print(f"implied 270-profile study: {270 * per_run / 60:.1f} min")


if __name__ == "__main__":
    main()

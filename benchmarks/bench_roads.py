"""Benchmark: generating two-track ISO 8608 road profiles.

Prints the time to generate a 10 km two-track correlated profile at dx = 0.05 m
(200,001 points per track), and, on a 1 km profile, the ratio against the
textbook baseline measured in the same run: the same spectral lines summed
directly as cosines (vectorised numpy, chunked), which is what most public road
generators do. Run: ``python benchmarks/bench_roads.py``.
"""

from __future__ import annotations

import time

import numpy as np

from damperopt.roads.profile import generate
from damperopt.roads.synthesis import line_variances


def best_of(fn, repeat=5):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def direct_sum(length, dx, seed=1):
    """Baseline: z(x) = sum_k A_k cos(2 pi n_k x + phi_k), evaluated directly, two tracks."""
    n_pts = int(round(length / dx))
    n_k, var = line_variances(n_pts, dx, (0.011, 2.83), 256e-6, 2.0)
    keep = var > 0
    n_k, amp = n_k[keep], np.sqrt(2 * var[keep])
    rng = np.random.default_rng(seed)
    x = np.arange(n_pts + 1) * dx
    out = []
    for _track in range(2):
        phi = rng.uniform(0, 2 * np.pi, n_k.size)
        z = np.zeros_like(x)
        for i in range(0, n_k.size, 256):
            z += (amp[i:i + 256, None] * np.cos(2 * np.pi * n_k[i:i + 256, None] * x[None, :] + phi[i:i + 256, None])).sum(0)
        out.append(z)
    return out


def main():
    spec10 = {"kind": "iso8608", "class": "C", "length": 10_000, "dx": 0.05, "seed": 1, "tracks": "correlated"}
    t10 = best_of(lambda: generate(spec10))
    spec1 = {**spec10, "length": 1000}
    t1 = best_of(lambda: generate(spec1))
    tb = best_of(lambda: direct_sum(1000, 0.05), repeat=1)
    print(f"10 km two-track profile, dx = 0.05 m (2 x 200,001 points): {t10 * 1e3:.1f} ms")
    print(f"1 km two-track profile: FFT synthesis {t1 * 1e3:.1f} ms, direct cosine sum {tb * 1e3:.0f} ms, "
          f"ratio {tb / t1:.0f}x")


if __name__ == "__main__":
    main()

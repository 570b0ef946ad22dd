"""IFFT synthesis against direct harmonic superposition (seed 003 eq 30).

20 000 samples × 2 000 harmonics; the ratio of median times is printed and stored in
``benchmark.extra_info["speedup_vs_direct"]`` (target ≥ 1000×). No timed asserts.
"""

import time

import numpy as np

import ridelab as rl

N_SAMPLES = 20_000
N_HARMONICS = 2_000
DX = 0.05  # m
LENGTH = N_SAMPLES * DX  # 1000 m
# band holding exactly 2000 FFT-grid harmonics k = 11 ... 2010 (n = k / 1000 m)
ROAD = rl.road.iso8608("C", n_min=0.011, n_max=2.010)


def direct_superposition(seed):
    """What a user would otherwise write: Σ_k A_k sin(2π n_k x + θ_k), one row per sample."""
    _, n, amp = rl.road.harmonic_grid(ROAD, LENGTH)
    theta = np.random.default_rng(seed).uniform(-np.pi, np.pi, amp.size)
    x = DX * np.arange(N_SAMPLES)
    return np.sin(2 * np.pi * np.outer(x, n) + theta) @ amp


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def test_ifft_vs_direct_superposition(benchmark):
    _, _, amp = rl.road.harmonic_grid(ROAD, LENGTH)
    assert amp.size == N_HARMONICS
    prof = benchmark(rl.road.synthesize, ROAD, LENGTH, DX, seed=1)
    assert prof.x.size == N_SAMPLES + 1
    direct = direct_superposition(1)
    assert np.max(np.abs(direct - prof.z[:-1])) < 1e-12  # same profile
    t_direct = _median_time(lambda: direct_superposition(1), repeat=3)
    t_ifft = benchmark.stats.stats.median
    ratio = t_direct / t_ifft
    benchmark.extra_info.update(
        {
            "n_samples": N_SAMPLES,
            "n_harmonics": N_HARMONICS,
            "t_direct_s": t_direct,
            "t_ifft_s": t_ifft,
            "speedup_vs_direct": ratio,
        }
    )
    print(
        f"\nIFFT synthesis {1e3 * t_ifft:.3f} ms, direct superposition {1e3 * t_direct:.1f} ms: "
        f"ratio {ratio:.0f}x (target >= 1000x)"
    )

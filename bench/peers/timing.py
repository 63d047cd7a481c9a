"""Timing shared by the Open3D peers of the bench/compare_*.sh scripts."""
import time


def median_seconds(runs, f):
    """Median of `runs` timed calls; a first call under a second only warms up (every side)."""
    def once():
        start = time.perf_counter()
        f()
        return time.perf_counter() - start

    first = once()
    times = [first] if first >= 1.0 else []
    while len(times) < max(runs, 1):
        times.append(once())
    times.sort()
    return times[len(times) // 2]

"""Compile every kernel once, into the kernel cache, so that no flight pays for it (scripts/setup.sh).

The vehicle, controller, gust and flight-rule kernels (uav_model) are compiled by numba on their first
call and cached on disk (``NUMBA_CACHE_DIR``, set by uav_setup/env.py to a per-user folder, so a
read-only checkout is compiled once too). This flies the low-battery mission a few seconds with its
estimator, which runs the simulator's N = 1 kernels, and assesses it, which runs the prediction's N = M
kernels and its failsafe plans, with the same argument types as a mission's.
"""
from __future__ import annotations

import sys
import time

from uav_setup import env

env.ensure()

from uav_direct.flown import flown_to  # noqa: E402
from uav_model.airframe import load_params  # noqa: E402


def main() -> int:
    t0 = time.perf_counter()
    _, _, belief, wind, assessor, plan = flown_to(load_params(), "low_battery", 3.0)
    assessor.assess(belief, wind, plan, 0, samples=8)
    print(f"kernels compiled into {env.kernel_cache()} in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

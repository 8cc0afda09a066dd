"""CPU steal: the share of this machine's CPU time the hypervisor gave to other guests while something ran.

On a shared VM a throughput means little without it: on 2026-12-20 (reports/README.md, session 29) 40-52 %
steal for minutes on end cut PPO training from ~1 000 to 100-450 frames/s, updates included, with nothing else
running. `nasra train` logs it per iteration (sys/cpu_steal) and `nasra bench` prints it beside each env, training and SB3 rate."""

from __future__ import annotations

import math

import psutil


class StealMeter:
    """share() -> the steal since the previous call (or since construction), as a fraction of all CPU time in
    that interval, summed over CPUs; nan where the OS reports no steal (not Linux) or no time has passed."""

    def __init__(self) -> None:
        self.last = psutil.cpu_times()

    def share(self) -> float:
        now, before = psutil.cpu_times(), self.last
        self.last = now
        if not hasattr(now, "steal"):
            return math.nan
        # guest and guest_nice are already counted in user and nice
        fields = [f for f in now._fields if f not in ("guest", "guest_nice")]
        total = sum(getattr(now, f) - getattr(before, f) for f in fields)
        return (now.steal - before.steal) / total if total > 0 else math.nan

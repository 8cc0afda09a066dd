"""A depth profile: how often policies seat parts started held at several depths of the reverse path, as a figure and a
table, from the outputs of scripts/seat_probe.py (one file per depth, named <prefix>_<depth>.txt, as runs/s47/probes.sh
writes them):

    python scripts/depth_profile.py reports/depth_profile_s47.png G7=reports/curriculum_s46/probes/probe_G7 H1=runs/s47/probe_H1

Each LABEL=PREFIX reads every PREFIX_<depth>.txt there is. The figure shows each policy's seated share against depth, with
95 % Wilson intervals (nasra.stats.wilson), and one panel per part kind; the table printed has the counts.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from nasra.sim.parts import KINDS  # noqa: E402
from nasra.stats import wilson  # noqa: E402

SEATED = re.compile(r"(\w+) (\d+)/(\d+)")


def read_probe(path: Path) -> dict[str, tuple[int, int]]:
    """The `seated: gear 6/11, housing 3/9, shaft 0/4` line of a seat_probe output: kind -> (seated, trials)."""
    lines = [ln for ln in path.read_text().splitlines() if ln.startswith("seated: ")]
    if not lines:
        raise ValueError(f"{path}: no 'seated:' line (not a finished scripts/seat_probe.py output)")
    return {kind: (int(s), int(n)) for kind, s, n in SEATED.findall(lines[-1])}


def read_profile(prefix: str) -> dict[float, dict[str, tuple[int, int]]]:
    """depth -> kind -> (seated, trials), for every <prefix>_<depth>.txt."""
    base = Path(prefix)
    profile = {}
    for path in base.parent.glob(f"{base.name}_*.txt"):
        depth = path.stem[len(base.name) + 1 :]
        if re.fullmatch(r"\d+(\.\d+)?", depth):
            profile[float(depth)] = read_probe(path)
    if not profile:
        raise ValueError(f"no {base}_<depth>.txt files")
    return dict(sorted(profile.items()))


def pooled(kinds: dict[str, tuple[int, int]]) -> tuple[int, int]:
    """(seated, trials) over every part kind of one depth."""
    return sum(s for s, _ in kinds.values()), sum(n for _, n in kinds.values())


def main(argv: list[str]) -> int:
    if len(argv) < 2 or not argv[0].endswith(".png") or any("=" not in a for a in argv[1:]):
        print("error: usage: python scripts/depth_profile.py <out.png> LABEL=PREFIX ...", file=sys.stderr)
        return 2
    try:
        profiles = {label: read_profile(prefix) for label, prefix in (a.split("=", 1) for a in argv[1:])}
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    seen = {kind for profile in profiles.values() for kinds in profile.values() for kind in kinds}
    panels = ["all", *(kind for kind in KINDS if kind in seen)]
    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 3.4), sharey=True)
    for label, profile in profiles.items():
        print(f"{label}: " + "; ".join("{:g} {}/{} ({})".format(d, *pooled(k), ", ".join(f"{kind} {s}/{n}" for kind, (s, n) in k.items()))
                                       for d, k in profile.items()))
        for ax, panel in zip(axes, panels, strict=True):
            counts = [(d, *(pooled(k) if panel == "all" else k[panel])) for d, k in profile.items() if panel == "all" or panel in k]
            depths = [d for d, _, n in counts if n]
            shares = [s / n for _, s, n in counts if n]
            low, high = zip(*(wilson(s, n) for _, s, n in counts if n), strict=True) if depths else ((), ())
            line, = ax.plot(depths, shares, "o-", label=label)
            ax.fill_between(depths, low, high, color=line.get_color(), alpha=0.15)
    for ax, panel in zip(axes, panels, strict=True):
        ax.set_title(f"{panel} parts" if panel == "all" else f"{panel}s")
        ax.set_xlabel("start depth (0: over the seat, 1: held at the pick pose)", fontsize=8)
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("seated share (95 % Wilson interval)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[0], dpi=120)
    print(f"wrote {argv[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

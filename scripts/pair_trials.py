"""Paired comparison of two evals on the same trial seeds: McNemar on success, Wilcoxon on peak force and cycle time
(nasra.report.paired, the definition Table 1's tests use).
    python scripts/pair_trials.py <eval dir or trials.parquet A> <B>"""

import sys
from pathlib import Path

from nasra.evaluate import read_trials
from nasra.report import paired


def fail(message: str):
    print(f"pair_trials.py: {message}", file=sys.stderr)
    sys.exit(2)


def trials(arg: str):
    path = Path(arg) / "trials.parquet" if Path(arg).is_dir() else Path(arg)
    if not path.is_file():
        fail(f"no trials file {path}")
    return read_trials(path)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        fail("usage: python scripts/pair_trials.py <eval dir or trials.parquet A> <B>")
    t = paired(trials(sys.argv[1]), trials(sys.argv[2]))
    print(f"{t['pairs']} pairs (same parts: {t['same_parts']}); success A only {t['a_only']}, B only {t['b_only']}: "
          f"McNemar exact p = {t['mcnemar_exact_p']:.3g} (mid-p {t['mcnemar_midp']:.3g})")
    print(f"peak force A - B: median {t['force_median_diff_n']:.4g} N over {t['force_nonzero']} differing pairs, Wilcoxon p = {t['force_wilcoxon_p']:.3g}")
    print(f"cycle time A - B ({t['cycle_pairs']} pairs both seated): median {t['cycle_median_diff_s']:.3g} s, Wilcoxon p = {t['cycle_wilcoxon_p']:.3g}")

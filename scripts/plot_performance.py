#!/usr/bin/python3
"""Plots the rows of scripts/bench_vs_lammps.sh (its CSV): particle-steps per second of
CPU against the number of discs for both codes, and peak memory per disc, on log-log axes.
Usage: /usr/bin/python3 scripts/plot_performance.py ROWS.csv [OUT.png]
(default OUT: docs/figures/performance.png)."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[2] if len(sys.argv) > 2 else "docs/figures/performance.png"
    series = defaultdict(list)  # (code, model) -> [(n, cpu_rate, bytes per disc)]
    seen = set()
    with open(sys.argv[1]) as f:
        for row in csv.DictReader(f):
            if row["threads"] != "1":
                continue
            n = int(row["n"])
            # The threads section reruns the 1-thread rows beside the 2-thread ones (a pair
            # timed together); the curve takes the scaling section's row, the first.
            if (row["code"], row["model"], n) in seen:
                continue
            seen.add((row["code"], row["model"], n))
            series[(row["code"], row["model"])].append(
                (n, float(row["cpu_rate"]), float(row["peak_rss_bytes"]) / n))
    if not series:
        sys.exit("no single-thread rows in " + sys.argv[1])
    fig, (rate_ax, mem_ax) = plt.subplots(1, 2, figsize=(11, 4.2))
    for index, ((code, model), points) in enumerate(sorted(series.items())):
        points.sort()
        color = f"C{index}"  # the same series has the same colour in both panels
        n = [p[0] for p in points]
        style = "-o" if code == "shearcell" else "--s"
        label = f"{code} {model}"
        rate_ax.loglog(n, [p[1] for p in points], style, color=color, label=label)
        if model in ("full", "hertz_tangential"):
            mem_ax.loglog(n, [p[2] for p in points], style, color=color, label=label)
    rate_ax.set_xlabel("discs N")
    rate_ax.set_ylabel("particle-steps per CPU second (1 thread)")
    rate_ax.set_title("throughput of the shear stage")
    rate_ax.grid(True, which="both", alpha=0.3)
    rate_ax.legend(fontsize=8)
    mem_ax.axhline(300, color="grey", lw=0.8, ls=":", label="target 300 B/disc")
    mem_ax.set_xlabel("discs N")
    mem_ax.set_ylabel("peak RSS / N  [bytes per disc]")
    mem_ax.set_title("memory of the whole process")
    mem_ax.grid(True, which="both", alpha=0.3)
    mem_ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()

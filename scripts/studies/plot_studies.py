#!/usr/bin/env python3
"""Figures of docs/reproduction.md from the study tables (docs/data/*/*.csv).

  /usr/bin/python3 scripts/studies/plot_studies.py --data docs/data --out docs/figures

mu0.png: mu*(mu_c = 0) for each variant of the model, with the paper's 0.249.
readings.png: mu*(mu_c) for each reading of the threshold, with the paper's fit.
readings_blocked.png: blocked fraction and <|omega|>/gamma_dot against mu_c.
Only what the tables hold is drawn; a missing table is skipped with a message.
--markdown prints the tables of docs/reproduction.md from the same CSVs.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PAPER_MU0 = 0.249


def paper_fit(x):
    return 0.292 - 0.043 * math.exp(-12 * x)


def rows(path):
    with open(path) as f:
        return [r for r in csv.DictReader(f) if r.get("status") == "succeeded"]


def number(r, key):
    try:
        v = float(r.get(key, "nan"))
    except ValueError:
        return math.nan
    return v


def plot_mu0(table, out):
    names = [r["variant"] for r in table]
    y = [number(r, "mu_star") for r in table]
    e = [number(r, "mu_star_err") for r in table]
    fig, ax = plt.subplots(figsize=(8, 0.32 * len(names) + 1.2))
    ax.errorbar(y, range(len(names)), xerr=e, fmt="o", color="C0", capsize=3)
    ax.axvline(PAPER_MU0, color="C3", ls="--", label="paper: mu*(0) = 0.249")
    ax.set_yticks(range(len(names)), names)
    ax.invert_yaxis()
    ax.set_xlabel("mu* over strain 0.3-1 (error bars: 3 standard errors)")
    ax.set_title("What sets mu*(mu_c = 0): one setting changed at a time (256 discs unless named)")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def reading_series(table, base):
    series = {}
    for r in table:
        name = r["variant"]
        if "_dt" in name:  # the dt check of omega_only: not a point of a mu_c series
            continue
        reading, _, mu_c = name.rpartition("_")
        series.setdefault(reading, []).append((float(mu_c), r))
    if base:
        for reading in series:
            series[reading].append((0.0, base))
    for reading in series:
        series[reading].sort(key=lambda p: p[0])
    return series


def plot_readings(table, base, out, out_blocked):
    series = reading_series(table, base)
    xs = [0.005 * k for k in range(0, 401)]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, (reading, pts) in enumerate(sorted(series.items())):
        x = [max(p[0], 1e-3) for p in pts]
        ax.errorbar(x, [number(p[1], "mu_star") for p in pts],
                    yerr=[number(p[1], "mu_star_err") for p in pts], fmt="o-", ms=4,
                    capsize=2, color=f"C{k}", label=reading)
    ax.plot([max(x, 1e-3) for x in xs], [paper_fit(x) for x in xs], "k--", label="paper's fit")
    ax.set_xscale("log")
    ax.set_xlabel("mu_c (mu_c = 0 drawn at 1e-3)")
    ax.set_ylabel("mu* (Lees-Edwards, 256 discs)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for k, (reading, pts) in enumerate(sorted(series.items())):
        x = [max(p[0], 1e-3) for p in pts]
        a1.plot(x, [number(p[1], "blocked_fraction") for p in pts], "o-", ms=4, color=f"C{k}",
                label=reading)
        # <|omega|> / gamma_dot: gamma_dot = I sqrt(sigma/rho) / <d>; with I, sigma, rho, <d>
        # from the run (sigma = rho = 1) the ratio is <|omega|> <d> / I.
        a2.plot(x, [number(p[1], "mean_abs_omega") * mean_d(p[1]) / number(p[1], "inertial_number")
                    for p in pts], "o-", ms=4, color=f"C{k}", label=reading)
    for a, label in ((a1, "blocked fraction"), (a2, "<|omega|> / gamma_dot")):
        a.set_xscale("log")
        a.set_xlabel("mu_c")
        a.set_ylabel(label)
    a1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_blocked, dpi=110)
    plt.close(fig)


def mean_d(_row):
    # uniform_mass radii in [0.25, 1]: <d> = 2 <R>, <R> = Rmin Rmax ln(Rmax/Rmin) / (Rmax - Rmin)
    return 2 * 0.25 * 1.0 * math.log(4) / 0.75


def fmt(r, key, digits=3):
    v, e = number(r, key), number(r, key + "_err")
    if math.isnan(v):
        return "–"
    return f"{v:.{digits}f} ± {e:.{digits}f}" if not math.isnan(e) else f"{v:.{digits}f}"


def markdown(mu0, readings):
    if mu0:
        print("| variant | what | μ* (wall or bulk) | μ*_bulk | q/p | ν (bulk) | z | z no rattlers | a | ⟨\\|ω\\|⟩ | wall s |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for r in mu0:
            print(f"| {r['variant']} | {r['what']} | {fmt(r, 'mu_star')} | {fmt(r, 'mu_star_bulk')} | "
                  f"{fmt(r, 'q_over_p')} | {fmt(r, 'solid_fraction_bulk')} | {fmt(r, 'coordination', 2)} | "
                  f"{fmt(r, 'coordination_no_rattlers', 2)} | {fmt(r, 'anisotropy')} | "
                  f"{number(r, 'mean_abs_omega'):.4f} | {r['wall_seconds']} |")
        print()
    if readings:
        print("| run | μ* | blocked fraction | ⟨\\|ω\\|⟩ | q/p | z | a |")
        print("|---|---|---|---|---|---|---|")
        for r in readings:
            print(f"| {r['variant']} | {fmt(r, 'mu_star')} | {number(r, 'blocked_fraction'):.2f} | "
                  f"{number(r, 'mean_abs_omega'):.4f} | {fmt(r, 'q_over_p')} | "
                  f"{fmt(r, 'coordination', 2)} | {fmt(r, 'anisotropy')} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="docs/data")
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--markdown", action="store_true", help="print the tables, draw nothing")
    args = ap.parse_args()
    if args.markdown:
        paths = [os.path.join(args.data, s, s + ".csv") for s in ("mu0", "readings")]
        markdown(*[rows(p) if os.path.exists(p) else [] for p in paths])
        return 0
    os.makedirs(args.out, exist_ok=True)
    mu0 = os.path.join(args.data, "mu0", "mu0.csv")
    base = None
    if os.path.exists(mu0):
        table = rows(mu0)
        plot_mu0(table, os.path.join(args.out, "mu0.png"))
        base = next((r for r in table if r["variant"] == "base"), None)
        print(f"plot_studies: {len(table)} variants -> mu0.png")
    else:
        print(f"plot_studies: no {mu0}, mu0.png skipped", file=sys.stderr)
    readings = os.path.join(args.data, "readings", "readings.csv")
    if os.path.exists(readings):
        table = rows(readings)
        plot_readings(table, base, os.path.join(args.out, "readings.png"),
                      os.path.join(args.out, "readings_blocked.png"))
        print(f"plot_studies: {len(table)} runs -> readings.png, readings_blocked.png")
    else:
        print(f"plot_studies: no {readings}, readings.png skipped", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

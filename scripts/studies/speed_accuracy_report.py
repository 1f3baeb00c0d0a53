#!/usr/bin/env python3
"""The speed-accuracy study's figure and tables, from docs/data/speed/speed.csv.

  /usr/bin/python3 scripts/studies/speed_accuracy_report.py --data docs/data --out docs/figures
  /usr/bin/python3 scripts/studies/speed_accuracy_report.py --markdown   # docs/speed-accuracy.md

Each row of the table is one run of `run_study.py speed` (one knob changed from one of the
four bases). A knob's reference is its most accurate run in the table: the smallest
dt_fraction, the stiffest contacts, the smallest I, the most discs (the base when nothing
better has run yet). For each run and each of mu*, z, a and the solid fraction this prints
the relative difference from the reference and that difference in units of the combined
error bar (the table's errors are 3 standard errors; a |z| below 1 is within the noise).
The cost is the run's wall seconds and its particle-steps (steps x discs, what the figure
uses: wall times on a shared machine are noisy). The figure draws, against the
cost, the largest of the four differences in error bars, one panel per base, one line per knob.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

QUANTITIES = [("mu_star_bulk", "mu*"), ("coordination", "z"), ("anisotropy", "a"),
              ("solid_fraction_bulk", "solid fraction")]
# knob -> (how its value is written in the variant name, which value is most accurate)
KNOBS = {"dt": min, "k": max, "I": min, "N": max}
BASE_VALUE = {"dt": 0.02, "k": 1.0, "I": 1e-3, "N": 1024}
KNOB_LABEL = {"dt": "dt_fraction", "k": "stiffness factor", "I": "inertial number I",
              "N": "disc count N"}


def number(row, key):
    try:
        return float(row.get(key, "nan"))
    except (TypeError, ValueError):
        return math.nan


def parse(variant):
    """'le_mu0.5_dt0.05' -> ('le_mu0.5', 'dt', 0.05); the base -> (base, None, None)."""
    head, _, tail = variant.rpartition("_")
    if tail == "base":
        return head, None, None
    for knob in KNOBS:
        if tail.startswith(knob):
            try:
                return head, knob, float(tail[len(knob):])
            except ValueError:
                pass
    return None, None, None


def load(path):
    with open(path) as f:
        table = [r for r in csv.DictReader(f)]
    runs = {}
    for r in table:
        base, knob, value = parse(r["variant"])
        if base is None:
            continue
        runs.setdefault(base, []).append((knob, value, r))
    return runs


def series(base_runs, knob):
    """The runs of one knob with the base placed at its value, sorted by value; only
    succeeded runs carry numbers (a failed one is kept so the table shows it)."""
    out = [(value, r) for k, value, r in base_runs if k == knob]
    out += [(BASE_VALUE[knob], r) for k, _, r in base_runs if k is None]
    return sorted(out, key=lambda t: t[0])


def compare(row, ref):
    out = {}
    for key, _ in QUANTITIES:
        x, xr = number(row, key), number(ref, key)
        e, er = number(row, key + "_err"), number(ref, key + "_err")
        rel = (x - xr) / abs(xr) if xr else math.nan
        z = (x - xr) / math.hypot(e, er) if math.hypot(e, er) > 0 else math.nan
        out[key] = (x, e, rel, z)
    return out


def cost(row):
    """Wall seconds (noisy on a shared machine) and particle-steps (deterministic): the
    steps of the whole run (compression and shear) times its disc count."""
    _, knob, value = parse(row["variant"])
    discs = value if knob == "N" else BASE_VALUE["N"]
    return number(row, "wall_seconds"), number(row, "steps") * discs


def markdown(runs):
    lines = []
    for base in sorted(runs):
        lines.append(f"### {base}\n")
        for knob, best in KNOBS.items():
            s = series(runs[base], knob)
            good = [(v, r) for v, r in s if r["status"] == "succeeded"]
            if len(good) < 2:
                continue
            ref_value = best(v for v, _ in good)
            ref = next(r for v, r in good if v == ref_value)
            lines.append(f"{KNOB_LABEL[knob]} (reference {ref_value:g}):\n")
            head = "| value | status | wall s | particle-steps |" + "".join(
                f" {label} | Δ{label} (rel, z) |" for _, label in QUANTITIES)
            lines.append(head)
            lines.append("|" + "---|" * (4 + 2 * len(QUANTITIES)))
            for v, r in s:
                wall, steps = cost(r)
                cells = [f"{v:g}", r["status"], f"{wall:.0f}", f"{steps:.3g}"]
                if r["status"] == "succeeded":
                    for key, _ in QUANTITIES:
                        x, e, rel, z = compare(r, ref)[key]
                        cells.append(f"{x:.4g} ± {e:.2g}")
                        cells.append("ref" if r is ref else f"{rel:+.1%}, {z:+.1f}")
                else:
                    cells += ["", ""] * len(QUANTITIES)
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
    return "\n".join(lines)


def plot(runs, out):
    bases = sorted(runs)
    cols = min(2, len(bases))
    rows_ = (len(bases) + cols - 1) // cols
    fig, axes = plt.subplots(rows_, cols, figsize=(6 * cols, 4.5 * rows_), squeeze=False)
    flat = [ax for row in axes for ax in row]
    for ax in flat[len(bases):]:
        ax.set_visible(False)
    for ax, base in zip(flat, bases):
        for n, (knob, best) in enumerate(KNOBS.items()):
            good = [(v, r) for v, r in series(runs[base], knob) if r["status"] == "succeeded"]
            if len(good) < 2:
                continue
            ref_value = best(v for v, _ in good)
            ref = next(r for v, r in good if v == ref_value)
            # The largest departure over mu*, z, a and the solid fraction, in error bars:
            # mu* alone is too noisy to tell the knobs apart (all of its departures are
            # inside its error bars), z and the solid fraction are not.
            pts = sorted((cost(r)[1],
                          max(abs(compare(r, ref)[key][3]) for key, _ in QUANTITIES), v)
                         for v, r in good if r is not ref)
            if not pts:
                continue
            color = f"C{n}"
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=color,
                    label=f"{KNOB_LABEL[knob]} (ref {ref_value:g})")
            for work, z, v in pts:
                ax.annotate(f"{v:g}", (work, z), textcoords="offset points", xytext=(3, 3),
                            fontsize=7)
        ax.axhline(1, color="grey", ls=":", lw=0.8)
        ax.axhline(2, color="grey", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_title(base)
        ax.set_xlabel("particle-steps of the run (compression and shear)")
        ax.set_ylabel("largest |difference| / error bar\n(over mu*, z, a, solid fraction)")
        ax.legend(fontsize=7, loc="best")
    fig.suptitle("Speed against accuracy on the paper's scene (1024 discs unless N varies):\n"
                 "each run against its knob's most accurate run; dotted 1, dashed 2 error bars "
                 "(3 standard errors each)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="docs/data")
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--markdown", action="store_true", help="print the tables instead")
    args = ap.parse_args()
    path = os.path.join(args.data, "speed", "speed.csv")
    if not os.path.exists(path):
        print(f"speed_accuracy_report: no table at {path}; run "
              "scripts/studies/run_study.py speed first", file=sys.stderr)
        return 1
    runs = load(path)
    if args.markdown:
        print(markdown(runs))
        return 0
    os.makedirs(args.out, exist_ok=True)
    target = os.path.join(args.out, "speed_accuracy.png")
    plot(runs, target)
    print(f"speed_accuracy_report: wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

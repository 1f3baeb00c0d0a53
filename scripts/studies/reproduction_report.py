#!/usr/bin/env python3
"""The paper's 1024-disc study (docs/reproduction.md): seed means, the fit of mu*(mu_c),
figures and tables, from the tables reproduce_paper.py writes; and a check of those
tables against the stored trajectories.

  /usr/bin/python3 scripts/studies/reproduction_report.py                  # fits.csv + figures
  /usr/bin/python3 scripts/studies/reproduction_report.py --markdown       # + the doc's tables
  /usr/bin/python3 scripts/studies/reproduction_report.py --check DATA_DIR [DATA_DIR ...]

--check reads every job's trajectory.h5 under the daemons' data directories (DATA_DIR/jobs/ID)
and recomputes, from the stored stress tensor and strain, what the service's analysis
reported: mu*_bulk = -(sigma_xy / sigma_yy) with sigma_xy the component that balances the
wall traction (sum f_x l_y), its mean over the critical-state window, and the shear rate
(the slope of strain against time), then writes trajectory_check.csv beside the table and
prints the largest difference. ⟨|omega|⟩/gamma_dot uses that shear rate.

Error bars are 3 standard errors (the paper's convention): for a mean over seeds the larger
of 3 x the standard error of the seed means and the combined error of the seeds; the fit's
parameter errors are on the same scale.
"""
import argparse
import csv
import math
import os
import sys
from collections import defaultdict

PAPER = {"A": 0.292, "B": 0.043, "C": 12.0, "alpha": -0.16, "beta": 0.93, "z": 4.1}
QUANTITIES = ["mu_star", "mu_star_bulk", "q_over_p", "blocked_fraction", "mean_abs_omega",
              "coordination", "coordination_no_rattlers", "anisotropy", "solid_fraction",
              "solid_fraction_bulk", "sliding_fraction"]
SCALARS = ["z_before_shear", "z_before_shear_no_rattlers", "alpha_normal", "beta_normal",
           "transient_hardness", "profile_slope"]


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def read_rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def write_rows(path, rows):
    if not rows:
        return
    fields = []
    for row in rows:
        fields += [k for k in row if k not in fields]
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    os.replace(path + ".tmp", path)


def usable(row):
    return row.get("state") == "succeeded" and str(row.get("reached")) == "True"


def series_key(row):
    return (int(row.get("discs") or 1024), float(row.get("dt_fraction") or 0.02),
            row["geometry"], row["reading"])


def mean_over_seeds(values, errors):
    """Mean of per-seed values and its error bar (3 standard errors, see the module doc)."""
    pairs = [(v, e) for v, e in zip(values, errors) if not math.isnan(v)]
    if not pairs:
        return math.nan, math.nan, 0
    vs = [v for v, _ in pairs]
    mean = sum(vs) / len(vs)
    spread = (3 * math.sqrt(sum((v - mean) ** 2 for v in vs) / (len(vs) - 1) / len(vs))
              if len(vs) > 1 else 0.0)
    es = [e for _, e in pairs if not math.isnan(e) and e > 0]
    within = math.sqrt(sum(e * e for e in es)) / len(es) if es else 0.0
    return mean, max(spread, within), len(vs)


def seed_means(rows):
    """{series key: {mu_c: {quantity: (mean, error, seeds)}}} over the usable rows."""
    groups = defaultdict(lambda: defaultdict(list))
    for row in rows:
        if usable(row):
            groups[series_key(row)][float(row["mu_c"])].append(row)
    out = {}
    for key, by_value in groups.items():
        out[key] = {}
        for mu_c, runs in sorted(by_value.items()):
            entry = {"seeds": sorted(int(r["seed"]) for r in runs)}
            for q in QUANTITIES:
                entry[q] = mean_over_seeds([number(r.get(q)) for r in runs],
                                           [number(r.get(q + "_err")) for r in runs])
            for q in SCALARS:
                entry[q] = mean_over_seeds([number(r.get(q)) for r in runs], [math.nan] * len(runs))
            out[key][mu_c] = entry
    return out


def saturating_fit(x, y, err):
    """Weighted least squares of A - B exp(-C x): a grid over C in (0, 200] (the model is
    linear in A, B for fixed C, so the grid finds the global minimum), then the parameter
    errors from the inverse of J^T W J at the minimum (on the points' error scale). The same
    model as the service's sweep fit. None with fewer than 4 points."""
    if len(x) < 4:
        return None
    w = [1 / (e * e) if e > 0 else 1.0 for e in err]
    best = None
    for k in range(1, 4001):
        c = 0.05 * k
        g = [math.exp(-c * xi) for xi in x]
        sw, sg = sum(w), sum(wi * gi for wi, gi in zip(w, g))
        sgg = sum(wi * gi * gi for wi, gi in zip(w, g))
        sy = sum(wi * yi for wi, yi in zip(w, y))
        syg = sum(wi * yi * gi for wi, yi, gi in zip(w, y, g))
        det = sw * sgg - sg * sg
        if det <= 0:
            continue
        a = (sy * sgg - syg * sg) / det
        b = -(sw * syg - sg * sy) / det
        chi2 = sum(wi * (yi - (a - b * gi)) ** 2 for wi, yi, gi in zip(w, y, g))
        if best is None or chi2 < best[3]:
            best = (a, b, c, chi2)
    if best is None:
        return None
    a, b, c, chi2 = best
    # J rows: d(model)/d(A, B, C) = (1, -e^{-Cx}, B x e^{-Cx}).
    jtj = [[0.0] * 3 for _ in range(3)]
    for xi, wi in zip(x, w):
        g = math.exp(-c * xi)
        row = (1.0, -g, b * xi * g)
        for i in range(3):
            for j in range(3):
                jtj[i][j] += wi * row[i] * row[j]
    cov = invert3(jtj)
    errors = [math.sqrt(cov[i][i]) if cov and cov[i][i] >= 0 else math.nan for i in range(3)]
    at_edge = c <= 0.05 or c >= 200
    return {"A": a, "A_err": errors[0], "B": b, "B_err": errors[1], "C": c, "C_err": errors[2],
            "chi2_reduced": chi2 / max(1, len(x) - 3),
            "converged": not at_edge and not any(math.isnan(e) for e in errors)}


def invert3(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if abs(det) < 1e-300:
        return None
    return [[(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det],
            [(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det],
            [(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det]]


def fits(means):
    out = []
    for (discs, dt, geometry, reading), by_value in sorted(means.items()):
        xs = [v for v, e in by_value.items() if not math.isnan(e["mu_star"][0])]
        fit = saturating_fit(xs, [by_value[v]["mu_star"][0] for v in xs],
                             [by_value[v]["mu_star"][1] for v in xs])
        seeds = sorted({s for v in xs for s in by_value[v]["seeds"]})
        out.append({"discs": discs, "dt_fraction": dt, "geometry": geometry, "reading": reading,
                    "points": len(xs), "seeds": " ".join(map(str, seeds)),
                    **(fit or {"A": None, "B": None, "C": None, "chi2_reduced": None,
                               "converged": False})})
    return out


def profile(summary, geometry):
    """The profile the analysis judges homogeneity on (walls: the translation between
    frames; Lees-Edwards: the velocity profile), from a job's summary."""
    if geometry.startswith("walls") and summary.get("translation_profile"):
        return summary["translation_profile"]
    return summary.get("velocity_profile") or {}


def check_trajectories(rows, data_dirs):
    """Recompute the window means from each stored trajectory (see the module doc)."""
    import h5py  # Debian's python3-h5py, only where --check is asked for
    import numpy as np
    import json
    found = {}
    for d in data_dirs:
        jobs = os.path.join(d, "jobs")
        for job_id in os.listdir(jobs) if os.path.isdir(jobs) else []:
            found[job_id] = os.path.join(jobs, job_id, "trajectory.h5")
    out = []
    for row in rows:
        path = found.get(row.get("job_id"))
        if not usable(row) or not path or not os.path.exists(path):
            continue
        begin, end = (float(v) for v in row["window"].split("-", 1))
        with h5py.File(path, "r") as f:
            o = f["observables"]
            strain = o["strain/value"][:]
            time = o["strain/time"][:]
            stage = o["stage_index/value"][:]
            sigma = o["stress/value"][:] + o["stress_kinetic/value"][:]
            omega = o["mean_abs_omega/value"][:]
            q_over_p = o["q_over_p/value"][:] if "q_over_p" in o else None
        window = (stage == stage.max()) & (strain >= begin - 1e-12) & (strain <= end + 1e-12)
        mu_bulk = float(np.mean(-sigma[window, 0, 1] / sigma[window, 1, 1]))
        mu_yx = float(np.mean(-sigma[window, 1, 0] / sigma[window, 1, 1]))
        rate = float(np.polyfit(time[window], strain[window], 1)[0])
        status = os.path.join(os.path.dirname(path), "status.json")
        with open(status) as f:
            shape = profile(json.load(f).get("summary") or {}, row["geometry"])
        out.append({"job_id": row["job_id"], "geometry": row["geometry"], "seed": row["seed"],
                    "mu_c": row["mu_c"], "records": int(window.sum()),
                    "mu_star_bulk_service": number(row["mu_star_bulk"]),
                    "mu_star_bulk_file": mu_bulk, "mu_star_from_sigma_yx": mu_yx,
                    "mu_star_wall_service": number(row["mu_star"]),
                    "shear_rate_file": rate,
                    "ramp_end_strain": ramp_end(strain[stage == stage.max()],
                                                q_over_p[stage == stage.max()])
                    if q_over_p is not None else math.nan,
                    "omega_over_shear_rate": float(np.mean(omega[window])) / rate,
                    "profile_slope": shape.get("slope"), "profile_residual": shape.get("residual"),
                    "profile_homogeneous": shape.get("homogeneous")})
    return out


def ramp_end(strain, q_over_p):
    """Where the loading ramp ends by the detector's rule (core/analysis/README.md): the
    first record whose q/p reaches the mean of the last half of the run less 3 times the
    records' scatter about a line there. A window that starts before it holds the ramp."""
    import numpy as np
    ref = strain >= strain[0] + 0.5 * (strain[-1] - strain[0])
    slope, intercept = np.polyfit(strain[ref], q_over_p[ref], 1)
    sigma = float(np.std(q_over_p[ref] - (slope * strain[ref] + intercept), ddof=2))
    level = float(np.mean(q_over_p[ref])) - 3 * sigma
    reached = np.nonzero(q_over_p >= level)[0]
    return float(strain[reached[0]]) if reached.size else math.nan


def plot(means, fit_rows, curves, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(out_dir, exist_ok=True)
    grid = [i * 0.01 for i in range(201)]
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for k, (key, by_value) in enumerate(sorted(means.items())):
        discs, dt, geometry, reading = key
        xs = sorted(by_value)
        label = f"{geometry}, {reading}, {discs} discs, dt {dt:g}"
        ax.errorbar(xs, [by_value[v]["mu_star"][0] for v in xs],
                    yerr=[by_value[v]["mu_star"][1] for v in xs], fmt="o", color=f"C{k}",
                    capsize=3, label=label)
        fit = next((f for f in fit_rows if (f["discs"], f["dt_fraction"], f["geometry"],
                                             f["reading"]) == key and f.get("A") is not None), None)
        if fit and fit["converged"]:
            ax.plot(grid, [fit["A"] - fit["B"] * math.exp(-fit["C"] * x) for x in grid],
                    color=f"C{k}", lw=1)
    ax.plot(grid, [PAPER["A"] - PAPER["B"] * math.exp(-PAPER["C"] * x) for x in grid],
            "k--", label="paper: 0.292 - 0.043 exp(-12 mu_c)")
    ax.set_xscale("symlog", linthresh=0.01)
    ax.set_xlabel("mu_c")
    ax.set_ylabel("mu* in the critical state (3 standard errors)")
    ax.set_title("mu*(mu_c): seed means and the fit A - B exp(-C mu_c)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "reproduction_mu_star.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for k, (key, by_value) in enumerate(sorted(means.items())):
        xs = sorted(by_value)
        label = f"{key[2]}, {key[3]}"
        axes[0].errorbar(xs, [by_value[v]["blocked_fraction"][0] for v in xs],
                         yerr=[by_value[v]["blocked_fraction"][1] for v in xs], fmt="o-",
                         color=f"C{k}", capsize=3, label=label)
        ratio = [by_value[v].get("omega_over_shear_rate", (math.nan,))[0] for v in xs]
        axes[1].plot(xs, ratio, "o-", color=f"C{k}", label=label)
    for ax, what in zip(axes, ["blocked fraction", "<|omega|> / shear rate"]):
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set_xlabel("mu_c")
        ax.set_ylabel(what)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "reproduction_blocked.png"), dpi=110)
    plt.close(fig)

    geometries = sorted({c["geometry"] for c in curves})
    if geometries:
        fig, axes = plt.subplots(1, len(geometries), figsize=(5.5 * len(geometries), 4),
                                 squeeze=False)
        for ax, geometry in zip(axes[0], geometries):
            chosen = [0.0, 0.05, 0.2, 2.0]
            for k, mu_c in enumerate(chosen):
                pts = sorted((number(c["strain"]), number(c["q_over_p"])) for c in curves
                             if c["geometry"] == geometry and c["reading"] == "default"
                             and int(c["seed"]) == 1 and float(c["mu_c"]) == mu_c)
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], color=f"C{k}", lw=0.8,
                            label=f"mu_c = {mu_c:g}")
            ax.set_xlabel("shear strain")
            ax.set_ylabel("q/p")
            ax.set_title(f"{geometry}, seed 1, default reading")
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "reproduction_q_over_p.png"), dpi=110)
        plt.close(fig)


def cell(entry, digits=3):
    mean, err, _ = entry
    if math.isnan(mean):
        return "–"
    return f"{mean:.{digits}f} ± {err:.{digits}f}" if err > 0 else f"{mean:.{digits}f}"


def markdown(means, fit_rows):
    lines = []
    for key, by_value in sorted(means.items()):
        discs, dt, geometry, reading = key
        lines += [f"**{geometry}, reading `{reading}`, {discs} discs, dt_fraction {dt:g}**", "",
                  "| μ_c | seeds | μ* | μ*_bulk | q/p | blocked | ⟨\\|ω\\|⟩/γ̇ | z | z no rattlers "
                  "| a | ν | ν grains | α | β | hardness | profile slope (homogeneous) |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for mu_c, e in sorted(by_value.items()):
            lines.append(
                f"| {mu_c:g} | {' '.join(map(str, e['seeds']))} | {cell(e['mu_star'])} | "
                f"{cell(e['mu_star_bulk'])} | {cell(e['q_over_p'])} | {cell(e['blocked_fraction'], 2)} | "
                f"{cell(e.get('omega_over_shear_rate', (math.nan, 0, 0)), 3)} | "
                f"{cell(e['coordination'], 2)} | {cell(e['coordination_no_rattlers'], 2)} | "
                f"{cell(e['anisotropy'])} | {cell(e['solid_fraction'])} | "
                f"{cell(e['solid_fraction_bulk'])} | {cell(e['alpha_normal'], 2)} | "
                f"{cell(e['beta_normal'], 2)} | {cell(e['transient_hardness'], 0)} | "
                f"{cell(e.get('profile_slope', (math.nan, 0, 0)), 2)}"
                + (f" ({e['homogeneous'][0]} of {e['homogeneous'][1]})" if "homogeneous" in e else "")
                + " |")
        # The prepared packing is one per seed: the same z in every row of a seed.
        first = by_value[min(by_value)]
        lines += ["", f"Prepared packings (end of the frictionless compression, seeds "
                      f"{' '.join(map(str, first['seeds']))}): z = {cell(first['z_before_shear'], 2)}, "
                      f"without rattlers {cell(first['z_before_shear_no_rattlers'], 2)}.", ""]
    lines += ["| series | points | seeds | A | B | C | χ²_red | converged |",
              "|---|---|---|---|---|---|---|---|"]
    for f in fit_rows:
        if f.get("A") is None:
            lines.append(f"| {f['geometry']} {f['reading']} | {f['points']} | {f['seeds']} "
                         "| – | – | – | – | no |")
            continue
        lines.append(f"| {f['geometry']} {f['reading']} ({f['discs']} discs, dt {f['dt_fraction']:g}) "
                     f"| {f['points']} | {f['seeds']} | {f['A']:.3f} ± {f['A_err']:.3f} "
                     f"| {f['B']:.3f} ± {f['B_err']:.3f} | {f['C']:.1f} ± {f['C_err']:.1f} "
                     f"| {f['chi2_reduced']:.2f} | {'yes' if f['converged'] else 'no'} |")
    lines.append("| paper | 12 | – | 0.292 ± 0.001 | 0.043 ± 0.001 | 12 ± 1 | – | – |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="docs/data/reproduction")
    ap.add_argument("--figures", default="docs/figures")
    ap.add_argument("--markdown", action="store_true", help="print the tables of docs/reproduction.md")
    ap.add_argument("--check", nargs="+", metavar="DATA_DIR",
                    help="recompute the table's window means from the jobs' stored trajectories")
    ap.add_argument("--no-figures", action="store_true")
    args = ap.parse_args()
    table = read_rows(os.path.join(args.data, "reproduction.csv"))
    if not table:
        sys.exit(f"reproduction_report: no table at {args.data}/reproduction.csv "
                 "(run scripts/reproduce_paper.sh first)")
    check_path = os.path.join(args.data, "trajectory_check.csv")
    if args.check:
        starts = {r["job_id"]: float(r["window"].split("-")[0]) for r in table if usable(r)}
        checked = {c["job_id"]: c for c in read_rows(check_path) if c["job_id"] in starts}
        checked.update({c["job_id"]: c for c in check_trajectories(table, args.check)})
        write_rows(check_path, list(checked.values()))
        worst = max(abs(number(c["mu_star_bulk_file"]) - number(c["mu_star_bulk_service"]))
                    for c in checked.values())
        walls = [abs(number(c["mu_star_wall_service"]) - number(c["mu_star_bulk_file"]))
                 for c in checked.values() if c["geometry"].startswith("walls")]
        on_ramp = [c["job_id"] for c in checked.values()
                   if number(c.get("ramp_end_strain")) > starts[c["job_id"]] + 1e-9]
        print(f"windows that start on the loading ramp: {len(on_ramp)} {' '.join(on_ramp)}")
        print(f"checked {len(checked)} jobs against their trajectories: largest "
              f"|mu*_bulk(file) - mu*_bulk(service)| = {worst:.2e}"
              + (f"; walls: largest |mu*(wall) - mu*_bulk(file)| = {max(walls):.4f}" if walls else ""))
    means = seed_means(table)
    # What only the stored files give: the shear rate (so <|omega|>/gamma_dot) and the profile.
    checks = {c["job_id"]: c for c in read_rows(check_path)}
    for key, by_value in means.items():
        for mu_c, entry in by_value.items():
            runs = [checks[r["job_id"]] for r in table if usable(r) and series_key(r) == key
                    and float(r["mu_c"]) == mu_c and r["job_id"] in checks]
            for q in ("omega_over_shear_rate", "profile_slope"):
                values = [number(c.get(q)) for c in runs]
                if values:
                    entry[q] = mean_over_seeds(values, [math.nan] * len(values))
            if runs:
                entry["homogeneous"] = (sum(str(c.get("profile_homogeneous")) == "True"
                                            for c in runs), len(runs))
    fit_rows = fits(means)
    write_rows(os.path.join(args.data, "fits.csv"), fit_rows)
    for f in fit_rows:
        print(f"fit {f['geometry']} {f['reading']} ({f['discs']} discs, dt {f['dt_fraction']:g}, "
              f"seeds {f['seeds']}, {f['points']} points): A={f['A']} B={f['B']} C={f['C']}")
    if not args.no_figures:
        plot(means, fit_rows, read_rows(os.path.join(args.data, "q_over_p_strain.csv")), args.figures)
    if args.markdown:
        print(markdown(means, fit_rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())

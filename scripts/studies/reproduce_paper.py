#!/usr/bin/env python3
"""The paper's mu_c study through shearcelld and the Python client.

For each geometry (Lees-Edwards, walls, walls_polydisperse: walls of discs with the
grains' radii, rougher than the paper's row of mean-radius discs) and seed: one preparation job compresses a fresh
packing (frictionless, to sigma_conf and rest); then one sweep over mu_c starts every
value from that packing (`particles.from_job`) and shears it. The table (one row per
geometry, reading, mu_c and seed, with the critical-state means and their error bars)
goes to OUT/reproduction.csv, the fits over the seeds to OUT/fits.csv; the elapsed time
is printed. Nothing is computed here that the service did not report, except the mean
over seeds and the fit of those means (the same model as the service's sweep fit).

Resumable, so that the study can run in parts over several sessions: a (geometry, reading,
seed, mu_c, discs, dt_fraction, stop rule) already in OUT/reproduction.csv with a succeeded
job that reached its window is not run again (a different --strain alone runs nothing anew); new rows
are added as each sweep ends, and the fits are recomputed from the whole table. q/p against
strain (every record of the shear, the transient and its peak) goes to OUT/q_over_p_strain.csv.

  /usr/bin/python3 scripts/studies/reproduce_paper.py --url http://127.0.0.1:8080 \
      --discs 1024 --seeds 1,2,3 --out docs/data/reproduction
"""
import argparse
import copy
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "client", "python"))
from shearcell import Client  # noqa: E402
from shearcell.errors import ServiceUnavailable  # noqa: E402

import reproduction_report as report  # noqa: E402  (beside this script)
from reproduction_report import read_rows, write_rows  # noqa: E402

PAPER_MU_C = [0, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 1, 2]
QUANTITIES = ["mu_star", "mu_star_bulk", "q_over_p", "blocked_fraction", "mean_abs_omega",
              "inertial_number", "coordination", "coordination_no_rattlers",
              "coordination_free", "anisotropy", "solid_fraction", "solid_fraction_bulk",
              "sliding_fraction"]
READINGS = {"default": {}, "magnitude_of_sum": {"force_sum": "magnitude_of_sum"},
            "omega_only": {"reset": "omega_only"}, "sliding_only": {"torque": "sliding_only"},
            "lever_R_ij": {"lever": "R_ij"}, "torque_only": {"reset": "torque_only"}}

CONTACT = {
    "normal": {"model": "hertz", "stiffness": 1.0e4, "damping": 50.0},
    "tangential": {"stiffness": 8.0e3, "damping": 25.0, "mu_static": 0.4, "mu_dynamic": 0.32},
    "rolling": {"stiffness": 2.0e3, "damping": 10.0, "mu_static": 0.1, "mu_dynamic": 0.08},
}
BOUNDARY = {"lees_edwards": {"type": "lees_edwards", "confining_pressure": 1.0},
            "walls": {"type": "walls", "confining_pressure": 1.0},
            "walls_polydisperse": {"type": "walls", "confining_pressure": 1.0,
                                   "wall_discs": "polydisperse"}}


def preparation(geometry, discs, seed, dt_fraction):
    until = {"kinetic_energy_per_disc": 1.0e-8}
    if geometry == "lees_edwards":
        until["pressure_tolerance"] = 0.01
    return {
        "name": f"prepare-{geometry}-{discs}-seed{seed}",
        "seed": seed,
        "particles": {"count": discs,
                      "radius": {"distribution": "uniform_mass", "min": 0.25, "max": 1.0},
                      "density": 1.0},
        "contact": {"normal": CONTACT["normal"]},
        "boundary": BOUNDARY[geometry],
        "protocol": [{"stage": "compress", "until": until}],
        "integration": {"dt_fraction": dt_fraction, "max_overlap": 0.5},
        "output": {"observables_every": {"steps": 5000}},
    }


def shear_scene(prep_id, geometry, strain, reading, dt_fraction, until):
    contact = copy.deepcopy(CONTACT)
    contact["rotation_threshold"] = {"mu_c": 0.0, **READINGS[reading]}
    boundary = dict(BOUNDARY[geometry])
    if boundary["type"] == "walls":  # the packing brings its walls
        boundary = {"type": "walls", "confining_pressure": 1.0}
    return {
        "name": f"paper-{geometry}-{reading}",
        "particles": {"from_job": prep_id},
        "contact": contact,
        "boundary": boundary,
        "protocol": [{"stage": "shear", "inertial_number": 1.0e-3, "strain": strain,
                      **({"until": until} if until else {})}],
        "integration": {"dt_fraction": dt_fraction, "max_overlap": 0.5},
        "output": {"observables_every": {"strain": 0.004}, "frames_every": {"strain": 0.1},
                   "fields": ["position", "velocity", "angular_velocity", "contacts"]},
    }


def stop_rule(until_critical_state, mu_star_error):
    """How a shear ended, as a key: fixed strain, the detector, or the detector with an
    error-bar target. The strain is not part of it: a row that needed a longer shear to
    reach its window keeps it when the study is resumed with the default --strain."""
    until = str(until_critical_state) == "True"
    target = float(mu_star_error) if until and mu_star_error not in (None, "") else None
    return until, target


def row_key(row):
    """What identifies one sheared run across parts of the study (rows of older parts have
    no stop-rule columns: they sheared a fixed strain)."""
    return (row["geometry"], row["reading"], int(row["seed"]), float(row["mu_c"]),
            int(row.get("discs") or 1024), float(row.get("dt_fraction") or 0.02),
            stop_rule(row.get("until_critical_state"), row.get("mu_star_error_target")))


def when_queue_has_room(submit, what):
    """Calls submit() until the daemon's queue takes it: a study of more jobs than the queue
    holds (--max-queue) submits each sweep as the earlier ones free their slots."""
    waited = 0.0
    while True:
        try:
            submitted = submit()
            if waited:
                print(f"{what} submitted after {waited:.0f} s in wait for the queue", flush=True)
            return submitted
        except ServiceUnavailable as full:
            wait = full.retry_after or 15
            if not waited:
                print(f"queue full ({full}); {what} waits for room", flush=True)
            time.sleep(wait)
            waited += wait


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", default=os.environ.get("SHEARCELL_URL", "http://127.0.0.1:8080"))
    ap.add_argument("--discs", type=int, default=1024)
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--values", default=",".join(f"{v:g}" for v in PAPER_MU_C))
    ap.add_argument("--geometries", default="lees_edwards,walls")
    ap.add_argument("--readings", default="default")
    ap.add_argument("--strain", type=float, default=1.0)
    ap.add_argument("--out", default="docs/data/reproduction")
    ap.add_argument("--until-critical-state", action="store_true",
                    help="end each shear when the detector has its window; --strain is the cap")
    ap.add_argument("--mu-star-error", type=float,
                    help="with --until-critical-state: end each shear only once mu*'s error bar "
                         "over the window is at most this (until.mu_star_error)")
    ap.add_argument("--dt-fraction", type=float, default=0.05,
                    help="integration.dt_fraction of every job (default: the `fast` preset, "
                         "within 1.4 error bars of 0.005 on this scene: docs/speed-accuracy.md)")
    args = ap.parse_args()
    if args.mu_star_error is not None and not args.until_critical_state:
        ap.error("--mu-star-error needs --until-critical-state")
    until = ({"critical_state": True,
              **({"mu_star_error": args.mu_star_error} if args.mu_star_error is not None else {})}
             if args.until_critical_state else None)
    seeds = [int(s) for s in args.seeds.split(",") if s]
    values = [float(v) for v in args.values.split(",") if v]
    geometries = [g for g in args.geometries.split(",") if g]
    readings = [r for r in args.readings.split(",") if r]
    for g in geometries:
        if g not in BOUNDARY:
            sys.exit(f"reproduce_paper: unknown geometry {g!r} ({', '.join(BOUNDARY)})")
    for r in readings:
        if r not in READINGS:
            sys.exit(f"reproduce_paper: unknown reading {r!r} ({', '.join(READINGS)})")
    os.makedirs(args.out, exist_ok=True)
    table_path = os.path.join(args.out, "reproduction.csv")
    curve_path = os.path.join(args.out, "q_over_p_strain.csv")
    rows = read_rows(table_path)
    curves = read_rows(curve_path)
    rule = stop_rule(args.until_critical_state, args.mu_star_error)
    other_rules = {row_key(r)[-1] for r in rows} - {rule}
    if other_rules:
        # One table, one stop rule: the fits average every row of a (geometry, mu_c).
        sys.exit(f"reproduce_paper: {table_path} holds runs under another stop rule "
                 f"(until_critical_state, mu_star_error) = {sorted(other_rules, key=str)}, "
                 f"this run asks {rule}: give it its own --out")
    done = {row_key(r) for r in rows
            if r.get("state") == "succeeded" and str(r.get("reached")) == "True"}
    # A row that did not succeed, or whose shear was too short for a critical state (run it
    # again with a larger --strain), is run again; its old row goes.
    rows = [r for r in rows if row_key(r) in done]
    todo = {(g, r, s): [v for v in values
                        if (g, r, s, v, args.discs, args.dt_fraction, rule) not in done]
            for g in geometries for r in readings for s in seeds}
    todo = {k: v for k, v in todo.items() if v}
    if not todo:
        print(f"reproduce_paper: every requested run is already in {table_path}")
    client = Client(args.url)
    t0 = time.time()
    preps = {}
    for g, s in sorted({(g, s) for g, _, s in todo}):
        preps[(g, s)] = client.submit(preparation(g, args.discs, s, args.dt_fraction),
                                      tags={"study": "reproduction"})
    for key, job in preps.items():
        doc = job.wait()
        if doc["state"] != "succeeded":
            sys.exit(f"reproduce_paper: preparation {key} ended {doc['state']}: {doc.get('error')}")
        print(f"prepared {key}: job {job.id} ({time.time() - t0:.0f} s)", flush=True)
    # The prepared packing's coordination: the last observable record of its compression
    # (a job that never sheared has no analysis).
    prepared = {key: (job.observables(follow=False) or [{}])[-1] for key, job in preps.items()}
    sweeps = {}
    for (g, r, s), todo_values in todo.items():
        sweeps[(g, r, s)] = when_queue_has_room(
            lambda: client.sweep(
                shear_scene(preps[(g, s)].id, g, args.strain, r, args.dt_fraction, until),
                "/contact/rotation_threshold/mu_c", todo_values, seeds=[s],
                fit="saturating_exponential"),
            f"the sweep of {g} {r} seed {s}")
    for (g, r, s), sweep in sweeps.items():
        doc = sweep.wait(progress=False)
        for entry in doc["jobs"]:
            job = client.job(entry["job_id"])
            analysis = job.analysis()
            out = {"geometry": g, "reading": r, "seed": s, "mu_c": entry["value"],
                   "discs": args.discs, "dt_fraction": args.dt_fraction,
                   "strain_cap": args.strain, "until_critical_state": args.until_critical_state,
                   "mu_star_error_target": args.mu_star_error,
                   "job_id": entry["job_id"], "state": job.status()["state"],
                   "reached": analysis["critical_state"]["reached"],
                   "window": f"{analysis['critical_state']['strain_begin']}-{analysis['critical_state']['strain_end']}",
                   # Walls: the translation between frames (the paper's meanNetTrans);
                   # Lees-Edwards: the velocity profile (core/analysis/README.md).
                   "profile_slope": report.profile(analysis, g).get("slope"),
                   "profile_residual": report.profile(analysis, g).get("residual"),
                   "profile_homogeneous": report.profile(analysis, g).get("homogeneous"),
                   "z_before_shear": prepared[(g, s)].get("coordination"),
                   "z_before_shear_no_rattlers": prepared[(g, s)].get("coordination_no_rattlers"),
                   "alpha_normal": analysis["distributions"]["normal_force"]["alpha"],
                   "beta_normal": analysis["distributions"]["normal_force"]["beta"],
                   "transient_hardness": analysis.get("transient_hardness")}
            for q in QUANTITIES:
                e = analysis["averages"].get(q)
                out[q] = e["mean"] if e else None
                out[q + "_err"] = e["error"] if e else None
            rows.append(out)
            curves = [c for c in curves if row_key(c) != row_key(out)]
            for record in job.observables(follow=False):
                d = record.get("data", record)
                if d.get("stage") == "shear":
                    curves.append({"geometry": g, "reading": r, "seed": s, "mu_c": entry["value"],
                                   "discs": args.discs, "dt_fraction": args.dt_fraction,
                                   "strain": d.get("strain"), "q_over_p": d.get("q_over_p"),
                                   "mu_star": d.get("mu_star")})
        # Written after every sweep: a study stopped half-way keeps what it ran.
        write_rows(table_path, rows)
        write_rows(curve_path, curves)
        print(f"swept {g} {r} seed {s}: {len(doc['jobs'])} jobs ({time.time() - t0:.0f} s)", flush=True)
    # The seed means and the fit of every series in the table (reproduction_report.py).
    fit_rows = report.fits(report.seed_means(rows))
    write_rows(os.path.join(args.out, "fits.csv"), fit_rows)
    for f in fit_rows:
        print(f"fit {f['geometry']} {f['reading']} ({f['discs']} discs, dt {f['dt_fraction']:g}, "
              f"seeds {f['seeds']}): A={f['A']} B={f['B']} C={f['C']}", flush=True)
    print(f"reproduce_paper: {sum(len(v) for v in todo.values())} sheared jobs run now "
          f"({len(rows)} in the table), {len(preps)} preparations, "
          f"{time.time() - t0:.0f} s wall; tables in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Studies of the paper's model, each a set of variants of one base scene.

  mu0       what sets mu*(mu_c = 0): one setting of the model changed at a time
  readings  mu*(mu_c) for each reading of the rotation threshold (physics.md "Readings")
  speed     what accuracy each knob buys and costs on the paper's scene (1024 discs,
            Lees-Edwards and walls, mu_c = 0 and 0.5): dt_fraction, stiffness level,
            inertial number I and disc count N, one at a time (docs/speed-accuracy.md)

Each variant is a scene derived from the base (the paper's parameters, 256 discs,
Lees-Edwards under sigma_conf = 1, I = 1e-3, sheared to strain 1, no rotation threshold,
which is mu_c = 0 to the bit). Every run is `shearcell run`; the means are taken here from
the stored trajectory over strain >= WINDOW_START of the shear stage, with error bars of
three standard errors from 10 block means (the window is fixed, so variants compare on the
same strains whatever the critical-state detector says).

Resumable: a variant whose row is already in the CSV is skipped, so the study can be run
in parts (`--only NAME,...`). Usage (use Debian's python for h5py):

  /usr/bin/python3 scripts/studies/run_study.py mu0 --bin build/bin --out docs/data
  /usr/bin/python3 scripts/studies/run_study.py readings --only default_0.1,default_0.5
"""
import argparse
import copy
import csv
import json
import math
import os
import subprocess
import sys
import time

import h5py
import numpy as np

WINDOW_START = 0.3
COLUMNS = ["mu_star", "mu_star_bulk", "q_over_p", "p", "solid_fraction", "solid_fraction_bulk",
           "coordination", "coordination_no_rattlers", "coordination_free", "anisotropy",
           "sliding_fraction", "blocked_fraction", "mean_abs_omega", "stress_antisymmetric",
           "inertial_number"]
FIELDS = (["variant", "what", "status", "steps", "wall_seconds", "dt_over_t_c", "records"]
          + [c for n in COLUMNS for c in (n, n + "_err")]
          + ["coordination_before_shear", "coordination_no_rattlers_before_shear",
             "solid_fraction_bulk_before_shear", "profile_slope", "profile_residual", "command"])

BASE = {
    "name": "base",
    "seed": 1,
    "particles": {"count": 256,
                  "radius": {"distribution": "uniform_mass", "min": 0.25, "max": 1.0},
                  "density": 1.0},
    "contact": {
        "normal": {"model": "hertz", "stiffness": 1.0e4, "damping": 50.0},
        "tangential": {"stiffness": 8.0e3, "damping": 25.0, "mu_static": 0.4, "mu_dynamic": 0.32},
        "rolling": {"stiffness": 2.0e3, "damping": 10.0, "mu_static": 0.1, "mu_dynamic": 0.08},
    },
    "boundary": {"type": "lees_edwards", "confining_pressure": 1.0},
    "protocol": [
        {"stage": "compress", "until": {"kinetic_energy_per_disc": 1.0e-8, "pressure_tolerance": 0.01},
         "contact": {"tangential": None, "rolling": None}},
        {"stage": "shear", "inertial_number": 1.0e-3, "strain": 1.0},
    ],
    "integration": {"dt_fraction": 0.02, "max_overlap": 0.5},
    "output": {"observables_every": {"strain": 0.004}, "frames_every": {"strain": 0.25},
               "fields": ["position", "velocity", "angular_velocity"]},
}


def scaled(section, factor, keys):
    def change(scene):
        for block in section:
            for k in keys:
                scene["contact"][block][k] *= factor
    return change


def setter(path, value):
    def change(scene):
        node = scene
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return change


def walls(**extra):
    def change(scene):
        scene["boundary"] = {"type": "walls", "confining_pressure": 1.0, **extra}
        scene["protocol"][0] = {"stage": "compress", "until": {"kinetic_energy_per_disc": 1.0e-8},
                                "contact": {"tangential": None, "rolling": None}}
    return change


def both(*changes):
    def change(scene):
        for c in changes:
            c(scene)
    return change


def no_rolling(scene):
    del scene["contact"]["rolling"]


def rolling_mu(mu):
    def change(scene):
        scene["contact"]["rolling"]["mu_static"] = mu
        scene["contact"]["rolling"]["mu_dynamic"] = 0.8 * mu
    return change


def equal_mu(scene):
    scene["contact"]["tangential"]["mu_dynamic"] = scene["contact"]["tangential"]["mu_static"]
    scene["contact"]["rolling"]["mu_dynamic"] = scene["contact"]["rolling"]["mu_static"]


ALL = ["normal", "tangential", "rolling"]
def threshold(mu_c, **reading):
    return setter(["contact", "rotation_threshold"], {"mu_c": mu_c, **reading})


READINGS = {
    "default": {},
    "magnitude_of_sum": {"force_sum": "magnitude_of_sum"},
    "sliding_only": {"torque": "sliding_only"},
    "lever_R_ij": {"lever": "R_ij"},
    "omega_only": {"reset": "omega_only"},
    "torque_only": {"reset": "torque_only"},
}
READING_MU_C = {"default": [0.05, 0.1, 0.2, 0.5, 2], "magnitude_of_sum": [0.05, 0.1, 0.2, 0.5, 2],
                "omega_only": [0.05, 0.1, 0.2, 0.5, 2], "sliding_only": [0.1, 0.5],
                "lever_R_ij": [0.1, 0.5], "torque_only": [0.1, 0.5]}

def stiffness_level(factor):
    """Every stiffness x factor, every damping scaled so that each mode keeps its damping
    ratio at the same pressure: the Hertz normal mode's frequency goes as factor^(1/3)
    (its overlap as factor^(-2/3)), the linear tangential and rolling modes' as
    factor^(1/2). So only the overlap level changes, not the restitution."""
    def change(scene):
        for block, power in (("normal", 1 / 3), ("tangential", 0.5), ("rolling", 0.5)):
            if block in scene["contact"]:
                scene["contact"][block]["stiffness"] *= factor
                scene["contact"][block]["damping"] *= factor ** power
    return change


# The speed study: four base scenes (boundary x mu_c) at the paper's 1024 discs, each
# varied one knob at a time. Knob values in cost order; the base is dt 0.02, k x1, I 1e-3.
SPEED_BASES = {f"{bc}_mu{mu_c:g}": both(setter(["particles", "count"], 1024),
                                        walls() if bc == "walls" else (lambda s: None),
                                        threshold(mu_c) if mu_c else (lambda s: None))
               for bc in ("le", "walls") for mu_c in (0.5, 0)}
def default_compression_cap():
    """The compress stage's default max_steps, as the scene schema states it."""
    schema_path = os.path.join(os.path.dirname(__file__), "..", "..", "api", "scene.schema.json")
    with open(schema_path) as f:
        return json.load(f)["$defs"]["stage_compress"]["properties"]["max_steps"]["default"]


def compression_cap(step_factor):
    """The compression's default max_steps (at dt_fraction 0.02) times the factor by which a
    knob shortens the step, so that the cap stays the same physical time: at dt_fraction
    0.005 the default cap stopped the compression before it settled."""
    return setter(["protocol", 0, "max_steps"], int(default_compression_cap() * max(1.0, step_factor)))


SPEED_KNOBS = {
    "dt": ("dt_fraction", [0.1, 0.05, 0.01, 0.005],
           lambda v: both(setter(["integration", "dt_fraction"], v), compression_cap(0.02 / v))),
    # The linear springs' periods set the step: it shortens as sqrt(factor). A stiffer
    # packing also settles for longer in physical time (walls at x10 rearranged past the
    # scaled cap at 1024 discs, docs/speed-accuracy.md), so above x1 the cap is 4 times
    # more; a cap only stops a compression, so rows that settled before it do not change.
    "k": ("stiffness x", [0.01, 0.1, 10],
          lambda v: both(stiffness_level(v), compression_cap(v ** 0.5 * (4 if v > 1 else 1)))),
    "I": ("I", [1e-2, 3e-3, 3e-4, 1e-4], lambda v: setter(["protocol", 1, "inertial_number"], v)),
    "N": ("N", [256, 4096], lambda v: setter(["particles", "count"], v)),
}


def speed_variants():
    out = {}
    for base, make in SPEED_BASES.items():
        out[f"{base}_base"] = (f"{base}: dt_fraction 0.02, stiffness x1, I 1e-3, N 1024", make)
        for knob, (label, values, change) in SPEED_KNOBS.items():
            for v in values:
                out[f"{base}_{knob}{v:g}"] = (f"{base}: {label} {v:g}", both(make, change(v)))
    return out


# study -> variant name -> (what changed, change)
STUDIES = {"mu0": {
    "base": ("the paper's parameters (reference)", lambda s: None),
    "no_rolling": ("no rolling resistance", no_rolling),
    "stiff_x0.1": ("every stiffness x0.1", scaled(ALL, 0.1, ["stiffness"])),
    "stiff_x10": ("every stiffness x10", scaled(ALL, 10, ["stiffness"])),
    "stiff_x100": ("every stiffness x100", scaled(ALL, 100, ["stiffness"])),
    "damping_x0.1": ("every damping x0.1", scaled(ALL, 0.1, ["damping"])),
    "damping_x0.3": ("every damping x0.3", scaled(ALL, 0.3, ["damping"])),
    "mu_d_equal": ("mu_d = mu_s (sliding and rolling)", equal_mu),
    "N1024": ("1024 discs", setter(["particles", "count"], 1024)),
    "N4096": ("4096 discs", setter(["particles", "count"], 4096)),
    "I_1e-2": ("I = 1e-2", setter(["protocol", 1, "inertial_number"], 1e-2)),
    "I_3e-4": ("I = 3e-4", setter(["protocol", 1, "inertial_number"], 3e-4)),
    "I_1e-4": ("I = 1e-4", setter(["protocol", 1, "inertial_number"], 1e-4)),
    "seed2": ("seed 2 (sample-to-sample spread)", setter(["seed"], 2)),
    "seed3": ("seed 3 (sample-to-sample spread)", setter(["seed"], 3)),
    "walls": ("walls: one row of touching mean-radius discs", walls()),
    "walls_poly": ("walls: polydisperse wall discs", walls(wall_discs="polydisperse")),
    "walls_big": ("walls: wall discs of radius R_max = 1", walls(wall_disc_radius=1.0)),
    "walls_no_rolling": ("walls, no rolling resistance", both(walls(), no_rolling)),
    "rolling_mu_0.04": ("rolling mu_r = 0.04 (0.1 of mu_s)", rolling_mu(0.04)),
    "rolling_mu_0.02": ("rolling mu_r = 0.02", rolling_mu(0.02)),
    "no_rolling_damping_x0.1": ("no rolling, every damping x0.1",
                                both(no_rolling, scaled(["normal", "tangential"], 0.1, ["damping"]))),
    "N1024_no_rolling": ("1024 discs, no rolling resistance",
                         both(setter(["particles", "count"], 1024), no_rolling)),
}, "readings": {
    f"{reading}_{mu_c:g}": (f"mu_c = {mu_c:g}, reading {reading}", threshold(mu_c, **members))
    for reading, members in READINGS.items() for mu_c in READING_MU_C[reading]
} | {
    # omega_only acts as a rotational viscosity T dt / J: its plateau should move with dt.
    f"omega_only_0.5_dt{fraction:g}": (f"mu_c = 0.5, omega_only, dt_fraction {fraction:g}",
                                       both(threshold(0.5, reset="omega_only"),
                                            setter(["integration", "dt_fraction"], fraction)))
    for fraction in (0.005, 0.05)
}, "speed": speed_variants()}


def profile_line(f, steps_after):
    """Walls only: slope and rms residual of a line through the mean horizontal translation
    Delta x(y) / Delta x_top against y/L_z (the paper's figure meanNetTrans), over the pairs
    of successive frames whose first step is at least steps_after, in 10 bins of y. A
    translation averages the velocity fluctuations a snapshot has. Slope 1 is homogeneous
    shear; below 1 the wall layers slip. Computed from the stored frames, apart from the
    service's analysis. NaN for Lees-Edwards (homogeneous by construction)."""
    discs = f["particles/discs"]
    cell = discs["cell"]["value"]
    names = [c.decode() if isinstance(c, bytes) else c for c in cell.attrs["columns"]]
    col = {n: k for k, n in enumerate(names)}
    free = discs["kind"][:] == 0
    steps = discs["cell"]["step"][:]
    sums, counts = np.zeros(10), np.zeros(10)
    for k in range(len(steps) - 1):
        a, b = cell[k], cell[k + 1]
        if steps[k] < steps_after or not a[col["top_y"]] > a[col["bottom_y"]]:
            continue
        lx, length = a[col["lx"]], a[col["top_y"]] - a[col["bottom_y"]]
        top = b[col["top_x"]] - a[col["top_x"]]
        if not top:
            continue
        pa, pb = discs["position"]["value"][k][free], discs["position"]["value"][k + 1][free]
        dx = np.mod(pb[:, 0] - pa[:, 0] + 0.5 * lx, lx) - 0.5 * lx
        y = (pa[:, 1] - a[col["bottom_y"]]) / length
        bins = np.clip((y * 10).astype(int), 0, 9)
        np.add.at(sums, bins, dx / top)
        np.add.at(counts, bins, 1)
    keep = counts > 0
    if keep.sum() < 2:
        return float("nan"), float("nan")
    x = (np.arange(10)[keep] + 0.5) / 10
    yv = sums[keep] / counts[keep]
    slope, intercept = np.polyfit(x, yv, 1)
    return float(slope), float(np.sqrt(np.mean((yv - (slope * x + intercept)) ** 2)))


def window_means(path):
    """Means over strain >= WINDOW_START of the shear stage, with 3 standard errors."""
    with h5py.File(path, "r") as f:
        obs = f["observables"]
        strain = obs["strain"]["value"][:]
        stage = obs["stage_index"]["value"][:]
        shear = stage == stage.max()
        origin = strain[shear][0] if shear.any() else 0.0
        keep = shear & (strain - origin >= WINDOW_START)
        out = {"records": int(keep.sum())}
        pre = ~shear
        for name in ("coordination", "coordination_no_rattlers", "solid_fraction_bulk"):
            if name in obs and pre.any():
                out[name + "_before_shear"] = float(obs[name]["value"][:][pre][-1])
        steps = obs["strain"]["step"][:]
        if keep.any():
            out["profile_slope"], out["profile_residual"] = profile_line(f, steps[keep][0])
        for name in COLUMNS:
            if name not in obs:
                continue
            v = obs[name]["value"][:][keep]
            if len(v) < 10:
                out[name], out[name + "_err"] = float("nan"), float("nan")
                continue
            blocks = np.array([b.mean() for b in np.array_split(v, 10)])
            out[name] = float(v.mean())
            out[name + "_err"] = float(3 * blocks.std(ddof=1) / math.sqrt(len(blocks)))
        return out


def recompute(table, scratch):
    with open(table) as f:
        old = list(csv.DictReader(f))
    for row in old:
        traj = os.path.join(scratch, f"{row['variant']}.h5")
        if row.get("status") == "succeeded" and os.path.exists(traj):
            row.update(window_means(traj))
        else:
            print(f"run_study: {row['variant']}: no trajectory at {traj}, row kept", file=sys.stderr)
    with open(table + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(old)
    os.replace(table + ".tmp", table)
    print(f"run_study: {len(old)} rows of {table} recomputed")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", choices=list(STUDIES))
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--out", default="docs/data", help="CSV and scenes (kept) go to OUT/STUDY")
    ap.add_argument("--scratch", default="/tmp/shearcell-studies", help="trajectories")
    ap.add_argument("--only", default="", help="comma-separated variant names (default: all)")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--recompute", action="store_true",
                    help="rewrite the CSV's means from the kept trajectories (after COLUMNS grew)")
    args = ap.parse_args()
    variants = STUDIES[args.study]
    out_dir = os.path.join(args.out, args.study)
    scratch = os.path.join(args.scratch, args.study)
    if args.list:
        for k, (what, _) in variants.items():
            print(f"{k:18s} {what}")
        return 0
    names = [n for n in args.only.split(",") if n] or list(variants)
    unknown = [n for n in names if n not in variants]
    if unknown:
        print(f"run_study: unknown variant(s) {unknown}; --list shows them", file=sys.stderr)
        return 2
    os.makedirs(out_dir, exist_ok=True)
    os.makedirs(scratch, exist_ok=True)
    table = os.path.join(out_dir, f"{args.study}.csv")
    done = set()
    if os.path.exists(table):
        with open(table) as f:
            done = {row["variant"] for row in csv.DictReader(f)}
    if args.recompute:
        return recompute(table, scratch)
    for name in names:
        if name in done:
            print(f"{name}: already in {table}, skipped")
            continue
        what, change = variants[name]
        scene = copy.deepcopy(BASE)
        scene["name"] = f"{args.study}-{name}"
        change(scene)
        scene_path = os.path.join(out_dir, f"{name}.scene.json")
        with open(scene_path, "w") as f:
            json.dump(scene, f, indent=1)
        traj = os.path.join(scratch, f"{name}.h5")
        cmd = [os.path.join(args.bin, "shearcell"), "run", scene_path, "--out", traj]
        print(f"{name}: {what}: {' '.join(cmd)}", flush=True)
        t0 = time.time()
        run = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        try:
            summary = json.loads(run.stdout)
        except json.JSONDecodeError:
            summary = {"status": f"no summary (exit {run.returncode})"}
        row = {"variant": name, "what": what, "status": summary.get("status"),
               "steps": summary.get("steps"), "wall_seconds": round(time.time() - t0, 1),
               "dt_over_t_c": summary.get("info", {}).get("dt_over_t_c"),
               "command": " ".join(cmd)}
        if summary.get("status") == "succeeded":
            row.update(window_means(traj))
        else:
            row["records"] = 0
            print(f"{name}: {summary.get('status')}: {summary.get('failure')}", flush=True)
        new = not os.path.exists(table)
        with open(table, "a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
            if new:
                w.writeheader()
            w.writerow(row)
        print(f"{name}: mu*={row.get('mu_star')} +- {row.get('mu_star_err')} "
              f"bulk={row.get('mu_star_bulk')} ({row['wall_seconds']} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""End-to-end checks of the `shearcell` program: exit codes, validation pointers, info,
restart bit-identity (stop mid-shear + --resume equals an uninterrupted run, dataset by
dataset, checkpoint field by field, and the summary's whole analysis, force distributions
included), resuming a checkpoint without the analysis group, SIGINT, packings from files.
Usage: check_cli.py SHEARCELL SCENE_DIR WORK_DIR [case]"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

exe, scene_dir, work = (os.path.abspath(a) for a in sys.argv[1:4])
only = sys.argv[4] if len(sys.argv) > 4 else None
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
SCENE = os.path.join(scene_dir, "restart_small.json")
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args, **kw):
    return subprocess.run([exe, *args], capture_output=True, text=True, cwd=work, **kw)


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
            for k, v in obj.attrs.items():
                out[name + "@" + k] = v
        f.visititems(visit)
        for k, v in f.attrs.items():
            out["@" + k] = v
    return out


def same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype.kind == "f" and b.dtype.kind == "f":
            return a.shape == b.shape and a.tobytes() == b.tobytes()  # bit for bit
        return a.shape == b.shape and np.array_equal(a, b)
    return a == b


def json_differences(a, b, path="", rel=1e-12):
    """Where two JSON documents differ: integers, strings and the structure exactly,
    floats within `rel` relative."""
    if isinstance(a, dict) and isinstance(b, dict):
        if sorted(a) != sorted(b):
            return [f"{path}: keys {sorted(set(a) ^ set(b))}"]
        return [d for k in a for d in json_differences(a[k], b[k], f"{path}/{k}", rel)]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        return [d for k, (x, y) in enumerate(zip(a, b))
                for d in json_differences(x, y, f"{path}/{k}", rel)]
    if isinstance(a, float) or isinstance(b, float):
        if (isinstance(a, (int, float)) and isinstance(b, (int, float))
                and not isinstance(a, bool) and not isinstance(b, bool)
                and abs(a - b) <= rel * max(abs(a), abs(b))):
            return []
        return [f"{path}: {a!r} != {b!r}"]
    return [] if a == b and type(a) is type(b) else [f"{path}: {a!r} != {b!r}"]


def distribution_samples(analysis):
    return {k: (d["samples"], d["records"]) for k, d in analysis["distributions"].items()}


def compare_files(a, b, what, skip=()):
    da, db = datasets(a), datasets(b)
    check(sorted(da) == sorted(db), f"{what}: same objects ({set(da) ^ set(db)})")
    for k in da:
        if k in db and not any(s in k for s in skip):
            check(same(da[k], db[k]), f"{what}: {k} identical")


def case_usage():
    r = run("--version")
    check(r.returncode == 0 and r.stdout.startswith("shearcell "), "--version")
    r = run("--help")
    check(r.returncode == 0 and "130" in r.stdout and "Exit codes" in r.stdout, "--help codes")
    for cmd in ("run", "validate", "info"):
        r = run(cmd, "--help")
        check(r.returncode == 0 and "usage: shearcell " + cmd in r.stdout, f"{cmd} --help")
    r = run("run", SCENE)
    check(r.returncode == 2 and "--out" in r.stderr, "run without --out exits 2")
    r = run("run", SCENE, "--out", "x.h5", "--threads", "zero")
    check(r.returncode == 2 and "--threads" in r.stderr, "bad --threads exits 2")
    r = run("frobnicate")
    check(r.returncode == 2, "unknown command exits 2")
    r = run("info", "missing.h5")
    check(r.returncode == 3 and "missing.h5" in r.stderr and "does not exist" in r.stderr,
          "info of a missing file exits 3 naming it")
    r = run("run", SCENE, "--out", "/nonexistent-dir/x.h5")
    check(r.returncode == 3 and "/nonexistent-dir" in r.stderr, "unwritable --out exits 3")


def case_validate():
    bad = os.path.join(work, "bad.json")
    with open(bad, "w") as f:
        json.dump({"name": "bad", "seed": 1,
                   "particles": {"count": -3, "radius": {"distribution": "uniform_mass",
                                                        "min": 0.5, "max": 1.0}},
                   "contact": {"normal": {"model": "hertz", "stifness": 1e4, "damping": 1}},
                   "boundary": {"type": "walls", "confining_pressure": 1.0},
                   "protocol": [{"stage": "shear", "strain": 0.1}]}, f)
    r = run("validate", bad)
    check(r.returncode == 2, f"validate of a bad scene exits 2 (got {r.returncode})")
    check("/particles/count" in r.stderr, "pointer /particles/count printed")
    check("/contact/normal/stifness" in r.stderr and "did you mean" in r.stderr,
          "unknown field pointer with suggestion")
    r = run("run", bad, "--out", "bad.h5")
    check(r.returncode == 2 and "/particles/count" in r.stderr, "run of a bad scene exits 2")
    # A service job id is refused by name: the command line has no job store.
    with open(SCENE) as f:
        from_job = json.load(f)
    from_job["particles"] = {"from_job": "j00000000000000000000"}
    from_job_path = os.path.join(work, "from_job.json")
    with open(from_job_path, "w") as f:
        json.dump(from_job, f)
    r = run("validate", from_job_path)
    check(r.returncode == 2 and "/particles/from_job" in r.stderr and "from_file" in r.stderr,
          f"validate of a from_job scene exits 2 naming from_file (got {r.returncode}: {r.stderr})")
    r = run("validate", SCENE)
    check(r.returncode == 0 and "t_c:" in r.stdout and "dt:" in r.stdout
          and "contact laws:" in r.stdout, "validate of a good scene prints t_c, dt, laws")


def case_restart():
    full = run("run", SCENE, "--out", "full.h5")
    check(full.returncode == 0, f"full run exits 0: {full.stderr[-400:]}")
    summary = json.loads(full.stdout)
    check(summary["status"] == "succeeded" and "analysis" in summary
          and "observables" in summary and "info" in summary, "summary JSON")
    check(summary["diagnostics"]["steps_per_period"] > 10
          and summary["diagnostics"]["energy_balance"]["steps"] > 0
          and isinstance(summary["warnings"], list), "summary has the run diagnostics")
    check("shortest mode" in full.stderr and summary["info"]["time_step_mode"] in
          ("normal", "tangential", "rolling", "damping"), "start line names the governing mode")
    # Stop once in the compression and once mid-shear (with springs), at steps taken from
    # the full run, so that a change of the time step does not move them out of place.
    with h5py.File(os.path.join(work, "full.h5"), "r") as f:
        stage = f["observables/stage_index/value"][:]
        steps = f["observables/stage_index/step"][:]
    shear_start, end = int(steps[stage == stage.max()][0]), int(steps[-1])
    for stop in (shear_start // 2, (shear_start + end) // 2):
        out = f"split{stop}.h5"
        a = run("run", SCENE, "--out", out, "--stop-after-steps", str(stop))
        check(a.returncode == 130, f"stopped run exits 130 (got {a.returncode})")
        check("--resume" in a.stderr, "says how to resume")
        stopped = json.loads(a.stdout)
        check(stopped["status"] == "cancelled", "status cancelled")
        with h5py.File(os.path.join(work, out + ".ckpt"), "r") as f:
            check("analysis/contact_forces/counts" in f,
                  f"checkpoint at {stop} carries the contact-force histograms")
            chunks = int(f["analysis/contact_forces/items"][()].sum()) \
                if "analysis/contact_forces/items" in f else -1
        if stop == 48000:
            # Mid-shear: force histograms on both sides of the checkpoint, so that the
            # comparison below needs the restored ones.
            before = stopped["analysis"]["distributions"]["normal_force"]["records"]
            after = summary["analysis"]["distributions"]["normal_force"]["records"]
            check(0 < before < after, f"shear output steps before the stop ({before}) and after"
                  f" it ({after})")
            check(chunks == before, f"checkpoint holds the {before} output steps ({chunks})")
        b = run("run", SCENE, "--resume", out)
        check(b.returncode == 0, f"resumed run exits 0: {b.stderr[-400:]}")
        resumed = json.loads(b.stdout)
        check(resumed["state_hash"] == summary["state_hash"],
              f"state hash after resume at {stop} equals the uninterrupted run's")
        # The analysis is re-fed from the trajectory (records, frames) and its contact-force
        # histograms restored from the checkpoint: all of it equals the uninterrupted run's.
        diffs = json_differences(summary["analysis"], resumed["analysis"])
        check(not diffs, f"analysis after resume at {stop} equals the uninterrupted run's:"
              f" {diffs[:6]}")
        compare_files(os.path.join(work, "full.h5"), os.path.join(work, out),
                      f"trajectory resumed at {stop}")
        compare_files(os.path.join(work, "full.h5.ckpt"), os.path.join(work, out + ".ckpt"),
                      f"final checkpoint resumed at {stop}")
    # A checkpoint without the analysis group (written before it existed) still resumes;
    # then the force distributions cover the part after it only.
    a = run("run", SCENE, "--out", "old.h5", "--stop-after-steps",
            str((shear_start + end) // 2))
    check(a.returncode == 130, "stopped run for the old-checkpoint resume")
    stopped = json.loads(a.stdout)
    with h5py.File(os.path.join(work, "old.h5.ckpt"), "a") as f:
        del f["analysis"]
    b = run("run", SCENE, "--resume", "old.h5")
    check(b.returncode == 0, f"resume of a checkpoint without analysis exits 0: {b.stderr[-400:]}")
    if b.returncode == 0:
        old = json.loads(b.stdout)
        check(old["state_hash"] == summary["state_hash"], "old checkpoint: same state hash")
        for key in ("critical_state", "averages", "velocity_profile", "peak_q_over_p"):
            check(old["analysis"].get(key) == summary["analysis"].get(key),
                  f"old checkpoint: analysis {key}")
        full_n, stop_n = (distribution_samples(x["analysis"]) for x in (summary, stopped))
        check(distribution_samples(old["analysis"]) ==
              {k: (full_n[k][0] - stop_n[k][0], full_n[k][1] - stop_n[k][1]) for k in full_n},
              "old checkpoint: distributions cover the part after it")
    r = run("info", "full.h5")
    check(r.returncode == 0 and "io-restart-small" in r.stdout, "info of a trajectory")
    r = run("info", "full.h5.ckpt")
    check(r.returncode == 0 and "checkpoint" in r.stdout, "info of a checkpoint")


def case_packing():
    base = json.load(open(SCENE))
    r = run("run", SCENE, "--out", "prep.h5")
    check(r.returncode == 0, "preparation run")
    # relative from_file resolves against the scene's folder
    sub = os.path.join(work, "sweep")
    os.makedirs(sub, exist_ok=True)
    for name, particles in (("ckpt", {"from_file": "../prep.h5.ckpt"}),
                            ("frame", {"from_file": "../prep.h5", "frame": 2})):
        scene = dict(base, name="from-" + name, particles=particles)
        scene["protocol"] = [{"stage": "shear", "inertial_number": 1e-2, "strain": 0.01}]
        path = os.path.join(sub, name + ".json")
        json.dump(scene, open(path, "w"))
        r = run("run", path, "--out", name + ".h5")
        check(r.returncode == 0, f"run from a packing ({name}): {r.stderr[-400:]}")


def case_sigint():
    scene = json.load(open(SCENE))
    scene["protocol"][1]["inertial_number"] = 1e-4  # slow: long enough to be interrupted
    path = os.path.join(work, "long.json")
    json.dump(scene, open(path, "w"))
    p = subprocess.Popen([exe, "run", path, "--out", "long.h5"], cwd=work,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    check(p.returncode == 130, f"SIGINT exits 130 (got {p.returncode}): {err[-300:]}")
    check("resume with" in err, "SIGINT says how to resume")
    ck = os.path.join(work, "long.h5.ckpt")
    check(os.path.exists(ck), "SIGINT wrote a checkpoint")
    r = run("info", "long.h5")
    check(r.returncode == 0, "trajectory readable after SIGINT")


cases = {"usage": case_usage, "validate": case_validate, "restart": case_restart,
         "packing": case_packing, "sigint": case_sigint}
for name, fn in cases.items():
    if only is None or only == name:
        fn()
if failures:
    print(f"{len(failures)} CLI check(s) failed")
    sys.exit(1)
print("CLI checks ok")

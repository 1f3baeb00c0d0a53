"""End-to-end checks of the `shearcell` program: exit codes, validation pointers, info,
restart bit-identity (stop mid-shear + --resume equals an uninterrupted run, dataset by
dataset and checkpoint field by field), SIGINT, packings from files.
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
    r = run("validate", SCENE)
    check(r.returncode == 0 and "t_c:" in r.stdout and "dt:" in r.stdout
          and "contact laws:" in r.stdout, "validate of a good scene prints t_c, dt, laws")


def case_restart():
    full = run("run", SCENE, "--out", "full.h5")
    check(full.returncode == 0, f"full run exits 0: {full.stderr[-400:]}")
    summary = json.loads(full.stdout)
    check(summary["status"] == "succeeded" and "analysis" in summary
          and "observables" in summary and "info" in summary, "summary JSON")
    for stop in (20000, 48000):  # in the compression, then mid-shear with springs
        out = f"split{stop}.h5"
        a = run("run", SCENE, "--out", out, "--stop-after-steps", str(stop))
        check(a.returncode == 130, f"stopped run exits 130 (got {a.returncode})")
        check("--resume" in a.stderr, "says how to resume")
        check(json.loads(a.stdout)["status"] == "cancelled", "status cancelled")
        b = run("run", SCENE, "--resume", out)
        check(b.returncode == 0, f"resumed run exits 0: {b.stderr[-400:]}")
        resumed = json.loads(b.stdout)
        check(resumed["state_hash"] == summary["state_hash"],
              f"state hash after resume at {stop} equals the uninterrupted run's")
        # The analysis is re-fed from the trajectory (records, frames); contact-force
        # distributions only cover the resumed part (documented), the rest must agree.
        for key in ("critical_state", "averages", "velocity_profile", "peak_q_over_p"):
            check(resumed["analysis"].get(key) == summary["analysis"].get(key),
                  f"analysis {key} after resume at {stop}")
        compare_files(os.path.join(work, "full.h5"), os.path.join(work, out),
                      f"trajectory resumed at {stop}")
        compare_files(os.path.join(work, "full.h5.ckpt"), os.path.join(work, out + ".ckpt"),
                      f"final checkpoint resumed at {stop}")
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

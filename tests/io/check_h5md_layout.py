"""Checks a shearcell trajectory against the H5MD 1.1 elements of shared design
trajectory.md, from outside our code (h5py). Usage: check_h5md_layout.py HELPER OUTDIR"""
import os
import subprocess
import sys

import h5py
import numpy as np

helper, outdir = sys.argv[1], sys.argv[2]
os.makedirs(outdir, exist_ok=True)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


def as_str(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def check_time_dependent(g, name, shape_tail, frames, dtype="f8"):
    check(isinstance(g, h5py.Group), f"{name} is a group")
    for k in ("step", "time", "value"):
        check(k in g, f"{name}/{k} exists")
    if "value" not in g:
        return
    check(g["step"].dtype == np.int64, f"{name}/step is int64")
    check(g["time"].dtype == np.float64, f"{name}/time is float64")
    check(g["value"].dtype == np.dtype(dtype), f"{name}/value dtype {dtype}")
    check(g["value"].shape == (frames,) + shape_tail,
          f"{name}/value shape {g['value'].shape} == {(frames,) + shape_tail}")
    check(g["value"].maxshape[0] is None, f"{name}/value is extendable")
    check(g["value"].chunks is not None, f"{name}/value is chunked")


FRAMES, N = 4, 12
for boundary in ("walls", "lees_edwards"):
    path = os.path.join(outdir, f"{boundary}.h5")
    subprocess.run([helper, path, boundary, str(FRAMES), str(N)], check=True,
                   stdout=subprocess.DEVNULL)
    with h5py.File(path, "r") as f:
        h5md = f["h5md"]
        check(list(h5md.attrs["version"]) == [1, 1], "h5md version [1, 1]")
        check("name" in h5md["author"].attrs, "h5md/author name")
        check(as_str(h5md["creator"].attrs["name"]) == "shearcell", "creator name shearcell")
        check(as_str(h5md["creator"].attrs["version"]) == "test-version", "creator version")
        d = f["particles/discs"]
        box = d["box"]
        check(int(box.attrs["dimension"]) == 2, "box dimension 2")
        bnd = [as_str(b) for b in box.attrs["boundary"]]
        want = ["periodic", "none"] if boundary == "walls" else ["periodic", "periodic"]
        check(bnd == want, f"box boundary {bnd} == {want}")
        check_time_dependent(box["edges"], "box/edges", (2,), FRAMES)
        check(box["edges/step"] == d["position/step"], "edges/step linked to position/step")
        if boundary == "lees_edwards":
            check_time_dependent(box["offset"], "box/offset", (), FRAMES)
        else:
            check("offset" not in box, "no offset without Lees-Edwards")
        for name, tail in (("position", (N, 2)), ("velocity", (N, 2)), ("force", (N, 2)),
                           ("angle", (N,)), ("angular_velocity", (N,)), ("torque", (N,))):
            check_time_dependent(d[name], name, tail, FRAMES)
        pv = d["position/value"]
        check(pv.compression == "gzip" and pv.shuffle, "position shuffle+deflate")
        check(1 <= pv.compression_opts <= 4, "deflate level 1-4")
        check(d["velocity/step"] == d["position/step"], "velocity/step hard-linked")
        check(list(d["position/step"][:]) == [0, 100, 200, 300], "frame steps")
        for name, dt in (("radius", "f8"), ("mass", "f8"), ("id", "i8"), ("kind", "i4")):
            check(name in d and d[name].shape == (N,) and d[name].dtype == np.dtype(dt),
                  f"{name} [{N}] {dt}")
        obs = f["observables"]
        for name in ("p", "q", "q_over_p", "mu_star", "mu_star_bulk", "anisotropy",
                     "anisotropy_angle", "coordination", "coordination_no_rattlers",
                     "solid_fraction", "void_ratio", "inertial_number", "strain",
                     "kinetic_energy", "rotational_energy", "blocked_fraction",
                     "sliding_fraction", "wall_gap", "stage_index"):
            check(name in obs, f"observables/{name}")
            if name in obs:
                dt = "i4" if name == "stage_index" else "f8"
                check_time_dependent(obs[name], name, (), 3 * FRAMES, dt)
        for name in ("stress", "stress_kinetic", "fabric"):
            check(name in obs, f"observables/{name}")
            if name in obs:
                check_time_dependent(obs[name], name, (2, 2), 3 * FRAMES)
        c = f["contacts"]
        check(c["offset"].shape == (FRAMES + 1,) and c["offset"].dtype == np.int64,
              "contacts offset [T+1] int64")
        total = int(c["offset"][-1])
        check(c["pair"].shape == (total, 2) and c["pair"].dtype == np.int32, "pair [C][2] int32")
        for name in ("normal_force", "tangential_force", "rolling_torque"):
            check(c[name].shape == (total,) and c[name].dtype == np.float64, f"{name} [C] f8")
        check(c["sliding"].dtype == np.uint8, "sliding uint8")
        check(c["step"].shape == (FRAMES,), "contacts step [T]")
        p = f["parameters"]
        for name in ("scene", "seed", "dt", "t_c", "version", "build_flags"):
            check(name in p.attrs, f"parameters/{name}")
        check(isinstance(p.attrs["scene"], str) and "io-test" in p.attrs["scene"],
              "scene stored verbatim as text")

if failures:
    print("H5MD layout check failed:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("H5MD layout ok")

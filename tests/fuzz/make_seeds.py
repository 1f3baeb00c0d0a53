#!/usr/bin/python3
"""Writes the fuzzers' seed corpus: the example scenes of api/examples/ and the test
scene, the bad inputs of tests/server/bad_input_test.cpp and tests/json, and for the HTTP
target one raw request per route (with the fuzz target's token) and per bad query.

usage: make_seeds.py ROOT OUT_DIR   (writes OUT_DIR/scene_codec/ and OUT_DIR/http_request/)
"""
import copy
import json
import pathlib
import sys

root, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
TOKEN = "fuzz-token"  # http_request_target.cpp
scenes = {p.stem: p.read_text() for p in sorted((root / "api/examples").glob("*.json"))}
small = (root / "tests/server/scenes/small.json").read_text()
scenes["small"] = small

# Bad scenes, as the bad-input tests build them.
doc = json.loads(small)
bad = {}
b = copy.deepcopy(doc); b["particles"]["radius"]["min"] = -1.0; b["seed"] = "seven"
b["particlez"] = {}; bad["every_pointer"] = json.dumps(b)
b = copy.deepcopy(doc); b["particles"] = {"from_file": "/etc/passwd"}; bad["from_file"] = json.dumps(b)
b = copy.deepcopy(doc); b["particles"]["count"] = 100000; bad["many_discs"] = json.dumps(b)
b = copy.deepcopy(doc); b["protocol"][1] = {"stage": "shear", "inertial_number": 0.01, "steps": 5000000}
bad["many_steps"] = json.dumps(b)
b = copy.deepcopy(doc); b["protocol"].append({"stage": "run", "time": 1e300}); bad["long_run"] = json.dumps(b)
bad["beyond_double"] = small.replace('"seed"', '"seed": 1e400, "x"', 1)
bad["truncated"] = '{"name": '
bad["empty"] = ""
bad["deep"] = "[" * 200 + "]" * 200
bad["array"] = "[1, 2]"
scene_seeds = {**scenes, **{"bad_" + k: v for k, v in bad.items()}}


def request(method, path, body=None, headers=None, token=True):
    lines = [f"{method} {path} HTTP/1.1", "Host: 127.0.0.1"]
    if token:
        lines.append(f"Authorization: Bearer {TOKEN}")
    for k, v in (headers or {}).items():
        lines.append(f"{k}: {v}")
    data = (body or "").encode()
    if body is not None:
        lines.append("Content-Type: application/json")
        lines.append(f"Content-Length: {len(data)}")
    return ("\r\n".join(lines) + "\r\n\r\n").encode() + data


jid, sid = "j0123456789abcdef0123", "s0123456789abcdef0123"
http = {
    "healthz": request("GET", "/healthz", token=False),
    "readyz": request("GET", "/readyz"),
    "metrics": request("GET", "/metrics"),
    "info": request("GET", "/v1/service-info"),
    "submit": request("POST", "/v1/jobs", small),
    "submit_wrapped": request("POST", "/v1/jobs", json.dumps({"scene": doc, "tags": {"a": "b"}}),
                              {"Idempotency-Key": "k1"}),
    "submit_bad": request("POST", "/v1/jobs", bad["every_pointer"]),
    "submit_form": request("POST", "/v1/jobs", "name=x&seed=1").replace(
        b"application/json", b"application/x-www-form-urlencoded"),
    "submit_chunked": (f"POST /v1/jobs HTTP/1.1\r\nAuthorization: bearer {TOKEN}\r\n"
                       "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
                       f"{len(small):x}\r\n{small}\r\n0\r\n\r\n").encode(),
    "sweep": request("POST", "/v1/sweeps", json.dumps(
        {"scene": doc, "parameter": "/seed", "values": [1, 2], "tags": {"a:b": "x"}})),
    "list": request("GET", "/v1/jobs?state=queued&limit=5&tag=a:b"),
    "list_bad": request("GET", "/v1/jobs?state=done&limit=abc&page_token=..%2F"),
    "job": request("GET", f"/v1/jobs/{jid}"),
    "job_path": request("GET", "/v1/jobs/..%2F..%2Fetc%2Fpasswd"),
    "delete": request("DELETE", f"/v1/jobs/{jid}"),
    "cancel": request("POST", f"/v1/jobs/{jid}/cancel"),
    "resume": request("POST", f"/v1/jobs/{jid}/resume"),
    "observables": request("GET", f"/v1/jobs/{jid}/observables?after=-1&wait=9999&limit=x"),
    "events": request("GET", f"/v1/jobs/{jid}/events?after=3", headers={"Last-Event-ID": "abc"}),
    "log": request("GET", f"/v1/jobs/{jid}/log"),
    "trajectory": request("GET", f"/v1/jobs/{jid}/trajectory", headers={"Range": "bytes=0-10"}),
    "analysis": request("GET", f"/v1/jobs/{jid}/analysis"),
    "frames": request("GET", f"/v1/jobs/{jid}/frames/3"),
    "get_sweep": request("GET", f"/v1/sweeps/{sid}"),
    "cancel_sweep": request("POST", f"/v1/sweeps/{sid}/cancel"),
    "ui": request("GET", "/ui/index.html"),
    "put": request("PUT", "/v1/jobs", "{}"),
    "no_token": request("GET", "/v1/jobs", token=False),
    "pipelined": request("GET", "/healthz") + request("POST", "/v1/jobs", small) +
                 request("GET", "/v1/jobs"),
}

for name, seeds in (("scene_codec", {k: v.encode() for k, v in scene_seeds.items()}),
                    ("http_request", http)):
    d = out / name
    d.mkdir(parents=True, exist_ok=True)
    for k, v in seeds.items():
        (d / k).write_bytes(v)
print(f"{len(scene_seeds)} scene seeds, {len(http)} request seeds in {out}")

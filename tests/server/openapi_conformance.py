#!/usr/bin/python3
"""api/openapi.yaml against the real daemon and the code: every route of the spec answers
one of its declared statuses, every route the code registers is in the spec, and every
problem slug the code can send is documented.

usage: openapi_conformance.py path/to/shearcelld path/to/openapi.yaml path/to/scene.json
Uses only the standard library (PyYAML when present, else a small line-based reader).
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

BIN, SPEC, SCENE = sys.argv[1:4]
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
METHODS = ("get", "post", "put", "delete", "patch")


def load_operations(path):
    """{(path, method): set(status codes)} from the spec."""
    text = open(path).read()
    try:
        import yaml  # noqa: PLC0415
        doc = yaml.safe_load(text)
        ops = {}
        for p, item in doc["paths"].items():
            for m, op in item.items():
                if m in METHODS:
                    ops[(p, m)] = {str(s) for s in op["responses"]}
        return ops, set(doc.get("x-problem-types", {}))
    except ImportError:
        pass
    ops, cur_path, cur_method, in_responses, slugs, in_problems = {}, None, None, False, set(), False
    for line in text.splitlines():
        if re.match(r"^\S", line):
            in_problems = line.startswith("x-problem-types:")
            cur_path = None if not line.startswith("paths:") else cur_path
            continue
        if in_problems:
            m = re.match(r"^  ([a-z-]+):", line)
            if m:
                slugs.add(m.group(1))
            continue
        m = re.match(r"^  (/\S*):\s*$", line)
        if m:
            cur_path, cur_method = m.group(1), None
            continue
        m = re.match(r"^    (get|post|put|delete|patch):\s*$", line)
        if m and cur_path:
            cur_method, in_responses = m.group(1), False
            ops[(cur_path, cur_method)] = set()
            continue
        if cur_method and re.match(r"^      responses:", line):
            in_responses = True
            continue
        m = re.match(r'^        "(\d{3})":', line)
        if m and in_responses:
            ops[(cur_path, cur_method)].add(m.group(1))
    return ops, slugs


def route_shape(path):
    """A path with every parameter blanked: /v1/jobs/{id}/frames/{k} and the code's
    /v1/jobs/([^/]+)/frames/([^/]+) compare equal."""
    return re.sub(r"\{[^}]*\}", "{}", path.replace("([^/]+)", "{}"))


def code_routes():
    routes = set()
    # Every file of server/src registers routes (http_api.cpp and the route files it
    # installs). Literal routes only: the 405 refusals are registered from a table.
    src_dir = os.path.join(ROOT, "server/src")
    for name in sorted(os.listdir(src_dir)):
        if not name.endswith(".cpp"):
            continue
        src = open(os.path.join(src_dir, name)).read()
        for m in re.finditer(r'server\.(Get|Post|Delete|Put|Patch)\(\s*(?:R"\((.*?)\)"|"([^"]*)")\s*,', src):
            routes.add((route_shape(m.group(2) or m.group(3)), m.group(1).lower()))
    return routes


def code_slugs():
    src = open(os.path.join(ROOT, "server/src/problem.cpp")).read()
    return set(re.findall(r'\{"([a-z]+(?:-[a-z]+)*)", "[A-Z]', src))


def request(base, method, path, body=None, headers=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method.upper())
    req.add_header("Content-Type", "application/json")
    for k, v in (headers or {}).items():
        req.add_header(k, v)
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def main():
    ops, documented_slugs = load_operations(SPEC)
    failures = []
    spec_shapes = {(route_shape(p), m) for p, m in ops}
    for route in sorted(code_routes()):
        if route not in spec_shapes:
            failures.append(f"route {route[1].upper()} {route[0]} is in the code, not in the spec")
    for slug in sorted(code_slugs() - documented_slugs):
        failures.append(f"problem type {slug} is not documented under x-problem-types")

    data = tempfile.mkdtemp(prefix="shearcell-openapi-")
    err = open(os.path.join(data, "daemon.err"), "w+")
    proc = subprocess.Popen([BIN, "--port", "0", "--data-dir", os.path.join(data, "d"),
                             "--heartbeat-s", "0.2"], stderr=err)
    try:
        port = None
        for _ in range(100):
            err.seek(0)
            m = re.search(r'"event":"listening"[^}]*"port":(\d+)', err.read())
            if m:
                port = int(m.group(1))
                break
            time.sleep(0.1)
        assert port, "no port"
        base = f"http://127.0.0.1:{port}"
        scene = json.load(open(SCENE))
        status, body = request(base, "post", "/v1/jobs", scene)
        assert status == 201, body
        job = json.loads(body)["id"]
        for _ in range(600):
            _, body = request(base, "get", f"/v1/jobs/{job}")
            if json.loads(body)["state"] in ("succeeded", "failed"):
                break
            time.sleep(0.1)
        status, body = request(base, "post", "/v1/sweeps",
                               {"scene": scene, "parameter": "/seed", "values": [3]})
        assert status == 201, body
        sweep = json.loads(body)["id"]
        bodies = {("/v1/jobs", "post"): scene,
                  ("/v1/sweeps", "post"): {"scene": scene, "parameter": "/seed", "values": [4]}}
        order = sorted(ops, key=lambda k: (k[1] == "delete", k[0]))
        for path, method in order:
            concrete = path.replace("{id}", sweep if path.startswith("/v1/sweeps/") else job)
            concrete = concrete.replace("{k}", "-1").replace("{asset}", "app.js")
            status, body = request(base, method, concrete, bodies.get((path, method)))
            declared = ops[(path, method)]
            print(f"{method.upper():6} {path:36} -> {status} (declared {sorted(declared)})")
            if str(status) not in declared:
                failures.append(f"{method.upper()} {path} answered {status}, not declared")
            if status >= 400:
                ctype = "problem" if body.startswith(b"{") and b'"type"' in body else "other"
                if ctype != "problem":
                    failures.append(f"{method.upper()} {path} error is not problem+json")
            # the 404 side of every {id} route
            if "{id}" in path:
                bad = path.replace("{id}", "..").replace("{k}", "-1")
                status, _ = request(base, method, bad, bodies.get((path, method)))
                if str(status) not in declared:
                    failures.append(f"{method.upper()} {bad} answered {status}, not declared")
    finally:
        proc.terminate()
        proc.wait(timeout=15)
    if failures:
        print("\n".join("FAIL: " + f for f in failures))
        return 1
    print(f"PASS: {len(ops)} operations")
    return 0


if __name__ == "__main__":
    sys.exit(main())

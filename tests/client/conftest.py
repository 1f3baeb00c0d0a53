"""Fixtures that run the client against the REAL shearcelld binary.

The daemon comes from $SHEARCELL_DAEMON (ctest sets it to the built target), else
<repo>/build/bin/shearcelld. Each daemon gets an ephemeral port (it prints the real
port as a JSON line on stderr) and a temporary data directory, and is considered up
when /healthz answers 200.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Sequence

import pytest

REPO = Path(__file__).resolve().parents[2]
CLIENT_SRC = REPO / "client" / "python"
sys.path.insert(0, str(CLIENT_SRC))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import shearcell  # noqa: E402
from scenes import small_scene  # noqa: E402


def executor_args(data_dir: Path) -> List[str]:
    """SHEARCELL_EXECUTOR=slurm runs the suite's daemons on Slurm, the job store on the
    shared directory (tests/slurm/run_tests.sh sets it, with a cluster it started)."""
    if os.environ.get("SHEARCELL_EXECUTOR") == "slurm":
        return ["--executor", "slurm", "--shared-dir", str(data_dir), "--slurm-poll-s", "0.25"]
    return []


def daemon_binary() -> Path:
    return Path(os.environ.get("SHEARCELL_DAEMON") or REPO / "build" / "bin" / "shearcelld")


class Daemon:
    """One shearcelld process; restartable on the same port and data directory."""

    def __init__(self, data_dir: Path, log_dir: Path, extra_args: Sequence[str] = (), workers: int = 2) -> None:
        self.binary = daemon_binary()
        self.data_dir = data_dir
        self.log_dir = log_dir
        self.extra_args = list(extra_args)
        self.workers = workers
        self.port: Optional[int] = None
        self.process: Optional[subprocess.Popen] = None
        self.starts = 0

    @property
    def url(self) -> str:
        assert self.port is not None
        return f"http://127.0.0.1:{self.port}"

    def start(self, port: Optional[int] = None, timeout: float = 30.0) -> "Daemon":
        if not self.binary.exists():
            others = sorted(str(p) for p in REPO.glob("build*/bin/shearcelld"))
            hint = f" (found {', '.join(others)})" if others else ""
            pytest.fail(f"shearcelld not found at {self.binary}: build it (cmake --build build) "
                        f"or set SHEARCELL_DAEMON{hint}", pytrace=False)
        self.starts += 1
        log_path = self.log_dir / f"shearcelld-{self.starts}.stderr"
        self.log_path = log_path
        stderr = open(log_path, "wb")
        cmd = [str(self.binary), "--port", str(port if port is not None else 0),
               "--data-dir", str(self.data_dir), "--workers", str(self.workers),
               *executor_args(self.data_dir), *self.extra_args]
        self.process = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=stderr, stdin=subprocess.DEVNULL)
        stderr.close()
        deadline = time.monotonic() + timeout
        self.port = port if port else None
        while self.port is None:
            self._check_alive()
            self.port = _port_from_log(log_path)
            if self.port is None:
                if time.monotonic() > deadline:
                    self.stop()
                    pytest.fail(f"shearcelld printed no port within {timeout} s: {self.log_tail()}")
                time.sleep(0.05)
        while True:
            self._check_alive()
            try:
                with urllib.request.urlopen(self.url + "/healthz", timeout=2) as resp:
                    if resp.status == 200:
                        return self
            except (urllib.error.URLError, OSError):
                pass
            if time.monotonic() > deadline:
                self.stop()
                pytest.fail(f"shearcelld at {self.url} not healthy within {timeout} s: {self.log_tail()}")
            time.sleep(0.05)

    def _check_alive(self) -> None:
        assert self.process is not None
        if self.process.poll() is not None:
            pytest.fail(f"shearcelld exited with {self.process.returncode}: {self.log_tail()}")

    def log_tail(self, lines: int = 20) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])
        except OSError:
            return "(no log)"

    def kill(self) -> None:
        """SIGKILL: a crash, no checkpoint written on the way out."""
        if self.process and self.process.poll() is None:
            self.process.send_signal(signal.SIGKILL)
            self.process.wait(timeout=10)

    def stop(self) -> None:
        if self.process and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=10)

    def client(self, **kw: Any) -> shearcell.Client:
        return shearcell.Client(self.url, **kw)


def _port_from_log(path: Path) -> Optional[int]:
    try:
        text = path.read_text(errors="replace")
    except OSError:
        return None
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("{"):
            continue
        try:
            obj = json.loads(line)
        except ValueError:
            continue
        port = _find_port(obj)
        if port:
            return port
    match = re.search(r'"port"\s*:\s*(\d+)', text)
    return int(match.group(1)) if match and int(match.group(1)) > 0 else None


def _find_port(obj: Any) -> Optional[int]:
    if isinstance(obj, dict):
        value = obj.get("port")
        if isinstance(value, int) and value > 0:
            return value
        for child in obj.values():
            found = _find_port(child)
            if found:
                return found
    return None


@pytest.fixture
def make_daemon(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """A factory of extra daemons (own data dir, optional flags), stopped at teardown."""
    started: List[Daemon] = []

    def make(extra_args: Sequence[str] = (), workers: int = 2) -> Daemon:
        root = tmp_path_factory.mktemp("daemon")
        daemon = Daemon(root / "data", root, extra_args, workers)
        started.append(daemon)
        return daemon.start()

    yield make
    for daemon in started:
        daemon.stop()


@pytest.fixture(scope="session")
def daemon(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Daemon]:
    """The shared daemon most tests talk to."""
    root = tmp_path_factory.mktemp("shared-daemon")
    d = Daemon(root / "data", root)
    d.start()
    yield d
    d.stop()


@pytest.fixture(scope="session")
def client(daemon: Daemon) -> shearcell.Client:
    return daemon.client()


@pytest.fixture(scope="session")
def finished_job(client: shearcell.Client) -> shearcell.Job:
    """One short real run (compress + shear to 0.05 with frames and contacts), shared by
    the tests that only read a finished job."""
    job = client.submit(small_scene(), tags={"suite": "client", "role": "finished"})
    doc = job.wait(progress=False, timeout=120)
    assert doc["state"] == "succeeded", doc
    return job


def run_cli(args: Sequence[str], *, env: Optional[Dict[str, str]] = None, timeout: float = 120,
            cwd: Optional[Path] = None) -> subprocess.CompletedProcess:
    """``python3 -m shearcell ARGS`` from the source tree, as a user would run it."""
    full_env = dict(os.environ)
    full_env["PYTHONPATH"] = str(CLIENT_SRC) + os.pathsep + full_env.get("PYTHONPATH", "")
    full_env.pop("SHEARCELL_URL", None)
    full_env.pop("SHEARCELL_TOKEN", None)
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", "shearcell", *args], capture_output=True, text=True,
                          env=full_env, timeout=timeout, cwd=cwd)

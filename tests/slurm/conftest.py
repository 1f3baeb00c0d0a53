"""The Slurm tests reuse the client suite's daemon fixtures (tests/client/conftest.py):
run_tests.sh sets SHEARCELL_EXECUTOR=slurm, so every daemon they start submits to the
cluster that start_cluster.sh brought up."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path
from typing import Dict, NamedTuple

import pytest

CLIENT_TESTS = Path(__file__).resolve().parents[1] / "client"
sys.path.insert(0, str(CLIENT_TESTS))
_spec = importlib.util.spec_from_file_location("client_conftest", CLIENT_TESTS / "conftest.py")
client_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(client_conftest)

make_daemon = client_conftest.make_daemon
daemon = client_conftest.daemon
client = client_conftest.client
Daemon = client_conftest.Daemon


def pytest_configure(config) -> None:
    if os.environ.get("SHEARCELL_EXECUTOR") != "slurm" or not os.environ.get("SLURM_CONF"):
        raise pytest.UsageError("run these through tests/slurm/run_tests.sh (it starts the cluster)")


class SlurmState(NamedTuple):
    state: str
    reason: str
    name: str


def squeue() -> Dict[str, SlurmState]:
    """Every job slurmctld knows, finished ones included, by id ("12" or "12_3")."""
    out = subprocess.run(["squeue", "--me", "-h", "-r", "--states=all", "-o", "%i|%T|%r|%j"],
                         capture_output=True, text=True, check=True, timeout=30).stdout
    jobs = {}
    for line in out.splitlines():
        parts = line.split("|")
        if len(parts) == 4:
            jobs[parts[0]] = SlurmState(parts[1], parts[2], parts[3])
    return jobs

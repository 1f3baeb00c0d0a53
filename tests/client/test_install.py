"""The documented offline install on Debian 12: a --system-site-packages venv and
``pip install --no-build-isolation`` (no index is reachable, none is needed)."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

from conftest import CLIENT_SRC

SYSTEM_PYTHON = "/usr/bin/python3"


def _venv_available() -> bool:
    probe = subprocess.run([SYSTEM_PYTHON, "-c", "import venv, ensurepip"], capture_output=True)
    return probe.returncode == 0


def test_venv_install_then_run(tmp_path, daemon) -> None:
    if not os.path.exists(SYSTEM_PYTHON) or not _venv_available():
        pytest.skip("python3-venv is missing (apt-get install python3-venv): cannot test the venv install")
    # Install from a copy so the in-tree build (build/, *.egg-info) never touches the
    # checkout that other work shares.
    source = tmp_path / "src"
    shutil.copytree(CLIENT_SRC, source, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    env_dir = tmp_path / "env"
    subprocess.run([SYSTEM_PYTHON, "-m", "venv", "--system-site-packages", str(env_dir)], check=True)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    pip = subprocess.run([str(env_dir / "bin" / "pip"), "install", "--no-build-isolation", str(source)],
                         capture_output=True, text=True, env=env, timeout=170)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    python = str(env_dir / "bin" / "python")
    where = subprocess.run([python, "-c", "import shearcell, shearcell.trajectory, shearcell.plots;"
                            "print(shearcell.__file__, shearcell.__version__)"],
                           capture_output=True, text=True, env=env, cwd=tmp_path, check=True)
    assert str(env_dir) in where.stdout, where.stdout
    run = subprocess.run([python, "-m", "shearcell", "status", "--url", daemon.url],
                         capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    script = subprocess.run([str(env_dir / "bin" / "shearcell-client"), "--help"], capture_output=True, text=True, env=env)
    assert script.returncode == 0 and "submit" in script.stdout

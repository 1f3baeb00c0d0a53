"""Without numpy/h5py/matplotlib the optional modules say which Debian package to install."""

from __future__ import annotations

import subprocess
import sys

from conftest import CLIENT_SRC

BLOCK = "import sys; sys.modules['h5py'] = None; sys.modules['matplotlib'] = None; "


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", BLOCK + code], capture_output=True, text=True,
                          env={"PYTHONPATH": str(CLIENT_SRC), "PATH": "/usr/bin:/bin"})


def test_client_imports_without_the_optional_modules() -> None:
    result = _run("import shearcell, shearcell.trajectory, shearcell.plots, shearcell.cli; print('ok')")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


def test_reader_names_the_debian_packages(tmp_path) -> None:
    result = _run("from shearcell.trajectory import Trajectory\n"
                  f"Trajectory({str(tmp_path / 'x.h5')!r})")
    assert result.returncode != 0
    assert "install the Debian package python3-h5py (and python3-numpy) and run with /usr/bin/python3" in result.stderr


def test_plots_name_the_debian_package(tmp_path) -> None:
    result = _run("from shearcell import plots\n"
                  f"plots.plot_sweep([{{'value': 0.1, 'mu_star': 0.3}}], {str(tmp_path / 'x.png')!r})")
    assert result.returncode != 0
    assert "python3-matplotlib" in result.stderr and "/usr/bin/python3" in result.stderr


def test_plot_command_exit_code_without_h5py(tmp_path) -> None:
    path = tmp_path / "x.h5"
    path.write_bytes(b"\x89HDF\r\n\x1a\n")
    result = _run(f"from shearcell.cli import main; sys.exit(main(['plot', {str(path)!r}, '--out', {str(tmp_path)!r}]))")
    assert result.returncode == 10, result.stderr
    assert "python3-h5py" in result.stderr and result.stderr.count("\n") == 1

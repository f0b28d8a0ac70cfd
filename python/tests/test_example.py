"""The example of docs/python.md runs (quick mode) and the installed package imports from its prefix."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_example_script(tmp_path):
    plot = tmp_path / "kernels.png"
    done = subprocess.run([sys.executable, str(ROOT / "examples/python/robot_kernels.py"), "--quick", "--plot",
                           str(plot)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert [line.split()[0] for line in lines[1:5]] == ["pol", "rbf", "rbfs", "mkl"]
    assert plot.stat().st_size > 1000 and plot.read_bytes()[:4] == b"\x89PNG"
    assert lines[-1].startswith("saved and loaded: <dynkern.Model N=3")


def test_cmake_install_puts_an_importable_package_under_the_prefix(tmp_path):
    build = os.environ.get("DYNKERN_BUILD_DIR")
    if not build:
        pytest.skip("DYNKERN_BUILD_DIR unset (ctest sets it)")
    subprocess.run(["cmake", "--install", build, "--component", "python", "--prefix", str(tmp_path)], check=True,
                   capture_output=True)
    packages = list(tmp_path.glob("lib/python3*/*-packages/dynkern/__init__.py"))
    assert len(packages) == 1, list(tmp_path.rglob("*"))
    site = packages[0].parent.parent
    code = "import dynkern, sys; print(dynkern.__file__); print(dynkern.Robot.random(2, seed=1).dof)"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**env, "PYTHONPATH": str(site)})
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == [str(packages[0]), "2"]

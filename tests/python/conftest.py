# SPDX-License-Identifier: GPL-3.0-or-later
"""Fixtures of the Python package's suite: the geardyn program beside the package (its
outputs are the reference every call is compared with) and the source tree's examples."""
import os
import subprocess

import pytest

import geardyn

SOURCE_DIR = os.environ.get("GEARDYN_SOURCE_DIR") or os.path.abspath(
    os.path.join(os.path.dirname(__file__), "..", ".."))


@pytest.fixture(scope="session")
def program() -> str:
    """The geardyn program of the same build (GEARDYN_PROGRAM, set by CTest)."""
    path = os.environ.get("GEARDYN_PROGRAM") or geardyn._config.PROGRAM
    assert path and os.path.exists(path), f"no geardyn program at {path}"
    return path


@pytest.fixture(scope="session")
def example():
    """The path of examples/NAME.yaml."""
    return lambda name: os.path.join(SOURCE_DIR, "examples", name + ".yaml")


def run_program(program, *args, check=True):
    """geardyn ARGS...: the completed process (text)."""
    p = subprocess.run([program, *args], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


@pytest.fixture(scope="session")
def cli(program):
    return lambda *args, check=True: run_program(program, *args, check=check)

"""What the Python package's tests share: the C++ programs they compare with, and a folder in
the build tree for their files (CTest passes them in the environment)."""

import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


def _program(variable):
    path = os.environ.get(variable)
    if not path or not os.path.exists(path):
        pytest.skip("%s is not set (run the tests through CTest)" % variable)
    return path


@pytest.fixture(scope="session")
def tool():
    """Runs the colorvol tool; returns its CompletedProcess (text)."""
    path = _program("COLORVOL_TOOL")

    def run(*args, check=True):
        result = subprocess.run([path] + [str(a) for a in args], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError("colorvol %s failed (%d): %s" % (" ".join(map(str, args)), result.returncode, result.stderr))
        return result

    return run


@pytest.fixture(scope="session")
def reference():
    """Runs ColorVolPythonReference (one C++ filter on a file)."""
    path = _program("COLORVOL_PYTHON_REFERENCE")

    def run(*args):
        result = subprocess.run([path] + [str(a) for a in args], capture_output=True, text=True)
        if result.returncode != 0:
            raise AssertionError("ColorVolPythonReference %s failed: %s" % (" ".join(map(str, args)), result.stderr))

    return run


@pytest.fixture(scope="session")
def shared_data():
    path = os.environ.get("COLORVOL_SHARED_DATA_DIR", "")
    if not os.path.isdir(os.path.join(path, "vhp-head")):
        pytest.skip("the shared Visible Human data is absent")
    return path

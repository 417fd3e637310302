# pytest fixtures of the Python module's tests (run by ctest: tests/python/CMakeLists.txt sets the
# environment; by hand: PYTHONPATH=build/python SCANTWIN_BUILD_DIR=build /usr/bin/python3 -m pytest tests/python).
import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("SCANTWIN_BUILD_DIR", ROOT / "build"))
sys.path.insert(0, str(BUILD / "python"))
DATA = ROOT / "tests" / "data"
PUBLIC = DATA / "public_paperlike"


@pytest.fixture(scope="session")
def designer_exe():
    exe = pathlib.Path(os.environ.get("SCANTWIN_DESIGNER_EXE", BUILD / "designer" / "designer"))
    assert exe.is_file(), "designer executable not built: %s" % exe
    return exe


@pytest.fixture(scope="session")
def stage_sim_exe():
    exe = pathlib.Path(os.environ.get("SCANTWIN_STAGE_SIM_EXE", BUILD / "stage_sim" / "stage_sim"))
    assert exe.is_file(), "stage_sim executable not built: %s" % exe
    return exe


@pytest.fixture(scope="session")
def public():
    import scantwin
    p = scantwin.read_plant_csv(PUBLIC / "plant.csv")
    c = scantwin.read_controller_csv(PUBLIC / "controller.csv")
    e = scantwin.read_errors_csv(PUBLIC / "errors.csv")
    return p, c, e

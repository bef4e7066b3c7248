"""Paths of the repository, and the project's Pinocchio oracle (scripts/pinocchio_oracle.py)."""
import importlib.util
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
LWR = ROOT / "models" / "lwr4plus.urdf"
PANDA = ROOT / "tests" / "data" / "panda.urdf"


def load_oracle():
    spec = importlib.util.spec_from_file_location("pinocchio_oracle", ROOT / "scripts" / "pinocchio_oracle.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def oracle():
    pytest.importorskip("pinocchio")
    return load_oracle()


SCENARIOS = ROOT / "scenarios"


def hfic_cli():
    """The `hfic` command-line tool the bindings are compared with: $HFIC_BIN (set by .ci/run
    to the tool it just installed from the same checkout), else `hfic` on PATH. The comparison
    is only meaningful against a tool built from the same sources on the same machine (faer
    picks its SIMD kernels at run time), so a test without it is skipped, never faked."""
    import os
    import shutil

    path = os.environ.get("HFIC_BIN") or shutil.which("hfic")
    if not path:
        pytest.skip("no hfic tool: set HFIC_BIN to a build of this checkout (cargo install --path .)")
    return path

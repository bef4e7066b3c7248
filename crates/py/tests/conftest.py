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

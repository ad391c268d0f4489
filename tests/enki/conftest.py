"""The Enki tests run on the system python (python3-enki2 is built for it) in a
venv with the system site packages; the FMU helper and the build fixtures are
tests/python's."""

import importlib.util
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
PY = HERE.parent / "python"
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(PY))

_spec = importlib.util.spec_from_file_location("python_conftest", PY / "conftest.py")
python_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(python_conftest)

ROOT = python_conftest.ROOT
cargo_bin = python_conftest.cargo_bin
free_port = python_conftest.free_port
dist = python_conftest.dist

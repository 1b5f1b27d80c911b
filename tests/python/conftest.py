"""Fixtures for the FMU tests: the packaged FMUs (built by `cargo run --release -p fmu-build`
if missing), extracted once, and FMU2Slave instances whose log messages are captured."""

import os
import pathlib
import subprocess
from ctypes import byref

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy import calloc, free
from fmpy.logging import addLoggerProxy

from project import BIN, FMU_DIR, ROOT

NAMES = ["Pantograph", "Catenary", "ContactLine", "TrainBody", "Oscillator"]


def fmu_path(name):
    p = pathlib.Path(FMU_DIR) / f"{name}.fmu"
    if not p.exists():
        subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmu-build"], cwd=ROOT, check=True)
    return p


class Fmu:
    """An extracted FMU: path, model description, value references by name."""

    def __init__(self, name, tmp):
        self.name = name
        self.path = fmu_path(name)
        self.md = read_model_description(str(self.path))
        self.dir = extract(str(self.path), unzipdir=str(tmp / name))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}

    def slave(self, instance_name, guid=None, logging_on=False):
        """Instantiated FMU2Slave; `s.messages` collects (status, category, message)."""
        s = FMU2Slave(
            guid=self.md.guid if guid is None else guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        messages = []

        def log(env, name, status, category, message):
            messages.append((status, category.decode(), message.decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(cb))  # fmpy's C proxy formats the variadic message
        s.messages = messages
        s._keep = (cb, log)  # the callbacks must outlive the instance
        try:
            s.instantiate(callbacks=cb, loggingOn=logging_on)
        except Exception as e:
            s.freeLibrary()
            raise RuntimeError(f"Failed to instantiate {instance_name}: " + "; ".join(m for _, _, m in messages)) from e
        return s


@pytest.fixture(scope="session")
def binary():
    """The release binary `contactline`."""
    if not os.access(BIN, os.X_OK):
        pytest.fail(f"{BIN} is missing: build it with `cargo build --release` (scripts/test-all does)")
    return BIN


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fmus")
    return {n: Fmu(n, tmp) for n in NAMES}


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: runs several CLI processes (a Dask LocalCluster); deselect with -m 'not slow'")

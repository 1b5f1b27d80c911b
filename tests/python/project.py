"""Where the tests find the project and its build products: one place, honouring
CARGO_TARGET_DIR (scripts/test-all builds the release binary and the FMUs before pytest runs)."""

import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
BIN = os.path.join(TARGET, "release", "contactline")
FMU_DIR = os.path.join(TARGET, "fmu")


def script(name):
    """Path of a master script in scripts/."""
    return os.path.join(ROOT, "scripts", name)

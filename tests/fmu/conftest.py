"""Fixtures shared by the FMU tests: the project's FMUs, built once per session.

`$DILATEDDEM_FMU` / `$SDOF_OSCILLATOR_FMU` name ready FMUs; otherwise each is built with its
packaging command (`cargo run --release -p PACKAGE --bin package -- --out FILE`) into a
temporary folder whose name has a space, on purpose (resource URIs must be percent-encoded).
"""

import os
import shutil
import subprocess
import tempfile
from contextlib import contextmanager
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

ROOT = Path(__file__).resolve().parents[2]


def build_fmu(env, package, name):
    given = os.environ.get(env)
    if given:
        return given
    out = Path(tempfile.mkdtemp(prefix="dilateddem fmu ")) / name
    subprocess.run(["cargo", "run", "--release", "-q", "-p", package, "--bin", "package", "--",
                    "--out", str(out)], cwd=ROOT, check=True)
    return str(out)


@pytest.fixture(scope="session")
def dem_fmu():
    """Path of DilatedDEM.fmu."""
    return build_fmu("DILATEDDEM_FMU", "dilateddem-fmu", "DilatedDEM.fmu")


@pytest.fixture(scope="session")
def osc_fmu():
    """Path of SdofOscillator.fmu (the partner FMU of the coupled examples)."""
    return build_fmu("SDOF_OSCILLATOR_FMU", "sdof-oscillator", "SdofOscillator.fmu")


@contextmanager
def unpacked_fmu(path, prefix):
    """(model description, unzip folder, value references by name) of the FMU at `path`,
    unzipped into a fresh folder named with `prefix` that is removed afterwards."""
    md = read_model_description(path)
    d = extract(path, unzipdir=tempfile.mkdtemp(prefix=prefix))
    try:
        yield md, d, {v.name: v.valueReference for v in md.modelVariables}
    finally:
        shutil.rmtree(d, ignore_errors=True)

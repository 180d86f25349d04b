"""Shared fixtures of the Python module's tests (run by ctest: tests/CMakeLists.txt).

The module is build/python/swell*.so (PYTHONPATH), the command line SWELL_BINARY, the sources
SWELL_SOURCE_DIR. Renders are small (32 x 24, a few spp) to keep the suite fast.
"""
import os
import subprocess

import numpy as np
import pytest

SOURCE_DIR = os.environ.get("SWELL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("SWELL_BINARY", os.path.join(SOURCE_DIR, "build", "swell"))
CORNELL = os.path.join(SOURCE_DIR, "scenes", "cornell-box", "cornell-box.json")
SHARED_OBJ = os.path.join(SOURCE_DIR, "..", "shared", "scenes", "cornell-box", "CornellBox-Original.obj")

# The settings of most renders here: small and quick.
SMALL = dict(width=32, height=24, spp=4)


def require_cornell():
    if not os.path.exists(SHARED_OBJ):
        pytest.skip("../shared/scenes/cornell-box is missing (the public scenes)")


def run_cli(*args, env=None):
    """`swell ARGS`: (exit code, stdout + stderr)."""
    r = subprocess.run([BINARY, *args], capture_output=True, text=True, env=env, timeout=300)
    return r.returncode, r.stdout + r.stderr


def read_exr(path):
    """An EXR as an H x W x C float32 array, top row first (OpenImageIO, python3-openimageio)."""
    oiio = pytest.importorskip("OpenImageIO")
    inp = oiio.ImageInput.open(str(path))
    assert inp, oiio.geterror()
    pixels = inp.read_image(oiio.FLOAT)
    inp.close()
    return np.asarray(pixels, dtype=np.float32)


@pytest.fixture(scope="session")
def swell():
    import swell as module
    return module


@pytest.fixture(scope="session")
def cornell(swell):
    require_cornell()
    return swell.load_scene(CORNELL)

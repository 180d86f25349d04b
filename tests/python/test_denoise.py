"""The denoiser (Intel Open Image Denoise through pyoidn's library): from Python and as
`swell render --denoise`. Tests that need the library skip, saying so, where it is absent."""
import importlib.util
import os

import numpy as np
import pytest

from conftest import CORNELL, SMALL, SOURCE_DIR, read_exr, run_cli


def oidn_available():
    if os.environ.get("SWELL_OIDN_LIBRARY"):
        return True
    if importlib.util.find_spec("pyoidn") is not None:
        return True
    return os.path.exists(os.path.join(SOURCE_DIR, "deps", "python", "pyoidn"))


needs_oidn = pytest.mark.skipif(
    not oidn_available(),
    reason="pyoidn is not installed (./scripts/setup.sh installs it into deps/python)")


def expect_constant(out, image):
    """Within 1% of the constant: each channel's mean, and every pixel 8 or more pixels from the
    border. OIDN's network itself moves the outermost pixels of a flat image by up to 5% (grey)
    and more in a saturated channel's corner (pyoidn.denoise gives the same, bit for bit)."""
    assert out.shape == image.shape and out.dtype == np.float32
    error = np.abs(out / image - 1)
    assert np.abs(out.mean(axis=(0, 1)) / image[0, 0] - 1).max() < 0.01
    assert error[8:-8, 8:-8].max() < 0.01, error[8:-8, 8:-8].max()


@needs_oidn
def test_a_constant_image_comes_back_within_1_percent(swell):
    for colour in [(0.5, 0.5, 0.5), (0.5, 0.25, 2.0), (20.0, 20.0, 20.0)]:
        image = np.full((64, 48, 3), colour, np.float32)
        expect_constant(swell.denoise(image), image)
        albedo = np.full_like(image, 0.7)
        normal = np.zeros_like(image)
        normal[..., 2] = 1
        expect_constant(swell.denoise(image, albedo=albedo, normal=normal), image)


@needs_oidn
def test_denoising_reduces_the_noise_of_a_render(swell, cornell):
    noisy = swell.render(cornell, width=64, height=64, spp=4)
    clean = swell.render(cornell, width=64, height=64, spp=256)
    denoised = swell.denoise(noisy.image)
    assert (swell.compare(denoised, clean)["relmse_mean"] <
            0.5 * swell.compare(noisy, clean)["relmse_mean"])


@needs_oidn
def test_render_denoise_keeps_the_raw_image_and_writes_the_denoised_beside_it(swell, cornell,
                                                                               tmp_path):
    out = tmp_path / "x.exr"
    code, text = run_cli("render", CORNELL, "--width", "32", "--height", "24", "--spp", "4",
                         "--denoise", "-q", "-o", str(out), "-o", str(tmp_path / "x.png"),
                         "--stats-json", str(tmp_path / "s.json"))
    assert code == 0, text
    raw = swell.render(cornell, **SMALL)
    assert np.array_equal(read_exr(out), raw.image)  # the raw estimate, untouched
    denoised = read_exr(tmp_path / "x.denoised.exr")
    assert (tmp_path / "x.denoised.png").exists()
    assert np.allclose(denoised, swell.denoise(raw.image), rtol=1e-4, atol=1e-5)
    r = swell.render(cornell, denoise=True, **SMALL)
    assert np.array_equal(r.image, raw.image)
    assert np.allclose(r.denoised, denoised, rtol=1e-4, atol=1e-5)
    assert r.stats["denoise"]["filter"] == "RT"
    r.write(tmp_path / "py.exr")
    assert (tmp_path / "py.denoised.exr").exists()


def test_a_missing_library_is_an_error_that_says_how_to_install_it(swell, cornell, tmp_path):
    env = dict(os.environ, SWELL_OIDN_LIBRARY=str(tmp_path / "libOpenImageDenoise.so.2"))
    code, text = run_cli("render", CORNELL, "--width", "8", "--height", "8", "--spp", "1",
                         "--denoise", "-o", str(tmp_path / "x.exr"), env=env)
    assert code == 1, text
    assert "--denoise: cannot load" in text and "pip install pyoidn==2.5.1.0" in text, text
    assert "rendering" not in text and not (tmp_path / "x.exr").exists()
    # The module, in a process of its own (the library is loaded once per process).
    import subprocess
    import sys
    script = ("import numpy, swell\n"
              "try:\n swell.denoise(numpy.ones((4, 4, 3), numpy.float32))\n"
              "except ValueError as e:\n print('ValueError:', e)\n")
    r = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True)
    assert "ValueError: denoise(): cannot load" in r.stdout, r.stdout + r.stderr
    assert "pip install pyoidn" in r.stdout


@needs_oidn
def test_the_albedo_and_normal_aovs_are_the_auxiliary_images(swell, cornell, tmp_path):
    r = swell.render(cornell, aovs=("albedo", "normal"), denoise=True, **SMALL)
    assert r.stats["denoise"]["auxiliary"] == ["albedo", "normal"]
    expected = swell.denoise(r.image, albedo=r.aovs["albedo"], normal=r.aovs["normal"])
    assert np.allclose(r.denoised, expected, rtol=1e-4, atol=1e-5)
    assert not np.allclose(r.denoised, swell.denoise(r.image), rtol=1e-3, atol=1e-4)
    # The command line: --denoise with --aov, even with a PNG output alone.
    png = tmp_path / "x.png"
    code, text = run_cli("render", CORNELL, "--width", "32", "--height", "24", "--spp", "4",
                         "--aov", "albedo,normal", "--denoise", "-q", "-o", str(png),
                         "-o", str(tmp_path / "x.exr"))
    assert code == 0, text
    assert np.allclose(read_exr(tmp_path / "x.denoised.exr"), expected, rtol=1e-4, atol=1e-5)
    assert png.exists() and (tmp_path / "x.denoised.png").exists()

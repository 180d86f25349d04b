"""The Python module against the command line: the same image bit for bit, the same checks and
messages for every keyword, and the behaviour of a render (threads, the GIL, Ctrl-C)."""
import ast
import json
import os
import signal
import threading
import time

import numpy as np
import pytest

from conftest import BINARY, CORNELL, SMALL, SOURCE_DIR, read_exr, require_cornell, run_cli


def test_render_is_the_command_lines_render_bit_for_bit(swell, cornell, tmp_path):
    settings = dict(width=32, height=24, spp=8, seed=7, sampling="cosine", lights="nee")
    exr, stats_json = tmp_path / "cli.exr", tmp_path / "cli.json"
    code, out = run_cli("render", CORNELL, "--width", "32", "--height", "24", "--spp", "8",
                        "--seed", "7", "--sampling", "cosine", "--lights", "nee", "-q",
                        "-o", str(exr), "--stats-json", str(stats_json))
    assert code == 0, out
    r = swell.render(cornell, **settings)
    cli = read_exr(exr)
    assert cli.shape == r.image.shape
    assert np.array_equal(cli, r.image), "max difference %g" % np.abs(cli - r.image).max()
    # The same statistics: the keys of the stats JSON, the settings and the sample counts.
    cli_stats = json.loads(stats_json.read_text())
    assert set(cli_stats) == set(r.stats)
    assert cli_stats["settings"] == r.stats["settings"]
    assert cli_stats["samples"] == r.stats["samples"]
    assert set(cli_stats["kernels"]) == set(r.stats["kernels"])  # the per-kernel table
    for name, row in cli_stats["kernels"].items():
        assert row["launches"] == r.stats["kernels"][name]["launches"], name
    # Render.write writes what -o writes.
    r.write(tmp_path / "py.exr")
    assert np.array_equal(read_exr(tmp_path / "py.exr"), cli)


def test_checkpoint_and_resume_continue_the_command_lines_render_bit_for_bit(swell, cornell,
                                                                             tmp_path):
    settings = dict(width=24, height=16, seed=3)
    straight = swell.render(cornell, spp=8, **settings)
    # A checkpoint the module writes, continued by the module.
    ck = tmp_path / "a.ck"
    half = swell.render(cornell, spp=4, checkpoint=str(ck), **settings)
    assert ck.exists() and half.spp == 4.0
    resumed = swell.render(cornell, spp=8, resume=str(ck), **settings)
    assert np.array_equal(resumed.image, straight.image)
    # One the command line writes, continued by the module.
    cli_ck = tmp_path / "cli.ck"
    code, out = run_cli("render", CORNELL, "--width", "24", "--height", "16", "--seed", "3",
                        "--spp", "4", "-q", "-o", str(tmp_path / "cli.exr"),
                        "--checkpoint", str(cli_ck))
    assert code == 0, out
    assert np.array_equal(swell.render(cornell, spp=8, resume=str(cli_ck), **settings).image,
                          straight.image)
    # Another render's checkpoint is refused with the command line's message.
    with pytest.raises(ValueError, match="cannot resume: the checkpoint was made with seed"):
        swell.render(cornell, spp=8, resume=str(ck), width=24, height=16, seed=4)


def test_image_is_float32_height_by_width_by_3_with_row_0_the_top(swell, cornell):
    r = swell.render(cornell, width=40, height=30, spp=4)
    assert r.image.dtype == np.float32
    assert r.image.shape == (30, 40, 3)
    assert r.image.flags["C_CONTIGUOUS"]
    assert (r.width, r.height, r.complete, r.spp) == (40, 30, True, 4.0)
    # The ceiling light (radiance about 17) is in the top third of the image, the floor, lit
    # indirectly, in the bottom third.
    lum = r.image.mean(axis=2)
    top, bottom = lum[:10].max(), lum[-10:].max()
    assert top > 5.0 and bottom < 2.0, (top, bottom)


def test_a_scene_renders_many_times_with_the_same_result(swell, cornell):
    a = swell.render(cornell, **SMALL)
    b = swell.render(cornell, spp=8, width=32, height=24)
    c = swell.render(cornell, **SMALL)
    assert np.array_equal(a.image, c.image)
    assert not np.array_equal(a.image, b.image)


def keyword_cases():
    """(keyword, value, command-line arguments): a refused value of every keyword."""
    bad = "bogus-x"
    cases = []
    for kw in ["width", "height", "spp", "max_bounces", "seed", "paths", "samples_per_slot",
               "local_size", "roulette_start", "chunk_spp", "device_memory"]:
        cases.append((kw, bad, ["--" + kw.replace("_", "-"), bad]))
        cases.append((kw, -1, ["--" + kw.replace("_", "-"), "-1"]))
    cases.append(("spp", 0, ["--spp", "0"]))
    cases.append(("max_bounces", 1025, ["--max-bounces", "1025"]))
    cases.append(("spp", 2.5, ["--spp", "2.5"]))
    for kw in ["sampling", "lights", "environment_sampling", "emitter_sampling", "sampler",
               "integrator", "roulette"]:
        cases.append((kw, bad, ["--" + kw.replace("_", "-"), bad]))
    for kw in ["two_sided_lights", "denoise", "spatial_splits"]:
        cases.append((kw, bad, ["--" + kw.replace("_", "-") + "=" + bad]))
    for kw in ["camera_pos", "look_at", "up"]:
        cases.append((kw, (1, 2), ["--" + kw.replace("_", "-"), "1,2"]))
    cases.append(("fov", 0, ["--fov", "0"]))
    cases.append(("fov", bad, ["--fov", bad]))
    cases.append(("up", (0, 0, 0), ["--up", "0,0,0"]))
    cases.append(("time_limit", -1, ["--time-limit", "-1"]))
    cases.append(("time_limit", float("nan"), ["--time-limit", "nan"]))
    cases.append(("environment", bad, ["--environment", bad]))
    cases.append(("environment_strength", -1, ["--environment-strength", "-1"]))
    cases.append(("device", "no-such-device", ["--device", "no-such-device"]))
    cases.append(("aovs", ("albedo", bad), ["--aov", "albedo," + bad]))
    cases.append(("aovs", "albedo,,depth", ["--aov", "albedo,,depth"]))
    return cases


@pytest.mark.parametrize("keyword,value,args", keyword_cases(),
                         ids=[f"{k}={v!r}" for k, v, _ in keyword_cases()])
def test_every_keyword_is_checked_like_the_option_with_its_message(swell, cornell, tmp_path,
                                                                   keyword, value, args):
    small = {k: v for k, v in dict(width=8, height=8, spp=1).items() if k != keyword}
    small_args = [a for k, v in small.items() for a in ("--" + k, str(v))]
    code, out = run_cli("render", CORNELL, *args, *small_args, "-q", "-o", str(tmp_path / "x.exr"))
    assert code != 0, out
    with pytest.raises(ValueError) as e:
        swell.render(cornell, **small, **{keyword: value})
    message = str(e.value)
    assert message, out
    assert message in out, f"python: {message}\ncli: {out}"


def test_every_option_of_the_command_line_is_a_keyword(swell, cornell):
    code, out = run_cli("render", "--help")
    assert code == 0
    # The option lines of --help: "  -o,--output TEXT ...", "  --spp INT=64 ...".
    flags = {name[2:].replace("-", "_")
             for line in out.splitlines() if line.lstrip().startswith("-")
             for name in line.split()[0].split(",") if name.startswith("--")}
    unavailable = {"output", "stats_json", "snapshot", "snapshot_spp", "quiet", "help",
                   "aov_files", "aov"}
    keywords = set(swell.render_keywords())
    assert flags - unavailable <= keywords, flags - unavailable - keywords
    assert "aov" in flags and "aovs" in keywords  # --aov is aovs=
    for kw in unavailable - {"help"}:
        with pytest.raises(ValueError, match="not available from Python"):
            swell.render(cornell, **{kw: "x"})


def test_the_type_stubs_list_every_keyword(swell):
    stub = os.path.join(SOURCE_DIR, "python", "swell.pyi")
    tree = ast.parse(open(stub).read())
    render = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "render")
    stubbed = {a.arg for a in render.args.kwonlyargs}
    assert stubbed == set(swell.render_keywords())


def test_an_unknown_keyword_is_a_type_error(swell, cornell):
    with pytest.raises(TypeError, match="unexpected keyword argument 'spps'"):
        swell.render(cornell, spps=4)


def test_a_bad_scene_raises_scene_error_with_the_command_lines_message(swell, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"objs": [{"path": "missing.obj"}], "spp": 4}')
    code, out = run_cli("render", str(bad), "-q", "-o", str(tmp_path / "x.exr"))
    assert code != 0
    with pytest.raises(swell.SceneError) as e:
        swell.load_scene(bad)
    assert str(e.value) in out
    assert isinstance(e.value, ValueError)
    with pytest.raises(swell.SceneError):
        swell.load_scene(tmp_path / "nothing-here.json")


def test_keyboard_interrupt_stops_and_leaves_a_usable_partial_render(swell, cornell, tmp_path):
    calls = []

    def progress(done, spp, seconds):
        calls.append(done)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C does

    with pytest.raises(KeyboardInterrupt) as e:
        swell.render(cornell, width=64, height=64, spp=100000, paths=4096, progress=progress)
    assert isinstance(e.value, swell.RenderInterrupted)
    partial = e.value.render
    assert not partial.complete
    assert 0 < partial.spp < 100000
    assert partial.image.shape == (64, 64, 3)
    assert np.isfinite(partial.image).all() and partial.image.mean() > 0.05
    partial.write(tmp_path / "partial.exr")
    assert swell.compare(tmp_path / "partial.exr", partial)["relmse_mean"] == 0.0
    assert partial.stats["samples"] > 0
    # The scene renders again afterwards.
    assert swell.render(cornell, **SMALL).complete


def test_an_exception_of_the_progress_callable_stops_the_render(swell, cornell):
    def progress(done, spp, seconds):
        raise KeyboardInterrupt

    with pytest.raises(swell.RenderInterrupted) as e:
        swell.render(cornell, width=64, height=64, spp=100000, paths=4096, progress=progress)
    assert e.value.render.spp < 100000

    def fails(done, spp, seconds):
        raise RuntimeError("from progress")

    with pytest.raises(RuntimeError, match="from progress") as e:
        swell.render(cornell, width=64, height=64, spp=100000, paths=4096, progress=fails)
    assert e.value.render.spp < 100000


def test_two_threads_render_two_scenes_and_the_gil_is_released(swell):
    require_cornell()
    scenes = [swell.load_scene(CORNELL), swell.load_scene(CORNELL)]
    results = [None, None]
    ticks = []

    def work(i):
        results[i] = swell.render(scenes[i], seed=i + 1, width=32, height=24, spp=64).image

    def tick():
        while any(t.is_alive() for t in threads):
            ticks.append(1)
            time.sleep(0.001)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    ticker = threading.Thread(target=tick)
    ticker.start()
    for t in threads:
        t.join()
    ticker.join()
    for i in range(2):
        assert results[i] is not None
        assert results[i].shape == (24, 32, 3) and np.isfinite(results[i]).all()
    assert not np.array_equal(results[0], results[1])  # two seeds
    # This thread ran while both rendered: the GIL was released.
    assert len(ticks) > 10, len(ticks)


def test_devices_are_a_list_of_dicts(swell):
    devices = swell.devices()
    assert isinstance(devices, list) and devices
    for d in devices:
        assert {"index", "name", "platform", "type", "global_memory"} <= set(d)
    code, out = run_cli("devices")
    assert devices[0]["name"] in out


def test_compare_gives_the_command_lines_statistics(swell, cornell, tmp_path):
    a = swell.render(cornell, **SMALL)
    b = swell.render(cornell, seed=1, **SMALL)
    a.write(tmp_path / "a.exr")
    b.write(tmp_path / "b.exr")
    code, out = run_cli("compare", str(tmp_path / "a.exr"), str(tmp_path / "b.exr"),
                        "--json", str(tmp_path / "c.json"))
    assert code == 0, out
    cli = json.loads((tmp_path / "c.json").read_text())
    assert (cli.pop("test"), cli.pop("reference")) == (str(tmp_path / "a.exr"), str(tmp_path / "b.exr"))
    assert swell.compare(a, b) == cli
    assert swell.compare(a.image, a)["relmse_mean"] == 0.0
    with pytest.raises(ValueError, match="size|differ"):
        swell.compare(a, np.zeros((4, 4, 3), np.float32))


def test_aovs_are_the_command_lines_exr_layers_bit_for_bit(swell, cornell, tmp_path):
    exr = tmp_path / "cli.exr"
    code, out = run_cli("render", CORNELL, "--width", "32", "--height", "24", "--spp", "4",
                        "--aov", "albedo,normal,depth", "-q", "-o", str(exr))
    assert code == 0, out
    r = swell.render(cornell, aovs=("albedo", "normal", "depth"), **SMALL)
    assert set(r.aovs) == {"albedo", "normal", "depth"}
    assert r.aovs["albedo"].shape == (24, 32, 3) and r.aovs["albedo"].dtype == np.float32
    assert r.aovs["normal"].shape == (24, 32, 3)
    assert r.aovs["depth"].shape == (24, 32)
    oiio = pytest.importorskip("OpenImageIO")
    spec = oiio.ImageInput.open(str(exr)).spec()
    names = list(spec.channelnames)
    cli = read_exr(exr)
    layer = lambda *n: cli[..., [names.index(c) for c in n]]
    assert np.array_equal(layer("R", "G", "B"), r.image)
    assert np.array_equal(layer("albedo.R", "albedo.G", "albedo.B"), r.aovs["albedo"])
    assert np.array_equal(layer("N.X", "N.Y", "N.Z"), r.aovs["normal"])
    assert np.array_equal(layer("Z")[..., 0], r.aovs["depth"])
    # The image alone is the same with or without AOVs, and Render.write writes the layers.
    assert np.array_equal(swell.render(cornell, **SMALL).image, r.image)
    r.write(tmp_path / "py.exr")
    assert np.array_equal(read_exr(tmp_path / "py.exr"), cli)
    assert swell.render(cornell, aovs=(), **SMALL).aovs == {}

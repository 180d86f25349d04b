#!/usr/bin/python3
"""The pure-Python parts of `./scripts/bench.sh --matrix peers` (scripts/bench_peers.py), without
the peers: detection when they are absent, the interleaved rounds and the per-round ratios with
fake renderers, and relMSE on synthetic images (checked against `swell compare` when the binary
is given: SWELL_BINARY=build/swell).

    /usr/bin/python3 tests/peers_bench_test.py [-v]
"""
import io
import json
import os
import sys
import tempfile
import unittest
from contextlib import redirect_stdout
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
import bench_peers  # noqa: E402


def write_exr(path, pixels, names=None):
    h, w, c = pixels.shape
    spec = oiio.ImageSpec(w, h, c, oiio.FLOAT)
    if names:
        spec.channelnames = names
        if "A" in names:
            spec.alpha_channel = names.index("A")
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec)
    assert out.write_image(pixels.astype(np.float32))
    out.close()


def fake_tools(folder):
    """A folder holding the two peer scripts (empty), so detection gets past its check that
    ../shared/tools has them whether or not ../shared is there."""
    for name in ("cycles_render.py", "mitsuba_render.py"):
        (Path(folder) / name).write_text("")
    return Path(folder)


class Detection(unittest.TestCase):
    def test_absent_peers_are_named_with_why(self):
        with tempfile.TemporaryDirectory() as tmp:
            env = {"PATH": tmp, "SWELL_MITSUBA_PYTHON": "/bin/false",
                   "DRJIT_LIBLLVM_PATH": "/bin/sh"}  # a file that exists: past the LLVM check
            found, missing = bench_peers.detect_peers(env, tools=fake_tools(tmp))
        self.assertEqual(found, {})
        self.assertIn("blender is not installed", missing["cycles"])
        self.assertIn("pip install mitsuba", missing["mitsuba"])

    def test_missing_llvm_and_tools(self):
        env = {"PATH": "/nonexistent", "DRJIT_LIBLLVM_PATH": "/nonexistent/libLLVM.so"}
        with tempfile.TemporaryDirectory() as tmp:
            found, missing = bench_peers.detect_peers(env, tools=fake_tools(tmp))
        self.assertEqual(found, {})
        self.assertIn("libllvm19", missing["mitsuba"])
        found, missing = bench_peers.detect_peers(env, tools=Path("/nonexistent"))
        self.assertIn("cycles_render.py is absent", missing["cycles"])
        self.assertIn("mitsuba_render.py is absent", missing["mitsuba"])

    def test_swell_peers_none_asks_for_none(self):
        found, missing = bench_peers.detect_peers(dict(os.environ, SWELL_PEERS="none"))
        self.assertEqual(found, {})
        self.assertEqual(set(missing), {"cycles", "mitsuba"})
        self.assertTrue(all("not asked for" in v for v in missing.values()))

    def test_renderers_without_peers_are_swell_only(self):
        for w in bench_peers.workloads():
            names = [r["name"] for r in bench_peers.renderers(w, {})]
            self.assertTrue(names and all(n.startswith("swell") for n in names), names)
        quality = bench_peers.workloads()[2]
        rows = bench_peers.renderers(quality, {"cycles": {}, "mitsuba": {}})
        self.assertEqual([r["name"] for r in rows],
                         ["cycles", "mitsuba-megakernel", "swell-independent", "swell-sobol",
                          "swell-zsobol"])
        # The reference is Cycles' (two-sided lights): swell must match it there.
        for r in rows:
            if r["kind"] == "swell":
                self.assertIn("--two-sided-lights", r["args"])
                self.assertEqual(r["lights"], "two-sided")
        self.assertEqual(rows[1]["lights"], "one-sided")
        timing = bench_peers.renderers(bench_peers.workloads()[0], {"cycles": {}, "mitsuba": {}})
        self.assertEqual([r["name"] for r in timing],
                         ["cycles", "mitsuba-megakernel", "mitsuba-wavefront", "swell"])
        self.assertNotIn("--two-sided-lights", timing[-1]["args"])

    def test_devices_and_mitsuba_modes(self):
        variants = bench_peers.swell_variants(["pocl", "intel"], "wg:--device intel --local-size 256")
        timing = bench_peers.renderers(bench_peers.workloads()[0], {"mitsuba": {}}, variants,
                                       ("megakernel",))
        self.assertEqual([(r["name"], r["args"]) for r in timing],
                         [("mitsuba-megakernel", ["--mode", "megakernel"]),
                          ("swell", ["--device", "pocl"]), ("swell@intel", ["--device", "intel"]),
                          ("swell@wg", ["--device", "intel", "--local-size", "256"])])
        self.assertEqual(bench_peers.swell_variants(), [("swell", [])])
        with self.assertRaises(ValueError):
            bench_peers.swell_variants(None, "no colon")
        quality = bench_peers.renderers(bench_peers.workloads()[2], {}, variants)
        self.assertEqual({r["args"][-1] for r in quality}, {"pocl"})
        runs = lambda sec: [{"seconds": x, "paths_per_s": 1 / x} for x in sec]
        rows = [{"workload": "sponza", "renderer": n, "runs": runs(sec)}
                for n, sec in (("mitsuba-megakernel", [3.0, 3.0]), ("swell", [2.0, 4.0]),
                               ("swell@intel", [1.0, 2.0]))]
        d = bench_peers.derive(rows)["paths_per_s_swell_over_mitsuba"]
        self.assertAlmostEqual(d["sponza"]["median"], 1.125)
        self.assertAlmostEqual(d["sponza@intel"]["median"], 2.25)
        self.assertTrue(d["sponza@intel"]["met"])
        self.assertFalse(d["sponza"]["met"])


class RelMse(unittest.TestCase):
    def test_exact_value_and_alpha_ignored(self):
        ref = np.ones((4, 6, 3))
        test = ref.copy()
        test[:, :, 0] += 0.1
        expected = (0.01 / 1.01) / 3
        self.assertAlmostEqual(bench_peers.relmse(test, ref), expected, places=12)
        self.assertEqual(bench_peers.relmse(ref, ref), 0.0)
        with tempfile.TemporaryDirectory() as tmp:
            rgba = np.concatenate([test, np.random.default_rng(1).random((4, 6, 1)) * 9], axis=2)
            write_exr(Path(tmp) / "t.exr", rgba, ["R", "G", "B", "A"])
            write_exr(Path(tmp) / "r.exr", ref, ["R", "G", "B"])
            t = bench_peers.read_rgb(Path(tmp) / "t.exr")
            r = bench_peers.read_rgb(Path(tmp) / "r.exr")
            self.assertEqual(t.shape, (4, 6, 3))
            self.assertAlmostEqual(bench_peers.relmse(t, r), expected, places=6)
        with self.assertRaises(ValueError):
            bench_peers.relmse(np.ones((4, 6, 3)), np.ones((6, 4, 3)))

    def test_agrees_with_swell_compare(self):
        binary = os.environ.get("SWELL_BINARY")
        if not binary or not Path(binary).exists():
            self.skipTest("SWELL_BINARY not given")
        import subprocess

        rng = np.random.default_rng(7)
        ref = rng.random((16, 24, 3)) * 4
        test = ref + rng.normal(0, 0.3, ref.shape)
        with tempfile.TemporaryDirectory() as tmp:
            write_exr(Path(tmp) / "t.exr", test, ["R", "G", "B"])
            write_exr(Path(tmp) / "r.exr", ref, ["R", "G", "B"])
            subprocess.run([binary, "compare", f"{tmp}/t.exr", f"{tmp}/r.exr", "--json",
                            f"{tmp}/c.json"], check=True, capture_output=True)
            swell = json.loads((Path(tmp) / "c.json").read_text())["relmse_mean"]
            ours = bench_peers.relmse(bench_peers.read_rgb(Path(tmp) / "t.exr"),
                                      bench_peers.read_rgb(Path(tmp) / "r.exr"))
        self.assertGreater(swell, 1e-3)
        self.assertAlmostEqual(ours / swell, 1.0, places=6)


class Matrix(unittest.TestCase):
    """The rounds, the rows and the ratios, with fake renderers that write synthetic images."""

    def run_fake(self, peers, seconds, noise, fail=()):
        # The workloads' scene files are read from ../shared (as the C++ tests, skip without it).
        absent = [str(w["scene"]) for w in bench_peers.workloads() if not Path(w["scene"]).exists()]
        if absent:
            self.skipTest(f"{', '.join(sorted(set(absent)))} absent (../shared)")
        with tempfile.TemporaryDirectory() as tmp:
            ref = np.full((8, 8, 3), 0.5)
            write_exr(Path(tmp) / "ref.exr", ref, ["R", "G", "B"])
            work = [dict(w, width=8, height=8, reference=(Path(tmp) / "ref.exr"
                                                          if w["reference"] else None))
                    for w in bench_peers.workloads()]
            calls = []

            def run(renderer, scene, image, seed):
                spec = json.loads(Path(scene).read_text())
                calls.append((spec["spp"], renderer["name"], seed))
                if (renderer["name"], seed) in fail:
                    raise RuntimeError("fake failure")
                # relMSE of a constant offset e on 0.5: e^2 / 0.26.
                write_exr(image, ref + noise[renderer["name"]], ["R", "G", "B"])
                return seconds[renderer["name"]][seed]

            rows = bench_peers.run_matrix(work, peers, 3, tmp, run, log=lambda m: None)
            report = {"rows": rows, "ratios": bench_peers.derive(rows), "peers_absent": {}}
            md = bench_peers.markdown(report)
            plotted = bench_peers.plot(report, Path(tmp) / "peers.png")
            plotted = plotted and (Path(tmp) / "peers.png").stat().st_size > 1000
        return calls, rows, report, md, plotted

    def test_peers_absent(self):
        names = ["swell", "swell-independent", "swell-sobol", "swell-zsobol"]
        calls, rows, report, md, plotted = self.run_fake(
            {}, {n: [1.0, 2.0, 3.0] for n in names}, {n: 0.05 for n in names})
        self.assertEqual({c[1] for c in calls}, set(names))
        # swell twice, then the three samplers, then Sponza; 3 rounds
        self.assertEqual(len(calls), 3 * 6)
        d = report["ratios"]
        self.assertEqual(d["paths_per_s_swell_over_mitsuba"], {})
        self.assertEqual(d["relmse_s_cycles_over_swell"], {})
        self.assertFalse(plotted)
        self.assertIn("| bunny | swell | one-sided |", md)

    def test_rounds_and_ratios(self):
        seconds = {"cycles": [40.0, 60.0, 30.0], "mitsuba-megakernel": [15.0, 20.0, 12.0],
                   "mitsuba-wavefront": [60.0, 80.0, 70.0], "swell": [10.0, 20.0, 6.0],
                   "swell-independent": [10.0, 10.0, 10.0], "swell-sobol": [5.0, 5.0, 5.0],
                   "swell-zsobol": [20.0, 20.0, 20.0]}
        # Offsets exact in 32-bit floats, so the images hold them exactly.
        noise = {"cycles": 0.125, "mitsuba-megakernel": 0.1875, "mitsuba-wavefront": 0.1875,
                 "swell": 0.0, "swell-independent": 0.25, "swell-sobol": 0.25,
                 "swell-zsobol": 0.0625}
        calls, rows, report, md, plotted = self.run_fake(
            {"cycles": {}, "mitsuba": {}}, seconds, noise, fail={("swell-sobol", 1)})
        # Interleaved: all of round 1 (seed 0) before any of round 2, each round in plan order.
        seeds = [c[2] for c in calls]
        self.assertEqual(seeds, sorted(seeds))
        self.assertEqual([c[1] for c in calls[:4]],
                         ["cycles", "mitsuba-megakernel", "mitsuba-wavefront", "swell"])
        # The second round runs the plan backwards: Sponza's swell first, Cornell's Cycles last.
        second = [c[1] for c in calls if c[2] == 1]
        self.assertEqual(second, [c[1] for c in calls if c[2] == 0][::-1])
        self.assertEqual([c[0] for c in calls[:9]], [64] * 8 + [256])
        d = report["ratios"]
        # swell's paths/s over Mitsuba megakernel's = Mitsuba's seconds over swell's.
        s = d["paths_per_s_swell_over_mitsuba"]["cornell"]
        self.assertEqual([round(x, 9) for x in s["per_round"]], [1.5, 1.0, 2.0])
        self.assertAlmostEqual(s["median"], 1.5)
        self.assertTrue(s["met"])
        w = d["wall_time_over_swell"]["bunny"]["mitsuba-wavefront"]
        self.assertEqual([round(x, 9) for x in w["per_round"]], [6.0, 4.0, round(70 / 6, 9)])
        self.assertAlmostEqual(w["min"], 4.0)
        # relMSE x s: Cycles 0.125^2/0.26 * 40, swell-independent 0.25^2/0.26 * 10: ratio 1.
        r = d["relmse_s_cycles_over_swell"]
        self.assertEqual([round(x, 6) for x in r["independent"]["per_round"]], [1.0, 1.5, 0.75])
        self.assertAlmostEqual(r["independent"]["median"], 1.0)
        self.assertFalse(r["independent"]["met"])
        # The failed round is a hole, not a zero; the median is of the others.
        self.assertIsNone(r["sobol"]["per_round"][1])
        self.assertEqual([round(x, 6) for x in r["sobol"]["per_round"] if x], [2.0, 1.5])
        self.assertAlmostEqual(r["zsobol"]["median"], 8.0)  # 0.625/0.078125, 0.9375/..., 0.46875/... (x 1/0.26)
        row = next(x for x in rows if x["renderer"] == "cycles" and
                   x["workload"] == "cornell-reference")
        self.assertAlmostEqual(row["relmse"]["median"], 0.125 ** 2 / 0.26, places=12)
        self.assertEqual(row["lights"], "two-sided")
        self.assertTrue(plotted)
        self.assertIn("(met)", md)
        self.assertIn("(not met)", md)

    def test_scene_file_is_absolute_and_sized(self):
        with tempfile.TemporaryDirectory() as tmp:
            src = Path(tmp) / "src"
            src.mkdir()
            (src / "scene.json").write_text(json.dumps(
                {"objs": [{"path": "box.obj"}], "camera": {"pos": [0, 1, 3], "look_at": [0, 1, 0],
                                                          "fov": 40},
                 "threads": 2, "spp": 4096}))
            w = {"scene": src / "scene.json", "width": 32, "height": 16, "spp": 8,
                 "max_bounces": 3}
            spec = json.loads(Path(bench_peers.scene_file(w, 2, Path(tmp) / "s.json")).read_text())
        self.assertEqual(spec["objs"][0]["path"], str((src / "box.obj").resolve()))
        self.assertEqual((spec["width"], spec["height"], spec["spp"], spec["max_bounces"],
                          spec["seed"]), (32, 16, 8, 3, 2))
        self.assertNotIn("threads", spec)
        self.assertEqual(spec["camera"]["up"], [0, 1, 0])

    def test_render_seconds(self):
        self.assertEqual(bench_peers.render_seconds("x\nRENDER_S 1.5\nRENDER_S 2.25\n"), 2.25)
        with self.assertRaises(RuntimeError):
            bench_peers.render_seconds("nothing")


if __name__ == "__main__":
    unittest.main()

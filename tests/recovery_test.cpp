// Nothing computed is lost: checkpoints, resume, signals, time limits, and NaN samples that never
// reach the film.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "image/image_io.h"
#include "render/checkpoint.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace swell {
namespace {

using test::CommandResult;

RenderSettings small() {
  RenderSettings s;
  s.width = s.height = 48;
  s.spp = 12;
  // Batches of 1000 samples (4 per path in flight, path regeneration): many, not aligned with
  // the 2304 pixels.
  s.paths = 250;
  return s;
}

// With every sampler (their numbers depend only on seed, pixel, sample, bounce and dimension).
TEST(Resume, StoppedAndResumedRenderIsBitIdentical) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  test::ProjectScene c = test::cornell_box();
  Bvh bvh = build_bvh(c.scene.triangles);
  Renderer renderer(test::default_device(), c.scene, bvh);
  for (Sampler sampler : {Sampler::independent, Sampler::sobol, Sampler::zsobol}) {
    RenderSettings settings = small();
    settings.sampler = sampler;
    RenderResult straight = renderer.render(settings, c.camera);
    ASSERT_TRUE(straight.complete);

    int batches = 0;
    RenderControl stop_early;
    stop_early.stop_requested = [&] { return ++batches == 7; };
    RenderResult part = renderer.render(settings, c.camera, stop_early);
    ASSERT_FALSE(part.complete);
    const uint64_t done = part.film.total_samples();
    EXPECT_EQ(done, 7u * 1000u);
    // Every pixel holds floor or ceil of done / pixels samples.
    for (uint32_t n : part.film.count) EXPECT_LE(n, done / 2304 + 1);

    RenderSettings more = settings;
    more.paths = 4096;  // the wavefront size may change on resume
    RenderControl resume;
    resume.resume_film = &part.film;
    resume.resume_samples = done;
    RenderResult finished = renderer.render(more, c.camera, resume);
    EXPECT_TRUE(finished.complete);
    EXPECT_TRUE(test::films_bit_identical(straight.film, finished.film)) << to_string(sampler);
    EXPECT_EQ(finished.stats.samples, 48u * 48u * 12u - done);
  }
}

TEST(Resume, CheckpointsArrivePeriodicallyWithConsistentFilms) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  test::ProjectScene c = test::cornell_box();
  RenderControl control;
  control.checkpoint_interval_s = 1e-9;  // after every batch
  int calls = 0;
  control.on_checkpoint = [&](const FilmPrefix& p) {
    ++calls;
    EXPECT_EQ(p.film.total_samples(), p.samples_done);
    EXPECT_TRUE(p.sums.empty());  // one device sums its film on the device
  };
  Bvh bvh = build_bvh(c.scene.triangles);
  Renderer renderer(test::default_device(), c.scene, bvh);
  renderer.render(small(), c.camera, control);
  EXPECT_EQ(calls, 27);  // 27648 samples in batches of 1000: 28 batches, none after the last
}

TEST(CheckpointFile, RoundTripIsExactAndAtomic) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  auto dir = std::filesystem::temp_directory_path() / "swell_ck_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  test::ProjectScene c = test::cornell_box();
  Checkpoint ck;
  ck.identity = render_identity(small(), c.camera, c.scene);
  ck.film = Film(5, 3);
  for (size_t i = 0; i < ck.film.sum.size(); ++i) ck.film.sum[i] = 0.1f * i + 1e-7f;
  for (size_t i = 0; i < ck.film.count.size(); ++i) ck.film.count[i] = static_cast<uint32_t>(i);
  ck.samples_done = ck.film.total_samples();
  write_checkpoint(dir / "a.ck", ck);
  write_checkpoint(dir / "a.ck", ck);  // overwriting is fine
  Checkpoint back = read_checkpoint(dir / "a.ck");
  EXPECT_EQ(back.identity, ck.identity);
  EXPECT_EQ(back.samples_done, ck.samples_done);
  EXPECT_TRUE(test::films_bit_identical(back.film, ck.film));
  // Only the checkpoint remains: the temporary file was renamed over it.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);

  // Damaged files are errors that name the file.
  std::filesystem::resize_file(dir / "a.ck", std::filesystem::file_size(dir / "a.ck") - 4);
  try {
    read_checkpoint(dir / "a.ck");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a.ck: truncated"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "b.ck") << "not a checkpoint at all";
  EXPECT_THROW(read_checkpoint(dir / "b.ck"), Error);
  EXPECT_THROW(read_checkpoint(dir / "missing.ck"), Error);

  // A checkpoint of other settings refuses to resume, naming the setting.
  RenderSettings other = small();
  other.max_bounces = 3;
  try {
    check_resumable(ck, render_identity(other, c.camera, c.scene), dir / "a.ck");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_bounces"), std::string::npos) << e.what();
  }
  // A checkpoint from a build whose samples were other numbers (before
  // SWELL_SAMPLE_NUMBERS_VERSION, or of another version) refuses too: its samples and the rest
  // would not make the film of an uninterrupted render.
  Checkpoint older = ck;
  older.identity.erase("sample_numbers_version");
  try {
    check_resumable(older, render_identity(small(), c.camera, c.scene), dir / "a.ck");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sample_numbers_version = absent"), std::string::npos)
        << e.what();
  }
  RenderSettings more_spp = small();
  more_spp.spp = 1000;
  more_spp.paths = 77;
  EXPECT_NO_THROW(check_resumable(ck, render_identity(more_spp, c.camera, c.scene), dir / "a.ck"));
  std::filesystem::remove_all(dir);
}

// NaN or infinite samples never reach the film: an emitter so bright (3e38, near FLT_MAX) that
// light sampling overflows to infinity gives samples accumulate must drop and count.
TEST(NonFinite, InfiniteSamplesAreDroppedAndCounted) {
  Scene box = test::closed_box(glm::vec3(0.5f), glm::vec3(0.0f));
  box.materials.push_back(SceneMaterial{"sun", glm::vec3(0.5f), glm::vec3(3e38f)});
  box.triangles[2].material = 1;  // one triangle of the ceiling emits
  RenderSettings s;
  s.width = s.height = 16;
  s.spp = 16;
  Camera cam;
  cam.position = glm::vec3(0, -0.5f, 0.5f);
  cam.look_at = glm::vec3(0, -1, -0.5f);
  RenderResult r = test::render(test::default_device(), box, s, cam);
  EXPECT_GT(r.stats.nonfinite_samples, 0u);
  for (float v : r.film.mean_rgb()) ASSERT_TRUE(std::isfinite(v));
  EXPECT_EQ(r.film.total_samples(), 16u * 16u * 16u);  // dropped samples still count as taken
}

// --- The command line: signals, time limit, checkpoint and resume. ---

std::string tmp(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / "swell_recovery";
  std::filesystem::create_directories(d);
  return (d / name).string();
}

const std::string kRender = std::string(SWELL_BINARY) + " render " + SWELL_SOURCE_DIR +
                            "/scenes/cornell-box/cornell-box.json --width 32 --height 32 -q ";

// A signal during a render: the batch in flight finishes, every output and the checkpoint are
// written with the samples done, the count is printed, the exit code says which signal. Resuming
// then gives exactly the image of an uninterrupted render. The signal is sent once the first
// checkpoint exists (one after every batch), so the render is surely under way however slow the
// machine: sent after a fixed 2 s, a SIGINT once reached a sanitizer build still building its
// kernels, before the handlers were installed, and a background job of a non-interactive shell
// ignores SIGINT until then, so the render ran to its end.
void interrupt_and_resume(const char* signal, int expected_exit, const char* word) {
  // Files named by the signal: ctest -j runs the SIGINT and SIGTERM tests at the same time.
  const std::string tag = signal;
  std::string ck = tmp("sig.ck" + tag), png = tmp("sig" + tag + ".png"),
              exr = tmp("sig" + tag + ".exr");
  std::filesystem::remove(ck);
  CommandResult r =
      test::run_command(kRender + "--spp 20000 -o " + png + " -o " + exr + " --checkpoint " + ck +
                        " --checkpoint-interval 0.001 & pid=$!; for i in $(seq 600); do [ -f " +
                        ck + " ] && break; sleep 0.1; done; kill -" + signal + " $pid; wait $pid");
  EXPECT_EQ(r.exit_code, expected_exit) << r.output;
  EXPECT_NE(r.output.find(word), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("samples per pixel"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--resume " + ck), std::string::npos) << r.output;
  ASSERT_TRUE(std::filesystem::exists(png));
  ASSERT_TRUE(std::filesystem::exists(exr));
  Checkpoint saved = read_checkpoint(ck);
  EXPECT_GT(saved.samples_done, 0u);
  EXPECT_LT(saved.samples_done, 32u * 32u * 20000u);
  // The EXR holds exactly the checkpoint's samples.
  Image im = read_image(exr);
  std::vector<float> mean = saved.film.mean_rgb();
  for (size_t i = 0; i < mean.size(); ++i) ASSERT_EQ(im.pixels[i], mean[i]);

  // Resume to a modest count: enough to pass the interrupted point, checked bit for bit.
  const int spp = static_cast<int>(saved.samples_done / 1024) + 3;
  std::string a = tmp("resumed" + tag + ".exr"), b = tmp("straight" + tag + ".exr");
  CommandResult resumed =
      test::run_command(kRender + "--spp " + std::to_string(spp) + " --resume " + ck + " -o " + a);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  CommandResult straight = test::run_command(kRender + "--spp " + std::to_string(spp) + " -o " + b);
  ASSERT_EQ(straight.exit_code, 0) << straight.output;
  EXPECT_EQ(read_image(a).pixels, read_image(b).pixels);
}

TEST(Signals, SigintWritesOutputsAndResumesExactly) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  interrupt_and_resume("INT", 130, "interrupted (SIGINT)");
}

TEST(Signals, SigtermWritesOutputsAndResumesExactly) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  interrupt_and_resume("TERM", 143, "terminated (SIGTERM)");
}

// A second SIGINT ends the process at once (core/stop_signal.h), perhaps while the outputs are
// being written: each is written to a temporary file and renamed into place, so every output path
// then holds a complete image or nothing, never a truncated one; so does the checkpoint. The
// second signal comes either soon after the first (before the batch in flight ends) or as soon as
// the first of 15 outputs exists, while the others are being written.
TEST(Signals, SecondSigintLeavesEveryOutputWholeOrAbsent) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::string render = std::string(SWELL_BINARY) + " render " + SWELL_SOURCE_DIR +
                             "/scenes/cornell-box/cornell-box.json --width 256 --height 256 -q ";
  for (const bool during_writes : {false, true}) {
    const std::string when = during_writes ? "during the writes" : "before the writes";
    std::vector<std::string> outputs;
    std::string args;
    for (const char* ext : {"png", "exr", "jpg", "hdr", "tif"}) {
      for (int k = 0; k < 3; ++k) {
        outputs.push_back(tmp("double" + std::to_string(k) + "." + ext));
        std::filesystem::remove(outputs.back());
        args += " -o " + outputs.back();
      }
    }
    const std::string ck = tmp("double.ck");
    std::filesystem::remove(ck);
    const std::string wait_second =
        during_writes
            ? "for i in $(seq 3000); do [ -f " + outputs.front() + " ] && break; sleep 0.01; done; "
            : "sleep 0.05; ";
    CommandResult r =
        test::run_command(render + "--spp 20000" + args + " --checkpoint " + ck +
                          " --checkpoint-interval 0.001 & pid=$!; for i in $(seq 600); do [ -f " +
                          ck + " ] && break; sleep 0.1; done; kill -INT $pid; " + wait_second +
                          "kill -INT $pid; " + "wait $pid");
    EXPECT_EQ(r.exit_code, 130) << when << "\n" << r.output;
    int whole = 0;
    for (const std::string& o : outputs) {
      if (!std::filesystem::exists(o)) continue;
      try {
        Image im = read_image(o);
        EXPECT_EQ(im.width, 256) << o;
        EXPECT_EQ(im.height, 256) << o;
        ++whole;
      } catch (const Error& e) {
        ADD_FAILURE() << when << ": " << o << " is not a whole image: " << e.what();
      }
    }
    if (during_writes) EXPECT_GE(whole, 1) << "the first output was seen";
    EXPECT_NO_THROW(read_checkpoint(ck)) << when;
    std::printf("second SIGINT %s: %d of %zu outputs whole, the others absent\n", when.c_str(),
                whole, outputs.size());
    // The temporary files of writes the second signal cut short (hidden, beside their outputs).
    for (const auto& e :
         std::filesystem::directory_iterator(std::filesystem::path(ck).parent_path())) {
      if (e.path().filename().string().rfind(".double", 0) == 0) std::filesystem::remove(e.path());
    }
  }
}

TEST(TimeLimit, StopsCleanlyWithOutputsWritten) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  std::string exr = tmp("limit.exr");
  std::filesystem::remove(exr);
  auto start = std::chrono::steady_clock::now();
  CommandResult r = test::run_command(kRender + "--spp 1000000 --time-limit 1 -o " + exr);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("stopped at the time limit"), std::string::npos) << r.output;
  EXPECT_LT(seconds, 30.0);  // far less than the hours 10^6 spp would take
  Image im = read_image(exr);
  float max = 0.0f;
  for (float v : im.pixels) max = std::max(max, v);
  EXPECT_GT(max, 0.0f);
}

}  // namespace
}  // namespace swell

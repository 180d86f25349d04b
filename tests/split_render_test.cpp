// A render split across devices (render/split_render.h, render/render_loop.cpp). ctest runs this
// with POCL_DEVICES="pthread basic", so PoCL's single-threaded `basic` device works beside its
// `pthread` one. Both compute every sample to the same bits (Devices.BasicAndPthread... in
// device_test), so whichever device renders which chunk, the chunk films are the same, and so is
// their sum in chunk order.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "image/image_io.h"
#include "render/checkpoint.h"
#include "render/chunks.h"
#include "render/split_render.h"
#include "support/test_support.h"

namespace swell {
namespace {

using test::CommandResult;

RenderSettings small() {
  RenderSettings s;
  s.width = s.height = 40;
  s.spp = 12;
  return s;
}

// The renderers of the named devices over one scene; skips the test when a device is missing.
struct Devices {
  test::ProjectScene cornell = test::cornell_box();
  Bvh bvh = build_bvh(cornell.scene.triangles);
  std::vector<std::unique_ptr<DeviceContext>> contexts;
  std::vector<std::unique_ptr<Renderer>> renderers;

  bool open(const std::vector<std::string>& names) {
    for (const std::string& n : names) {
      contexts.push_back(test::device_named(n));
      if (!contexts.back()) return false;
      renderers.push_back(std::make_unique<Renderer>(*contexts.back(), cornell.scene, bvh));
    }
    return true;
  }
  // The renderers in this order (indices into the names given to open).
  std::vector<Renderer*> pick(const std::vector<size_t>& order) const {
    std::vector<Renderer*> out;
    for (size_t i : order) out.push_back(renderers[i].get());
    return out;
  }
};

#define SWELL_OPEN_DEVICES(devices, ...)                                                       \
  SWELL_REQUIRE_DEFAULT_SCENE();                                                               \
  Devices devices;                                                                             \
  if (!devices.open({__VA_ARGS__})) {                                                          \
    GTEST_SKIP() << "needs PoCL's basic and pthread devices (POCL_DEVICES=\"pthread basic\")"; \
  }

struct Split {
  Film film;
  SplitResult result;
  bool complete = false;
  uint64_t samples_done = 0;
};

// `settings` on `renderers` in chunks of `chunk_spp` samples per pixel from sample `first`.
Split split(const std::vector<Renderer*>& renderers, const Camera& camera,
            const RenderSettings& settings, int chunk_spp, const SplitControl& control = {}) {
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  ChunkPlan plan{0, pixels * settings.spp, pixels * chunk_spp};
  ChunkQueue queue(plan);
  FilmAssembler assembler(plan, Film(settings.width, settings.height, settings.aovs.any()));
  Split out;
  out.result = render_split(renderers, settings, camera, queue, assembler, control);
  out.film = assembler.film();
  out.complete = assembler.complete();
  out.samples_done = assembler.samples_done();
  return out;
}

// Every pixel's sums within float rounding of the reference's, and the same sample counts.
void expect_within_rounding(const Film& a, const Film& b) {
  ASSERT_EQ(a.count, b.count);
  for (size_t i = 0; i < a.sum.size(); ++i) {
    ASSERT_NEAR(a.sum[i], b.sum[i], 1e-5 * std::max(1.0f, std::fabs(b.sum[i]))) << "at " << i;
  }
}

TEST(Session, ChunkFilmsAddUpToOneRender) {
  SWELL_OPEN_DEVICES(d, "pthread");
  RenderSettings s = small();
  // Batches of 1000 samples (4 per path in flight): several per chunk, not aligned with the 1600
  // pixels.
  s.paths = 250;
  RenderResult whole = d.renderers[0]->render(s, d.cornell.camera);
  Renderer::Session session = d.renderers[0]->begin(s, d.cornell.camera);
  EXPECT_EQ(session.paths(), 250u);
  Film sum(s.width, s.height);
  const uint64_t total = 40u * 40u * 12u, chunk = 2345;
  for (uint64_t first = 0; first < total; first += chunk) {
    std::optional<Film> f = session.render_range(first, std::min(chunk, total - first));
    ASSERT_TRUE(f);
    EXPECT_EQ(f->total_samples(), std::min(chunk, total - first));
    for (size_t i = 0; i < sum.sum.size(); ++i) sum.sum[i] += f->sum[i];
    for (size_t p = 0; p < sum.count.size(); ++p) sum.count[p] += f->count[p];
  }
  expect_within_rounding(sum, whole.film);
  EXPECT_EQ(session.stats().samples, total);
  EXPECT_EQ(session.stats().total_rays, whole.stats.total_rays);
  EXPECT_EQ(session.stats().kernels.size(), whole.stats.kernels.size());

  // A stop before the range is done drops the partial film.
  int polls = 0;
  EXPECT_FALSE(session.render_range(0, 5000, [&] { return ++polls == 2; }));
  EXPECT_EQ(polls, 2);
}

// Bit-identical whatever device renders which chunk: pthread alone, pthread + basic and basic +
// pthread (another split each time) give the same film; and within float rounding of the
// one-device render, which sums in another order.
TEST(SplitRender, SameFilmForEverySplitAndOneDeviceWithinRounding) {
  SWELL_OPEN_DEVICES(d, "pthread", "basic");
  const RenderSettings s = small();
  const Camera& cam = d.cornell.camera;
  Split alone = split(d.pick({0}), cam, s, 1);
  Split both = split(d.pick({0, 1}), cam, s, 1);
  Split reversed = split(d.pick({1, 0}), cam, s, 1);
  Split again = split(d.pick({0, 1}), cam, s, 1);
  for (const Split* r : {&alone, &both, &reversed, &again}) {
    EXPECT_TRUE(r->complete);
    EXPECT_EQ(r->samples_done, 40u * 40u * 12u);
    EXPECT_EQ(r->result.chunks, 12u);
    EXPECT_TRUE(r->result.warnings.empty());
  }
  EXPECT_TRUE(test::films_bit_identical(both.film, alone.film));
  EXPECT_TRUE(test::films_bit_identical(reversed.film, alone.film));
  EXPECT_TRUE(test::films_bit_identical(again.film, both.film));
  RenderResult one = d.renderers[0]->render(s, cam);
  expect_within_rounding(both.film, one.film);

  // Each device's share: its chunks and samples add up, its kernel rows are its own.
  ASSERT_EQ(both.result.devices.size(), 2u);
  uint64_t chunks = 0, samples = 0;
  for (const DeviceShare& share : both.result.devices) {
    chunks += share.chunks;
    samples += share.stats.samples;
    EXPECT_EQ(share.stats.samples, share.chunks * 1600u);
    EXPECT_TRUE(share.error.empty());
    EXPECT_FALSE(share.stats.kernels.empty());
  }
  EXPECT_EQ(chunks, 12u);
  EXPECT_EQ(samples, 40u * 40u * 12u);
  EXPECT_NE(both.result.devices[0].device.find("pthread"), std::string::npos);
  EXPECT_NE(both.result.devices[1].device.find("basic"), std::string::npos);
  RenderStats total = sum_device_stats(both.result.devices);
  EXPECT_EQ(total.samples, samples);
  EXPECT_EQ(total.total_rays, one.stats.total_rays);
}

// A render split across two devices carries the AOVs (--aov): the same AOV sums for every split
// (chunk films summed in chunk order), within float rounding of one device's.
TEST(SplitRender, CarriesTheAovs) {
  SWELL_OPEN_DEVICES(d, "pthread", "basic");
  RenderSettings s = small();
  s.aovs = AovSet{7};
  const Camera& cam = d.cornell.camera;
  Split alone = split(d.pick({0}), cam, s, 1);
  Split both = split(d.pick({0, 1}), cam, s, 1);
  Split reversed = split(d.pick({1, 0}), cam, s, 1);
  ASSERT_TRUE(both.film.has_aovs());
  EXPECT_EQ(both.film.aov, alone.film.aov);
  EXPECT_EQ(reversed.film.aov, alone.film.aov);
  EXPECT_TRUE(test::films_bit_identical(both.film, alone.film));
  RenderResult one = d.renderers[0]->render(s, cam);
  ASSERT_EQ(one.film.aov.size(), both.film.aov.size());
  for (size_t i = 0; i < one.film.aov.size(); ++i) {
    ASSERT_NEAR(both.film.aov[i], one.film.aov[i],
                1e-5 * std::max(1.0f, std::fabs(one.film.aov[i])))
        << "at " << i;
  }
}

// The injected failure on its first chunk (after its first batch): that chunk goes to the other
// device, the render completes with a warning naming the device, and the film is the same.
TEST(SplitRender, FailingDeviceGivesItsChunkToTheOthers) {
  SWELL_OPEN_DEVICES(d, "pthread", "basic");
  RenderSettings s = small();
  s.paths = 200;  // batches of 800 samples, two per chunk: the failure comes mid-chunk
  const Camera& cam = d.cornell.camera;
  Split reference = split(d.pick({0}), cam, s, 1);
  for (size_t failing : {0, 1}) {
    SplitControl control;
    const DeviceInfo& info = d.renderers[failing]->device().info;
    control.inject_failure = InjectedFailure{info.index, 0};
    Split failed = split(d.pick({0, 1}), cam, s, 1, control);
    EXPECT_TRUE(failed.complete);
    EXPECT_TRUE(test::films_bit_identical(failed.film, reference.film));
    const DeviceShare& share = failed.result.devices[failing];
    EXPECT_EQ(share.chunks, 0u);
    EXPECT_NE(share.error.find("CL_OUT_OF_RESOURCES"), std::string::npos) << share.error;
    EXPECT_EQ(failed.result.devices[1 - failing].chunks, 12u);
    ASSERT_EQ(failed.result.warnings.size(), 1u);
    EXPECT_NE(failed.result.warnings[0].find(info.name), std::string::npos);
    EXPECT_NE(failed.result.warnings[0].find("went back to the other devices"), std::string::npos);
  }
}

// One device that fails after 2 chunks: the two chunks are summed, and the render is an error
// naming the device.
TEST(SplitRender, EveryDeviceFailingIsAnError) {
  SWELL_OPEN_DEVICES(d, "pthread");
  const RenderSettings s = small();
  const uint64_t pixels = 1600;
  ChunkPlan plan{0, pixels * 12, pixels};
  ChunkQueue queue(plan);
  FilmAssembler assembler(plan, Film(40, 40));
  SplitControl control;
  control.inject_failure = InjectedFailure{d.renderers[0]->device().info.index, 2};
  try {
    render_split(d.pick({0}), s, d.cornell.camera, queue, assembler, control);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("every device failed"), std::string::npos) << m;
    EXPECT_NE(m.find(d.renderers[0]->device().info.name), std::string::npos) << m;
  }
  EXPECT_EQ(assembler.samples_done(), 2 * pixels);
  EXPECT_EQ(queue.next()->index, 2u);  // the chunk in flight is back in the queue
}

// A stop leaves the samples summed in order: whole chunks from the start, none half-added.
TEST(SplitRender, StopLeavesAPrefixOfWholeChunks) {
  SWELL_OPEN_DEVICES(d, "pthread", "basic");
  RenderSettings s = small();
  s.spp = 64;
  std::atomic<int> polls = 0;
  SplitControl control;
  control.stop_requested = [&] { return ++polls > 10; };
  Split stopped = split(d.pick({0, 1}), d.cornell.camera, s, 1, control);
  EXPECT_FALSE(stopped.complete);
  EXPECT_EQ(stopped.samples_done % 1600, 0u);
  EXPECT_LT(stopped.samples_done, 1600u * 64u);
  EXPECT_EQ(stopped.film.total_samples(), stopped.samples_done);
  for (uint32_t n : stopped.film.count) EXPECT_EQ(n, stopped.samples_done / 1600);
}

TEST(SplitRender, TestHookReadsIndexAndChunks) {
  ::setenv("SWELL_TEST_FAIL_DEVICE", "3:17", 1);
  std::optional<InjectedFailure> f = injected_failure_from_environment();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->device_index, 3);
  EXPECT_EQ(f->after_chunks, 17u);
  for (const char* bad : {"3", "a:1", "1:", ":2", "1:-2", "1:2:3"}) {
    ::setenv("SWELL_TEST_FAIL_DEVICE", bad, 1);
    EXPECT_THROW(injected_failure_from_environment(), Error) << bad;
  }
  ::unsetenv("SWELL_TEST_FAIL_DEVICE");
  EXPECT_FALSE(injected_failure_from_environment());
}

// --- Checkpoints with the double sums, and the first format (without them or a checksum). ---

std::string tmp(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / "swell_split";
  std::filesystem::create_directories(d);
  return (d / name).string();
}

TEST(SplitCheckpoint, DoubleSumsRoundTripAndTheOldLayoutIsRefused) {
  Film film(3, 2);
  std::vector<double> sums(film.sum.size());
  for (size_t i = 0; i < sums.size(); ++i) {
    sums[i] = 0.1 * i + 1e-12;
    film.sum[i] = static_cast<float>(sums[i]);
  }
  for (size_t p = 0; p < film.count.size(); ++p) film.count[p] = 4;
  nlohmann::json identity = {{"width", 3}};
  write_checkpoint(tmp("sums.ck"), identity, 24, film, sums);
  Checkpoint back = read_checkpoint(tmp("sums.ck"));
  EXPECT_EQ(back.sums, sums);  // bit for bit: 1e-12 does not survive float
  EXPECT_TRUE(test::films_bit_identical(back.film, film));

  // Damaged double sums (the last before the 8 bytes of the checksum) are an error naming the
  // file; so are double sums that do not round to the film, written with a valid checksum.
  {
    std::fstream f(tmp("sums.ck"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-16, std::ios::end);
    const double wrong = 1e30;
    f.write(reinterpret_cast<const char*>(&wrong), sizeof wrong);
  }
  try {
    read_checkpoint(tmp("sums.ck"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sums.ck: checksum mismatch"), std::string::npos)
        << e.what();
  }
  std::vector<double> off = sums;
  off[5] = 1e30;
  write_checkpoint(tmp("off.ck"), identity, 24, film, off);
  try {
    read_checkpoint(tmp("off.ck"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("off.ck: invalid checkpoint: pixel (1, 0) holds a double "
                                         "green sum of 1e+30 that does not round to its float sum"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::resize_file(tmp("sums.ck"), std::filesystem::file_size(tmp("sums.ck")) - 4);
  try {
    read_checkpoint(tmp("sums.ck"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sums.ck: truncated"), std::string::npos) << e.what();
  }

  // The first format, byte by byte: magic, header length, header, film, no checksum.
  {
    const std::string header = nlohmann::json{
        {"identity", identity},
        {"samples_done", 24},
        {"width", 3},
        {"height", 2}}.dump();
    std::ofstream out(tmp("old.ck"), std::ios::binary);
    const uint32_t n = static_cast<uint32_t>(header.size());
    out.write("SWELLCK1", 8);
    out.write(reinterpret_cast<const char*>(&n), sizeof n);
    out << header;
    out.write(reinterpret_cast<const char*>(film.sum.data()), film.sum.size() * sizeof(float));
    out.write(reinterpret_cast<const char*>(film.count.data()),
              film.count.size() * sizeof(uint32_t));
  }
  // Its identity misses most of the scene, and nothing tells a damaged one: render again.
  try {
    read_checkpoint(tmp("old.ck"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("old.ck: a checkpoint written by an older swell"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("render again"), std::string::npos) << e.what();
  }
}

// --- The command line. ---

const std::string kRender = std::string(SWELL_BINARY) + " render " + SWELL_SOURCE_DIR +
                            "/scenes/cornell-box/cornell-box.json --width 32 --height 32 -q ";

bool has_both_devices() {
  return test::device_named("basic") != nullptr && test::device_named("pthread") != nullptr;
}

#define SWELL_REQUIRE_BOTH_DEVICES()                                                           \
  SWELL_REQUIRE_DEFAULT_SCENE();                                                               \
  if (!has_both_devices()) {                                                                   \
    GTEST_SKIP() << "needs PoCL's basic and pthread devices (POCL_DEVICES=\"pthread basic\")"; \
  }

std::vector<float> pixels_of(const std::string& exr) {
  return read_image(exr).pixels;
}

// Every pixel within float rounding (relative 1e-5) of the reference's.
void expect_images_within_rounding(const std::string& a, const std::string& b) {
  std::vector<float> x = pixels_of(a), y = pixels_of(b);
  ASSERT_EQ(x.size(), y.size());
  for (size_t i = 0; i < x.size(); ++i) {
    ASSERT_NEAR(x[i], y[i], 1e-5 * std::max(1.0f, std::fabs(y[i]))) << a << " at " << i;
  }
}

TEST(SplitCli, TwoDevicesWriteTheirRowsAndMatchOneDevice) {
  SWELL_REQUIRE_BOTH_DEVICES();
  const std::string json = tmp("two.json"), two = tmp("two.exr"), again = tmp("again.exr"),
                    one = tmp("one.exr");
  CommandResult r =
      test::run_command(kRender + "--spp 16 --chunk-spp 2 --device pthread,basic -o " + two +
                        " --stats-json " + json);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("% of the samples"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("all 2 devices:"), std::string::npos) << r.output;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(j["chunk_spp"], 2);
  EXPECT_EQ(j["samples"], 32 * 32 * 16);
  ASSERT_EQ(j["devices"].size(), 2u);
  double share = 0.0;
  uint64_t chunks = 0;
  for (const nlohmann::json& d : j["devices"]) {
    share += d["share"].get<double>();
    chunks += d["chunks"].get<uint64_t>();
    EXPECT_TRUE(d["stats"]["kernels"].contains("intersect")) << d.dump();
  }
  EXPECT_NEAR(share, 1.0, 1e-12);
  EXPECT_EQ(chunks, 8u);
  EXPECT_NE(j["devices"][0]["device"].get<std::string>().find("pthread"), std::string::npos);

  // `all` is basic and pthread here, in that order (POCL_DEVICES lists pthread, then basic, but
  // PoCL numbers basic first).
  ASSERT_EQ(
      test::run_command(kRender + "--spp 16 --chunk-spp 2 --device all -o " + again).exit_code, 0);
  EXPECT_EQ(pixels_of(again), pixels_of(two));  // bit for bit, whichever device did which chunk
  ASSERT_EQ(test::run_command(kRender + "--spp 16 --device pthread -o " + one).exit_code, 0);
  expect_images_within_rounding(two, one);
}

TEST(SplitCli, AFailingDeviceLeavesAWarningAndTheSameImage) {
  SWELL_REQUIRE_BOTH_DEVICES();
  const int basic = test::device_named("basic")->info.index;
  const std::string failed = tmp("failed.exr"), straight = tmp("straight.exr"),
                    json = tmp("failed.json");
  CommandResult r =
      test::run_command("SWELL_TEST_FAIL_DEVICE=" + std::to_string(basic) + ":0 " + kRender +
                        "--spp 12 --chunk-spp 1 --paths 512 " + "--device pthread,basic -o " +
                        failed + " --stats-json " + json);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: device " + std::to_string(basic) + " (basic"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("CL_OUT_OF_RESOURCES"), std::string::npos) << r.output;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(json));
  EXPECT_TRUE(j["devices"][1].contains("error")) << j["devices"].dump();
  EXPECT_EQ(j["devices"][0]["chunks"], 12);
  ASSERT_EQ(
      test::run_command(kRender + "--spp 12 --chunk-spp 1 --device pthread,basic -o " + straight)
          .exit_code,
      0);
  EXPECT_EQ(pixels_of(failed), pixels_of(straight));
}

// A checkpoint of one device list resumes on another: pthread + basic to pthread alone, pthread
// alone to pthread + basic (within float rounding of a straight render), and pthread + basic to
// pthread + basic (bit for bit, from the checkpoint's double sums). The checkpoints come from
// --time-limit, which stops wherever the devices are: every case resumes past that point.
TEST(SplitCli, CheckpointsResumeOnAnotherDeviceList) {
  SWELL_REQUIRE_BOTH_DEVICES();
  struct Case {
    std::string from, to;
    bool bit_identical;
  };
  const Case cases[] = {{"pthread,basic", "pthread", false},
                        {"pthread", "pthread,basic", false},
                        {"pthread,basic", "basic,pthread", true}};
  int n = 0;
  for (const Case& c : cases) {
    const std::string tag = std::to_string(n++), ck = tmp("resume" + tag + ".ck");
    std::filesystem::remove(ck);
    CommandResult stop = test::run_command(kRender + "--spp 100000 --chunk-spp 8 --device " +
                                           c.from + " --time-limit 1 --checkpoint " + ck + " -o " +
                                           tmp("stopped" + tag + ".exr"));
    ASSERT_EQ(stop.exit_code, 0) << stop.output;
    EXPECT_NE(stop.output.find("stopped at the time limit"), std::string::npos) << stop.output;
    Checkpoint saved = read_checkpoint(ck);
    ASSERT_GT(saved.samples_done, 0u);
    EXPECT_EQ(saved.sums.empty(), c.from.find(',') == std::string::npos);
    const std::string spp = std::to_string(saved.samples_done / 1024 + 5);
    const std::string resumed = tmp("resumed" + tag + ".exr"),
                      straight = tmp("whole" + tag + ".exr");
    CommandResult r = test::run_command(kRender + "--spp " + spp + " --chunk-spp 8 --device " +
                                        c.to + " --resume " + ck + " -o " + resumed);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_EQ(test::run_command(kRender + "--spp " + spp + " --chunk-spp 8 --device " + c.to +
                                " -o " + straight)
                  .exit_code,
              0);
    if (c.bit_identical) {
      EXPECT_EQ(pixels_of(resumed), pixels_of(straight)) << c.from << " -> " << c.to;
    } else {
      expect_images_within_rounding(resumed, straight);
    }
  }
}

TEST(SplitCli, SnapshotsNeedOneDevice) {
  SWELL_REQUIRE_BOTH_DEVICES();
  CommandResult r = test::run_command(kRender + "--spp 100000 --device pthread,basic " +
                                      "--snapshot-spp 1 --snapshot " + tmp("s-{spp}.exr") + " -o " +
                                      tmp("s.exr"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--snapshot-spp: snapshots are written by one device only"),
            std::string::npos)
      << r.output;
}

// SIGINT during a split render: every device stops after its batch, the outputs and the
// checkpoint hold the samples summed in order, and the exit code says so. The signal is sent once
// the first checkpoint exists (a checkpoint after every chunk), so the render is surely under way
// however slow the machine.
TEST(SplitCli, SigintWritesTheSamplesSummedInOrder) {
  SWELL_REQUIRE_BOTH_DEVICES();
  const std::string ck = tmp("sigint.ck"), exr = tmp("sigint.exr");
  std::filesystem::remove(ck);
  CommandResult r = test::run_command(
      kRender + "--spp 100000 --chunk-spp 4 --device pthread,basic --checkpoint-interval 0.001 " +
      "--checkpoint " + ck + " -o " + exr + " & pid=$!; for i in $(seq 600); do [ -f " + ck +
      " ] && break; sleep 0.1; done; kill -INT $pid; wait $pid");
  EXPECT_EQ(r.exit_code, 130) << r.output;
  EXPECT_NE(r.output.find("interrupted (SIGINT)"), std::string::npos) << r.output;
  Checkpoint saved = read_checkpoint(ck);
  EXPECT_GT(saved.samples_done, 0u);
  EXPECT_EQ(saved.samples_done % (4 * 1024), 0u);  // whole chunks
  std::vector<float> mean = saved.film.mean_rgb(), image = pixels_of(exr);
  ASSERT_EQ(mean.size(), image.size());
  for (size_t i = 0; i < mean.size(); ++i) ASSERT_EQ(image[i], mean[i]);
}

}  // namespace
}  // namespace swell

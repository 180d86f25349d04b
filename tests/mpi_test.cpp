// mpirun -np N swell render: N ranks render one image. The image equals a one-process render
// within float rounding and is bit-identical for any number of ranks; checkpoints move between
// rank counts and to a run without MPI; a dead rank fails the job, and its checkpoint resumes;
// SIGINT to mpirun stops every rank and rank 0 writes what is done. Checkpoints keep the double
// sums, so a resumed job is bit-identical to one run straight through.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "image/image_io.h"
#include "mpi/film_message.h"
#include "render/checkpoint.h"
#include "support/test_support.h"

namespace swell {
namespace {

using test::CommandResult;

// --- The chunk film message (no MPI needed) ---

Film numbered_film(int w, int h) {
  Film f(w, h);
  for (size_t i = 0; i < f.sum.size(); ++i) f.sum[i] = 0.25f * static_cast<float>(i + 1);
  for (size_t p = 0; p < f.count.size(); ++p) f.count[p] = static_cast<uint32_t>(p % 7 + 1);
  return f;
}

TEST(ChunkFilmMessage, CarriesOnlyTheTouchedPixelsAndRebuildsTheFilm) {
  const int w = 5, h = 4;  // 20 pixels
  const Film full = numbered_film(w, h);
  // A chunk of 7 samples from index 57: pixels 17, 18, 19, 0, 1, 2, 3 (wrapping round the end).
  SampleChunk chunk{3, 57, 7};
  mpi::PixelRun run = mpi::pixels_touched(chunk, 20);
  EXPECT_EQ(run.first, 17u);
  EXPECT_EQ(run.count, 7u);
  std::vector<unsigned char> bytes = mpi::pack_chunk_film(chunk, full);
  EXPECT_EQ(bytes.size(), mpi::chunk_film_bytes(chunk, 20));
  EXPECT_EQ(bytes.size(), 64u + 7u * 20u);
  mpi::ChunkFilm back = mpi::unpack_chunk_film(bytes, w, h);
  EXPECT_EQ(back.chunk.index, 3u);
  EXPECT_EQ(back.chunk.first, 57u);
  EXPECT_EQ(back.chunk.count, 7u);
  for (size_t p = 0; p < 20; ++p) {
    const bool touched = p >= 17 || p <= 3;
    EXPECT_EQ(back.film.count[p], touched ? full.count[p] : 0u) << p;
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(back.film.sum[4 * p + c], touched ? full.sum[4 * p + c] : 0.0f) << p;
    }
  }
  // A chunk of at least one pass over the image carries all of it.
  SampleChunk pass{0, 40, 25};
  EXPECT_EQ(mpi::pixels_touched(pass, 20).count, 20u);
  EXPECT_TRUE(test::films_bit_identical(
      mpi::unpack_chunk_film(mpi::pack_chunk_film(pass, full), w, h).film, full));
}

// A film with AOVs (--aov) carries its AOV sums for the same pixels, and a message with them is
// not taken for one without, or the other way round.
TEST(ChunkFilmMessage, CarriesTheAovSums) {
  const int w = 5, h = 4;
  Film full(w, h, true);
  const Film plain = numbered_film(w, h);
  full.sum = plain.sum;
  full.count = plain.count;
  for (size_t i = 0; i < full.aov.size(); ++i) full.aov[i] = 0.5f * static_cast<float>(i + 3);
  SampleChunk chunk{3, 57, 7};  // pixels 17, 18, 19, 0, 1, 2, 3
  std::vector<unsigned char> bytes = mpi::pack_chunk_film(chunk, full);
  EXPECT_EQ(bytes.size(), mpi::chunk_film_bytes(chunk, 20, true));
  EXPECT_EQ(bytes.size(), 64u + 7u * (20u + 32u));
  mpi::ChunkFilm back = mpi::unpack_chunk_film(bytes, w, h, true);
  ASSERT_TRUE(back.film.has_aovs());
  for (size_t p = 0; p < 20; ++p) {
    const bool touched = p >= 17 || p <= 3;
    for (size_t c = 0; c < kAovFloatsPerPixel; ++c) {
      const size_t i = kAovFloatsPerPixel * p + c;
      EXPECT_EQ(back.film.aov[i], touched ? full.aov[i] : 0.0f) << p;
    }
  }
  EXPECT_THROW(mpi::unpack_chunk_film(bytes, w, h, false), Error);
  EXPECT_THROW(mpi::unpack_chunk_film(mpi::pack_chunk_film(chunk, plain), w, h, true), Error);
}

TEST(ChunkFilmMessage, RejectsAMessageOfAnotherImageOrTruncated) {
  const Film full = numbered_film(5, 4);
  std::vector<unsigned char> bytes = mpi::pack_chunk_film(SampleChunk{0, 0, 20}, full);
  EXPECT_THROW(mpi::unpack_chunk_film(bytes, 4, 5), Error);
  bytes.pop_back();
  EXPECT_THROW(mpi::unpack_chunk_film(bytes, 5, 4), Error);
  EXPECT_THROW(mpi::unpack_chunk_film({1, 2, 3}, 5, 4), Error);
}

// --- mpirun ---

bool have_mpirun() {
#ifndef SWELL_HAVE_MPI
  return false;
#else
  return test::run_command("command -v mpirun").exit_code == 0;
#endif
}

#define SWELL_REQUIRE_MPIRUN()   \
  SWELL_REQUIRE_DEFAULT_SCENE(); \
  if (!have_mpirun()) GTEST_SKIP() << "swell built without MPI, or no mpirun on PATH"

std::string path(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / "swell_mpi";
  std::filesystem::create_directories(d);
  return (d / name).string();
}
// The path, with whatever an earlier run left there removed.
std::string fresh(const std::string& name) {
  std::filesystem::remove(path(name));
  return path(name);
}

// 48x48 = 2304 pixels; chunks of one pass each.
const std::string kArgs = std::string(" render ") + SWELL_SOURCE_DIR +
                          "/scenes/cornell-box/cornell-box.json --width 48 --height 48 -q ";
constexpr uint64_t kPixels = 48 * 48;

// Open MPI refuses root without the two variables, and more ranks than cores without
// --oversubscribe (the test machine may have 2 cores).
std::string mpirun(int ranks, const std::string& env = "") {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + env +
         " mpirun --oversubscribe -np " + std::to_string(ranks) + " " + SWELL_BINARY + kArgs;
}
std::string alone() {
  return std::string(SWELL_BINARY) + kArgs;
}

// Renders with `command` + `args`, writing the final film as a checkpoint, and reads it back.
Checkpoint film_of(const std::string& command, const std::string& args, const std::string& name) {
  const std::string ck = fresh(name + ".ck");
  CommandResult r = test::run_command(command + args + " -o " + fresh(name + ".exr") +
                                      " --checkpoint " + ck + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_checkpoint(ck);
}

// Equal within float rounding: the same samples summed in another order (in float on one
// device, against chunk films summed in double). Sample counts are exact.
void expect_equal_within_rounding(const Film& a, const Film& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.count, b.count);
  double worst = 0.0;
  for (size_t i = 0; i < a.sum.size(); ++i) {
    const double x = a.sum[i], y = b.sum[i];
    const double rel = std::abs(x - y) / std::max(1e-6, std::max(std::abs(x), std::abs(y)));
    worst = std::max(worst, rel);
  }
  EXPECT_LT(worst, 1e-5);
}

nlohmann::json stats_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(MpiRender, TwoAndThreeRanksEqualOneProcessAndAreBitIdentical) {
  SWELL_REQUIRE_MPIRUN();
  const std::string args = "--spp 12 --chunk-spp 1";
  Checkpoint one = film_of(alone(), args, "one");
  Checkpoint two = film_of(mpirun(2), args, "two");
  Checkpoint again = film_of(mpirun(2), args, "two-again");
  // Rank 0 idle: ranks 1 and 2 render every chunk, so the films certainly travel.
  const std::string json = fresh("three.json");
  Checkpoint three =
      film_of(mpirun(3, "SWELL_TEST_MPI_ROOT_IDLE=1"), args + " --stats-json " + json, "three");
  EXPECT_EQ(two.samples_done, 12 * kPixels);
  EXPECT_TRUE(test::films_bit_identical(two.film, again.film));
  EXPECT_TRUE(test::films_bit_identical(two.film, three.film));
  expect_equal_within_rounding(one.film, two.film);
  EXPECT_FALSE(test::films_bit_identical(one.film, two.film))
      << "expected float rounding to differ somewhere (is the double sum in use?)";

  nlohmann::json mpi = stats_json(json).at("mpi");
  ASSERT_EQ(mpi.at("ranks").size(), 3u);
  uint64_t chunks = 0, samples = 0;
  for (const auto& row : mpi.at("ranks")) {
    chunks += row.at("chunks").get<uint64_t>();
    samples += row.at("samples").get<uint64_t>();
  }
  EXPECT_EQ(chunks, 12u);
  EXPECT_EQ(samples, 12 * kPixels);
  EXPECT_EQ(mpi.at("ranks")[0].at("chunks"), 0u);
  EXPECT_EQ(mpi.at("reduce").at("films_received").at("count"), 12u);
  EXPECT_EQ(mpi.at("reduce").at("films_received").at("bytes"), 12u * (64 + kPixels * 20));
}

// The film messages carry the AOV sums (--aov): two ranks give the same AOVs bit for bit run
// after run, within float rounding of one process's, and their checkpoint holds them.
TEST(MpiRender, TwoRanksCarryTheAovs) {
  SWELL_REQUIRE_MPIRUN();
  const std::string args = "--spp 6 --chunk-spp 1 --aov all";
  Checkpoint one = film_of(alone(), args, "aov-one");
  Checkpoint two = film_of(mpirun(2), args, "aov-two");
  Checkpoint again = film_of(mpirun(2), args, "aov-two-again");
  ASSERT_TRUE(two.film.has_aovs());
  EXPECT_EQ(two.film.aov, again.film.aov);
  EXPECT_EQ(two.sums.size(), (4 + kAovFloatsPerPixel) * kPixels);
  ASSERT_EQ(one.film.aov.size(), two.film.aov.size());
  double worst = 0.0;
  for (size_t i = 0; i < one.film.aov.size(); ++i) {
    const double x = one.film.aov[i], y = two.film.aov[i];
    worst = std::max(worst, std::abs(x - y) / std::max(1e-6, std::max(std::abs(x), std::abs(y))));
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(MpiRender, CheckpointsResumeAcrossRankCountsAndWithoutMpi) {
  SWELL_REQUIRE_MPIRUN();
  Checkpoint straight = film_of(mpirun(2), "--spp 9 --chunk-spp 2", "straight");
  // 4 spp with 3 ranks, resumed to 9 with 2 ranks (twice) and without MPI. 4 spp ends on a
  // chunk of the straight render, so the chunks after it are the same chunks.
  Checkpoint part = film_of(mpirun(3), "--spp 4 --chunk-spp 2", "part");
  ASSERT_EQ(part.samples_done, 4 * kPixels);
  const std::string from = " --resume " + path("part.ck");
  Checkpoint by_two = film_of(mpirun(2), "--spp 9 --chunk-spp 2" + from, "by-two");
  Checkpoint by_two_again = film_of(mpirun(2), "--spp 9 --chunk-spp 2" + from, "by-two-again");
  Checkpoint by_one = film_of(alone(), "--spp 9" + from, "by-one");
  EXPECT_EQ(by_two.samples_done, 9 * kPixels);
  EXPECT_EQ(by_one.samples_done, 9 * kPixels);
  EXPECT_TRUE(test::films_bit_identical(by_two.film, by_two_again.film));
  // The checkpoint keeps the double sums, so the resumed job sums exactly as the straight one.
  EXPECT_FALSE(part.sums.empty());
  EXPECT_TRUE(test::films_bit_identical(straight.film, by_two.film));
  expect_equal_within_rounding(straight.film, by_one.film);
  // A checkpoint made without MPI (stopped between passes: 4.5 spp) resumes under mpirun.
  CommandResult r = test::run_command(alone() + "--spp 9 --time-limit 1e-9 --paths 1250 -o " +
                                      fresh("solo.exr") + " --checkpoint " + fresh("solo.ck"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(read_checkpoint(path("solo.ck")).samples_done, 5000u);
  Checkpoint from_solo =
      film_of(mpirun(3), "--spp 9 --chunk-spp 2 --resume " + path("solo.ck"), "from-solo");
  EXPECT_EQ(from_solo.samples_done, 9 * kPixels);
  expect_equal_within_rounding(straight.film, from_solo.film);
}

// Rank 1 renders every chunk (rank 0 idle) and dies after sending two films: mpirun ends the job
// naming the rank, and rank 0's checkpoint (written on the SIGTERM mpirun sends it) holds both
// chunks; resuming it completes the image.
TEST(MpiFailure, AKilledRankFailsTheJobAndItsCheckpointResumes) {
  SWELL_REQUIRE_MPIRUN();
  const std::string ck = fresh("killed.ck");
  CommandResult r = test::run_command(
      mpirun(2, "SWELL_TEST_MPI_ROOT_IDLE=1 SWELL_TEST_MPI_KILL=1:2") +
      "--spp 6 --chunk-spp 1 -o " + fresh("killed.exr") + " --checkpoint " + ck + " 2>&1");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("process rank 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("signal 9"), std::string::npos) << r.output;
  Checkpoint saved = read_checkpoint(ck);
  EXPECT_EQ(saved.samples_done, 2 * kPixels);
  Checkpoint resumed = film_of(mpirun(2), "--spp 6 --chunk-spp 1 --resume " + ck, "after-kill");
  Checkpoint straight = film_of(mpirun(2), "--spp 6 --chunk-spp 1", "straight-6");
  EXPECT_EQ(resumed.samples_done, 6 * kPixels);
  EXPECT_TRUE(test::films_bit_identical(straight.film, resumed.film));
}

// Rank 1's one device fails in its second chunk (rank 0 renders nothing at first, so rank 1
// certainly takes chunks): that chunk goes back, rank 1 leaves with its reason, the job goes on
// and rank 0 renders what is left. The image is the one of a run without failures.
TEST(MpiFailure, ARankWhoseDevicesAllFailLeavesAndTheJobFinishes) {
  SWELL_REQUIRE_MPIRUN();
  const std::string ck = fresh("failed-device.ck");
  const std::string args = "--spp 6 --chunk-spp 1 -o " + fresh("failed-device.exr");
  CommandResult r = test::run_command(
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 SWELL_TEST_MPI_ROOT_IDLE=1 mpirun "
      "--oversubscribe -np 1 " +
      alone() + args + " --checkpoint " + ck + " : -np 1 env SWELL_TEST_FAIL_DEVICE=0:1 " +
      alone() + args + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rank 1 ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stopped rendering after 1 chunks"), std::string::npos) << r.output;
  Checkpoint done = read_checkpoint(ck);
  EXPECT_EQ(done.samples_done, 6 * kPixels);
  Checkpoint straight = film_of(mpirun(2), "--spp 6 --chunk-spp 1", "straight-no-failure");
  EXPECT_TRUE(test::films_bit_identical(straight.film, done.film));
}

// A job stopped early (signal or time limit): its checkpoint holds whole passes of chunks
// (--chunk-spp 1), fewer than the `spp` asked, and the image written is that checkpoint's film.
void expect_stopped_after_whole_chunks(const Checkpoint& saved, uint64_t spp,
                                       const std::string& exr) {
  EXPECT_LT(saved.samples_done, spp * kPixels);
  EXPECT_EQ(saved.samples_done % kPixels, 0u);
  Image im = read_image(exr);
  std::vector<float> mean = saved.film.mean_rgb();
  for (size_t i = 0; i < mean.size(); ++i) ASSERT_EQ(im.pixels[i], mean[i]);
}

// Resuming checkpoint `ck` to `spp` with `resume_ranks` gives the film of a straight render with
// `straight_ranks`, bit for bit.
void expect_resumes_to_straight_render(const std::string& ck, uint64_t spp, int resume_ranks,
                                       int straight_ranks, const std::string& name) {
  const std::string args = "--spp " + std::to_string(spp) + " --chunk-spp 1";
  Checkpoint resumed = film_of(mpirun(resume_ranks), args + " --resume " + ck, "after-" + name);
  Checkpoint straight = film_of(mpirun(straight_ranks), args, "straight-" + name);
  EXPECT_TRUE(test::films_bit_identical(straight.film, resumed.film));
}

// SIGINT to mpirun (which sends every rank SIGTERM): every rank stops after its batch, rank 0
// writes the outputs and the checkpoint of every chunk reduced, and says so.
TEST(MpiSignals, SigintToMpirunStopsEveryRankAndRank0WritesWhatIsDone) {
  SWELL_REQUIRE_MPIRUN();
  const std::string ck = fresh("sigint.ck"), exr = fresh("sigint.exr"), json = fresh("sigint.json");
  // The signal goes once rendering has begun (the first periodic checkpoint is there).
  CommandResult r = test::run_command(
      mpirun(2) + "--spp 20000 --chunk-spp 1 -o " + exr + " --checkpoint " + ck +
      " --checkpoint-interval 0.2 --stats-json " + json + " 2>&1 & pid=$!; until [ -f " + ck +
      " ]; do sleep 0.1; done; kill -INT $pid; wait $pid");
  EXPECT_NE(r.exit_code, 0) << r.output;  // mpirun reports a job ended by a signal as failed
  EXPECT_NE(r.output.find("stopping (SIGTERM)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("terminated (SIGTERM)"), std::string::npos) << r.output;
  Checkpoint saved = read_checkpoint(ck);
  EXPECT_GT(saved.samples_done, 0u);
  expect_stopped_after_whole_chunks(saved, 20000, exr);
  // Both ranks stopped and reported to rank 0.
  EXPECT_EQ(stats_json(json).at("mpi").at("ranks").size(), 2u);
  EXPECT_TRUE(stats_json(json).at("mpi").at("ranks")[1].contains("chunks"));
  expect_resumes_to_straight_render(ck, saved.samples_done / kPixels + 2, 3, 2, "sigint");
}

// --time-limit under mpirun: the job stops after the chunk that crosses it, on every rank, and
// rank 0 writes the chunks summed so far, a checkpoint that a resume completes to the image of a
// straight render.
TEST(MpiSignals, TimeLimitStopsEveryRankAndTheCheckpointResumes) {
  SWELL_REQUIRE_MPIRUN();
  const std::string ck = fresh("limit.ck"), exr = fresh("limit.exr"), json = fresh("limit.json");
  CommandResult r =
      test::run_command(mpirun(2) + "--spp 20000 --chunk-spp 1 --time-limit 1 -o " + exr +
                        " --checkpoint " + ck + " --stats-json " + json + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Checkpoint saved = read_checkpoint(ck);
  EXPECT_GT(saved.samples_done, 0u);
  expect_stopped_after_whole_chunks(saved, 20000, exr);
  EXPECT_EQ(stats_json(json).at("mpi").at("ranks").size(), 2u);
  expect_resumes_to_straight_render(ck, saved.samples_done / kPixels + 1, 2, 3, "limit");
}

// What is wrong with the request is said once, not once per rank.
TEST(MpiErrors, BadInputIsReportedOnceAndEveryRankExits) {
  SWELL_REQUIRE_MPIRUN();
  CommandResult r = test::run_command(mpirun(3) + "--spp 4 --chunk-spp 0 2>&1");
  EXPECT_NE(r.exit_code, 0);
  const std::string message = "--chunk-spp 0: must be positive";
  const size_t at = r.output.find(message);
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(message, at + 1), std::string::npos) << r.output;
  r = test::run_command(mpirun(2) + "--spp 4 --snapshot-spp 1 --snapshot " + path("s-{spp}.exr") +
                        " 2>&1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--snapshot-spp is not available under mpirun"), std::string::npos)
      << r.output;
  // One rank alone cannot start (mpirun's MPMD form gives rank 1 another --device): it says so
  // with its rank, and rank 0 names it.
  const std::string good = std::string(SWELL_BINARY) + kArgs + "--spp 2 -o " + path("mpmd.exr");
  r = test::run_command(
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun "
      "--oversubscribe -np 1 " +
      good + " : -np 1 " + good + " --device no-such-device 2>&1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("rank 1 ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no-such-device"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rank 1 could not start the render"), std::string::npos) << r.output;
}

// A bad option is found before MPI_Init, by every rank alike (the command line's parse, or its
// check of a value): rank 0 alone prints it, the others exit quietly (after rank 0 has said it).
TEST(MpiErrors, ABadOptionIsPrintedOnce) {
  SWELL_REQUIRE_MPIRUN();
  const std::pair<std::string, std::string> cases[] = {{"--spp not-a-number", "not-a-number"},
                                                       {"--lights nope", "'nope'"}};
  for (const auto& [args, fragment] : cases) {
    CommandResult r = test::run_command(mpirun(2) + args + " 2>&1");
    EXPECT_NE(r.exit_code, 0) << r.output;
    const size_t at = r.output.find(fragment);
    ASSERT_NE(at, std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find(fragment, at + 1), std::string::npos) << args << "\n" << r.output;
  }
}

}  // namespace
}  // namespace swell

// Nothing computed is lost: checkpoints, resume, signals, time limits, and NaN samples that never
// reach the film.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>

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
  // The first 110 samples: 7 in every pixel, one more in the first 5.
  for (size_t i = 0; i < ck.film.count.size(); ++i) ck.film.count[i] = i < 5 ? 8 : 7;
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

// --- Checkpoints that could lie: damaged, edited, declaring more than they hold, or made of
// another scene. ---

// A checkpoint of 4x3 pixels and 30 samples (3 in the first 6 pixels, 2 in the others) of a
// box, without the default scene.
Checkpoint small_checkpoint() {
  Checkpoint ck;
  ck.identity = render_identity(small(), Camera{}, test::closed_box(glm::vec3(0.5f), glm::vec3(1)));
  ck.film = Film(4, 3);
  for (size_t p = 0; p < ck.film.pixels(); ++p) {
    ck.film.count[p] = p < 6 ? 3 : 2;
    for (int c = 0; c < 3; ++c) ck.film.sum[4 * p + c] = 0.25f * (p + 1) + 0.125f * c;
    ck.film.sum[4 * p + 3] = 5.0f * ck.film.count[p];
  }
  ck.samples_done = 30;
  return ck;
}

// The message of the swell::Error that reading `bytes` throws, or "" when they read.
std::string read_error(const std::string& bytes, const std::string& name = "edited.ck") {
  try {
    parse_checkpoint(bytes, name);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string bytes_of(const Checkpoint& ck) {
  return checkpoint_bytes(ck.identity, ck.samples_done, ck.film, ck.sums);
}

// Where the film's sums start in `bytes`: after the magic, the header's length and the header.
size_t film_offset(const std::string& bytes) {
  uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 8, sizeof n);
  return 12 + n;
}

#define EXPECT_CONTAINS(text, fragment) \
  EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

TEST(CheckpointFile, EditedSumsFailTheChecksum) {
  const std::string valid = bytes_of(small_checkpoint());
  ASSERT_EQ(read_error(valid), "");
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity(), -1e30f}) {
    std::string edited = valid;
    std::memcpy(edited.data() + film_offset(edited) + 4 * sizeof(float), &bad, sizeof bad);
    EXPECT_CONTAINS(read_error(edited),
                    "edited.ck: checksum mismatch (the file is damaged or was edited)");
  }
}

// What the checksum cannot catch, a bad value written with a valid checksum, the value checks do.
TEST(CheckpointFile, ValuesNoRenderWritesAreRefusedDespiteAValidChecksum) {
  auto dir = std::filesystem::temp_directory_path() / "swell_ck_values";
  std::filesystem::create_directories(dir);
  auto refused = [&dir](const Checkpoint& ck) {
    write_checkpoint(dir / "bad.ck", ck);
    try {
      read_checkpoint(dir / "bad.ck");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string prefix = (dir / "bad.ck").string() + ": invalid checkpoint: ";
  const struct {
    float value;
    int channel;
    const char* text;
  } sums[] = {{std::nanf(""), 0, "pixel (1, 0) holds a red sum of nan"},
              {std::numeric_limits<float>::infinity(), 1, "pixel (1, 0) holds a green sum of inf"},
              {-1e30f, 2, "pixel (1, 0) holds a blue sum of -1e+30"},
              {-1.0f, 3, "pixel (1, 0) holds a ray count sum of -1"}};
  for (const auto& c : sums) {
    Checkpoint ck = small_checkpoint();
    ck.film.sum[4 + c.channel] = c.value;
    EXPECT_CONTAINS(refused(ck), prefix + c.text);
  }
  {
    Checkpoint ck = small_checkpoint();  // the counts still sum to 30
    ck.film.count[0] = 5;
    ck.film.count[1] = 1;
    EXPECT_CONTAINS(refused(ck), prefix +
                                     "pixel (0, 0) holds 5 samples, where the first 30 "
                                     "samples of the render give every pixel 2 or 3");
  }
  {
    Checkpoint ck = small_checkpoint();
    ck.samples_done = 31;
    EXPECT_CONTAINS(refused(ck), prefix + "the pixels hold 30 samples, the header says 31");
  }
  {
    Checkpoint ck = small_checkpoint();  // 6 samples: a pixel without samples holds nothing
    for (size_t p = 0; p < 12; ++p) ck.film.count[p] = p < 6 ? 1 : 0;
    std::fill(ck.film.sum.begin() + 4 * 6, ck.film.sum.end(), 0.0f);
    ck.samples_done = 6;
    EXPECT_EQ(refused(ck), "");
    ck.film.sum[4 * 7] = 0.5f;
    EXPECT_CONTAINS(refused(ck), prefix + "pixel (3, 1) holds a red sum of 0.5 over 0 samples");
  }
  {
    Checkpoint ck = small_checkpoint();
    ck.sums.assign(ck.film.sum.begin(), ck.film.sum.end());
    EXPECT_EQ(refused(ck), "");
    ck.sums[9] = std::nan("");
    EXPECT_CONTAINS(refused(ck), prefix + "pixel (2, 0) holds a double green sum of nan");
  }
  std::filesystem::remove_all(dir);
}

// Every single flipped bit is refused; one in the film or the checksum by the checksum.
TEST(CheckpointFile, EveryFlippedBitIsRefused) {
  const std::string valid = bytes_of(small_checkpoint());
  const size_t film = film_offset(valid);
  for (size_t i = 0; i < valid.size(); ++i) {
    std::string flipped = valid;
    flipped[i] = static_cast<char>(flipped[i] ^ (1 << (i % 8)));
    const std::string error = read_error(flipped);
    ASSERT_NE(error, "") << "byte " << i;
    if (i >= film) {
      EXPECT_CONTAINS(error, "checksum mismatch") << "byte " << i;
    }
  }
}

TEST(CheckpointFile, TrailingBytesAndEveryTruncationAreRefused) {
  const std::string valid = bytes_of(small_checkpoint());
  EXPECT_CONTAINS(read_error(valid + "x"), "edited.ck: trailing bytes after the checkpoint");
  EXPECT_CONTAINS(read_error(valid + std::string(8, '\0')), "8 more");
  for (size_t n = 0; n < valid.size(); ++n) {
    const std::string error = read_error(valid.substr(0, n));
    ASSERT_NE(error, "") << n << " bytes";
    if (n > film_offset(valid)) {
      EXPECT_CONTAINS(error, "edited.ck: truncated checkpoint");
    }
  }
  EXPECT_CONTAINS(read_error(""), "edited.ck: not a swell checkpoint");
}

// A header is checked against the size of the file before the film is allocated: this one
// declares 65536x16384 pixels, 21 GiB of film, in a file of a hundred bytes.
TEST(CheckpointFile, HugeDeclaredFilmFailsBeforeAllocating) {
  auto file = [](uint64_t width, uint64_t height) {
    const std::string header = nlohmann::json{
        {"identity", nlohmann::json::object()},
        {"samples_done", 0},
        {"width", width},
        {"height", height}}.dump();
    const uint32_t n = static_cast<uint32_t>(header.size());
    std::string bytes = "SWELLCK3";
    bytes.append(reinterpret_cast<const char*>(&n), sizeof n);
    return bytes + header + std::string(8, '\0');
  };
  const std::string huge = read_error(file(65536, 16384));
  EXPECT_CONTAINS(huge, "edited.ck: truncated checkpoint (its header declares a 65536x16384 film");
  EXPECT_CONTAINS(huge, "bytes; the file has " + std::to_string(file(65536, 16384).size()) + ")");
  EXPECT_CONTAINS(read_error(file(1 << 20, 1 << 20)), "a film has 1 to 2^31 pixels");
  EXPECT_CONTAINS(read_error(file(0, 4)), "a film has 1 to 2^31 pixels");
}

TEST(CheckpointFile, OtherFormatsAreRefused) {
  std::string older = bytes_of(small_checkpoint());
  older[7] = '1';
  EXPECT_CONTAINS(read_error(older), "edited.ck: a checkpoint written by an older swell");
  EXPECT_CONTAINS(read_error(older), "render again");
  std::string second = older;
  second[7] = '2';
  EXPECT_CONTAINS(read_error(second),
                  "edited.ck: a checkpoint written by an older swell (format "
                  "SWELLCK2, before the AOVs");
  std::string newer = older;
  newer[7] = '4';
  EXPECT_CONTAINS(read_error(newer), "edited.ck: a checkpoint of another format (SWELLCK4");
  EXPECT_CONTAINS(read_error("SWELLCK"), "not a swell checkpoint");
  EXPECT_CONTAINS(read_error("PNG and more bytes than a magic"), "not a swell checkpoint");
}

// Everything that changes the image is in the identity, and a resume under a scene that differs
// is refused naming what differs.
TEST(CheckpointIdentity, SceneChangesAreRefusedNamingWhatDiffers) {
  Scene base = test::closed_box(glm::vec3(0.5f), glm::vec3(0.0f));
  base.materials[0].name = "wall";
  base.materials[0].glossy = glm::vec3(0.3f);
  base.materials[0].roughness = 0.4f;
  base.materials[0].diffuse_texture.image = 0;
  base.materials.push_back(SceneMaterial{"lamp", glm::vec3(0.5f), glm::vec3(4.0f)});
  base.triangles[2].material = 1;
  for (Triangle& t : base.triangles) {
    t.has_uvs = true;
    t.uv[1] = glm::vec2(1, 0);
  }
  base.textures.push_back(TextureImage{"wood.png", 2, 1, {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f}});
  base.triangles[4].has_colors = true;
  for (glm::vec4& c : base.triangles[4].color) c = glm::vec4(0.2f, 0.4f, 0.6f, 1.0f);
  base.environment.kind = Environment::Kind::map;
  base.environment.image = TextureImage{"sky.exr", 1, 1, {1.0f, 1.0f, 1.0f}};
  Camera camera;
  Checkpoint ck;
  ck.identity = render_identity(small(), camera, base);
  EXPECT_NO_THROW(check_resumable(ck, render_identity(small(), camera, base), "box.ck"));

  const struct {
    const char* what;
    std::function<void(Scene&, Camera&)> change;
  } cases[] = {
      {"materials.wall.roughness = 0.4",
       [](Scene& s, Camera&) { s.materials[0].roughness = 0.5f; }},
      {"materials.wall.ior = 1.5", [](Scene& s, Camera&) { s.materials[0].ior = 1.33f; }},
      {"materials.wall.glass_roughness = 0",
       [](Scene& s, Camera&) { s.materials[0].glass_roughness = 0.1f; }},
      // The same colour in another lobe.
      {"materials.wall.glossy = [0.3",
       [](Scene& s, Camera&) {
         s.materials[0].mirror = s.materials[0].glossy;
         s.materials[0].glossy = glm::vec3(0.0f);
       }},
      {"materials.lamp.emission = [4.0,4.0,4.0]",
       [](Scene& s, Camera&) { s.materials[1].emission = glm::vec3(5.0f); }},
      {"materials.wall.diffuse = [0.5", [](Scene& s, Camera&) { s.materials[0].diffuse.y = 0.6f; }},
      {"materials.wall.diffuse_texture.image = 0",
       [](Scene& s, Camera&) { s.materials[0].diffuse_texture.image = -1; }},
      {"materials.wall.diffuse_texture.wrap_s = 0",
       [](Scene& s, Camera&) {
         s.materials[0].diffuse_texture.sampler.wrap_s = TextureSampler::Wrap::clamp_to_edge;
       }},
      {"materials.extra = absent", [](Scene& s, Camera&) { s.find_or_add_material("extra"); }},
      {"textures[0].texels", [](Scene& s, Camera&) { s.textures[0].rgb[4] = 0.55f; }},
      {"textures[0].height = 1",
       [](Scene& s, Camera&) {
         s.textures[0].width = 1;
         s.textures[0].height = 2;
       }},
      {"geometry.positions", [](Scene& s, Camera&) { s.triangles[5].v[1].x += 1e-6f; }},
      {"geometry.normals",
       [](Scene& s, Camera&) {
         s.triangles[0].has_normals = true;
         s.triangles[0].n[0] = s.triangles[0].n[1] = s.triangles[0].n[2] = glm::vec3(0, 0, 1);
       }},
      {"geometry.uvs", [](Scene& s, Camera&) { s.triangles[3].uv[2] = glm::vec2(0.5f); }},
      {"geometry.materials", [](Scene& s, Camera&) { s.triangles[2].material = 0; }},
      {"geometry.colors", [](Scene& s, Camera&) { s.triangles[4].color[1].w = 0.5f; }},
      {"geometry.colors",
       [](Scene& s, Camera&) {
         s.triangles[7].has_colors = true;
         s.triangles[7].color[0] = glm::vec4(1.0f, 1.0f, 0.9f, 1.0f);
       }},
      {"geometry.triangles = 12", [](Scene& s, Camera&) { s.triangles.pop_back(); }},
      {"environment.strength = 1.0", [](Scene& s, Camera&) { s.environment.strength = 2.0f; }},
      {"environment.map.texels", [](Scene& s, Camera&) { s.environment.image.rgb[1] = 0.5f; }},
      {"environment.kind = \"map\"",
       [](Scene& s, Camera&) { s.environment.kind = Environment::Kind::constant; }},
      {"camera.fov = 40.0", [](Scene&, Camera& c) { c.fov_degrees = 41.0f; }},
      {"camera.pos = [0.0,0.0,1.0]", [](Scene&, Camera& c) { c.position.z = 2.0f; }},
  };
  for (const auto& c : cases) {
    Scene scene = base;
    Camera cam = camera;
    c.change(scene, cam);
    try {
      check_resumable(ck, render_identity(small(), cam, scene), "box.ck");
      ADD_FAILURE() << c.what << ": resumed";
    } catch (const Error& e) {
      EXPECT_CONTAINS(e.what(),
                      std::string("box.ck: cannot resume: the checkpoint was made with ") + c.what);
    }
  }
  // COLOR_0 of all 1 renders as none, and its identity is that of none.
  Scene white = base;
  white.triangles[0].has_colors = true;
  for (glm::vec4& c : white.triangles[0].color) c = glm::vec4(1.0f);
  EXPECT_NO_THROW(check_resumable(ck, render_identity(small(), camera, white), "box.ck"));
  // A constant environment: its radiance.
  Scene sky = base;
  sky.environment.kind = Environment::Kind::constant;
  Checkpoint constant;
  constant.identity = render_identity(small(), camera, sky);
  sky.environment.radiance.z = 2.0f;
  try {
    check_resumable(constant, render_identity(small(), camera, sky), "sky.ck");
    FAIL();
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(),
                    "environment.radiance = [1.0,1.0,1.0], this render has [1.0,1.0,2.0]");
  }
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

// --- Bad checkpoints through the command line (tests/corpus/checkpoint_*.ck, written by
// tests/corpus/make_checkpoints.py). ---

// 4 GB of address space and 20 s: a reader that trusted checkpoint_huge_film.ck's header would
// fail on allocating its 21 GiB instead of exhausting the machine.
// Under AddressSanitizer (whose shadow memory needs terabytes of address space) the timeout alone.
#if SWELL_SANITIZE_BUILD
const std::string kGuarded = "timeout 20 ";
#else
const std::string kGuarded = "ulimit -v 4000000 && timeout 20 ";
#endif
const std::string kCorpus = std::string(SWELL_SOURCE_DIR) + "/tests/corpus/";

TEST(CheckpointCorpus, BadCheckpointsFailNamingTheFileAndTheProblem) {
  const struct {
    const char* file;
    const char* fragment;
  } cases[] = {
      {"checkpoint_format1.ck", "a checkpoint written by an older swell"},
      {"checkpoint_format2.ck", "a checkpoint written by an older swell (format SWELLCK2"},
      {"checkpoint_aov_hits.ck",
       "invalid checkpoint: pixel (1, 0) holds an AOV hit count sum of 2 over 1 samples"},
      {"checkpoint_checksum_mismatch.ck", "checksum mismatch (the file is damaged or was edited)"},
      {"checkpoint_trailing_bytes.ck", "trailing bytes after the checkpoint"},
      {"checkpoint_truncated.ck", "truncated checkpoint (its header declares a 2x1 film"},
      {"checkpoint_huge_film.ck", "truncated checkpoint (its header declares a 65536x16384 film"},
      {"checkpoint_nan_sum.ck", "invalid checkpoint: pixel (1, 0) holds a red sum of nan"},
      {"checkpoint_inf_sum.ck", "invalid checkpoint: pixel (0, 0) holds a green sum of inf"},
      {"checkpoint_negative_sum.ck", "invalid checkpoint: pixel (0, 0) holds a blue sum of -1e+30"},
      {"checkpoint_counts.ck", "invalid checkpoint: pixel (0, 0) holds 3 samples"},
      {"checkpoint_header_not_json.ck", "corrupt checkpoint header (not JSON)"},
  };
  for (const auto& c : cases) {
    CommandResult r =
        test::run_command(kGuarded + SWELL_BINARY + " render " + kCorpus +
                          "no_emitters.obj --width 2 --height 1 --spp 4 -q --resume " + kCorpus +
                          c.file + " -o " + tmp("corpus.exr") + " 2>&1");
    EXPECT_EQ(r.exit_code, 1) << c.file << "\n" << r.output;
    EXPECT_CONTAINS(r.output, std::string(c.file) + ": " + c.fragment);
    EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
  }
}

// The fuzzer's seeds (tests/fuzz/seeds) are valid checkpoints of this format.
TEST(CheckpointCorpus, FuzzerSeedsRead) {
  const std::string seeds = std::string(SWELL_SOURCE_DIR) + "/tests/fuzz/seeds/";
  Checkpoint plain = read_checkpoint(seeds + "checkpoint_2x1.ck");
  EXPECT_EQ(plain.samples_done, 3u);
  EXPECT_TRUE(plain.sums.empty());
  Checkpoint doubles = read_checkpoint(seeds + "checkpoint_2x1_double_sums.ck");
  EXPECT_EQ(doubles.sums.size(), 8u);
  EXPECT_TRUE(test::films_bit_identical(plain.film, doubles.film));
  Checkpoint aovs = read_checkpoint(seeds + "checkpoint_2x1_aovs.ck");
  ASSERT_EQ(aovs.film.aov.size(), 2 * kAovFloatsPerPixel);
  EXPECT_EQ(aovs.film.aov[7], 2.0f);  // the first pixel's two hits
  EXPECT_TRUE(test::films_bit_identical(plain.film, aovs.film));
}

// A checkpoint edited after it was written does not resume: before the checksum, NaN, inf and
// -1e30 in a sum resumed with exit 0 and reached the image.
TEST(CheckpointResume, EditedCheckpointIsRefused) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::string ck = tmp("edited.ck");
  CommandResult first =
      test::run_command(kRender + "--spp 1 -o " + tmp("edited.exr") + " --checkpoint " + ck);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  std::string bytes;
  {
    std::ifstream in(ck, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity(), -1e30f}) {
    std::string edited = bytes;
    std::memcpy(edited.data() + film_offset(edited) + 100 * 4 * sizeof(float), &bad, sizeof bad);
    std::ofstream(ck, std::ios::binary) << edited;
    CommandResult r = test::run_command(kRender + "--spp 2 --resume " + ck + " -o " +
                                        tmp("edited2.exr") + " 2>&1");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_CONTAINS(r.output, ck + ": checksum mismatch");
  }
}

// A scene file whose glossy roughness, ior or lobe kind changed does not resume the checkpoint
// of the scene before (the identity hashed only diffuse, emission and the texture index); the
// same scene file does.
TEST(CheckpointResume, ChangedSceneFileIsRefusedNamingWhatDiffers) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  auto scene = [](const std::string& name, const std::string& materials) {
    const std::string path = tmp(name);
    std::ofstream(path) << R"({"objs": [{"path": ")" << SWELL_SOURCE_DIR
                        << R"(/../shared/scenes/cornell-box/CornellBox-Original.obj"}],
  "camera": {"pos": [0, 1, 3.9], "look_at": [0, 1, 0], "up": [0, 1, 0], "fov": 40},
  "materials": {)" << materials
                        << "}}\n";
    return path;
  };
  const std::string tall = R"("tallBox": {"glass": [1, 1, 1], "ior": 1.5})";
  const std::string a =
      scene("a.json", R"("shortBox": {"glossy": [0.2, 0.2, 0.2], "roughness": 0.3}, )" + tall);
  const std::string args = " --width 16 --height 16 -q -o " + tmp("scene.exr") + " 2>&1";
  const std::string ck = tmp("scene.ck");
  CommandResult first = test::run_command(std::string(SWELL_BINARY) + " render " + a +
                                          " --spp 1 --checkpoint " + ck + args);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const struct {
    std::string materials;
    const char* difference;
  } cases[] = {
      {R"("shortBox": {"glossy": [0.2, 0.2, 0.2], "roughness": 0.6}, )" + tall,
       "materials.shortBox.roughness = 0.3"},
      {R"("shortBox": {"glossy": [0.2, 0.2, 0.2], "roughness": 0.3}, )"
       R"("tallBox": {"glass": [1, 1, 1], "ior": 1.33})",
       "materials.tallBox.ior = 1.5"},
      {R"("shortBox": {"mirror": [0.2, 0.2, 0.2], "roughness": 0.3}, )" + tall,
       "materials.shortBox.glossy = [0.2"},
  };
  for (const auto& c : cases) {
    CommandResult r =
        test::run_command(std::string(SWELL_BINARY) + " render " + scene("b.json", c.materials) +
                          " --spp 2 --resume " + ck + args);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_CONTAINS(r.output, ck + ": cannot resume: the checkpoint was made with " + c.difference);
  }
  CommandResult same = test::run_command(std::string(SWELL_BINARY) + " render " + a +
                                         " --spp 2 --resume " + ck + args);
  EXPECT_EQ(same.exit_code, 0) << same.output;
}

}  // namespace
}  // namespace swell

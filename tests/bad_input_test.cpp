// Bad input gets one clear message naming the file and line, the option or the device, and a
// non-zero exit; never a crash, a hang or a silent wrong image. Runs build/swell on the corpus in
// tests/corpus/ and on bad options, as a user would.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "cl/device.h"
#include "image/image_io.h"
#include "support/test_support.h"

namespace {

using swell::test::CommandResult;

const std::string kCorpus = std::string(SWELL_SOURCE_DIR) + "/tests/corpus/";
const std::string kSwell = SWELL_BINARY;
const std::string kScene = std::string(SWELL_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.json";

std::string out_dir() {
  auto d = std::filesystem::temp_directory_path() / "swell_bad_input";
  std::filesystem::create_directories(d);
  return d.string();
}

// Runs a command with 4 GB of address space and 20 s: a regression that trusts a declared size
// fails on its allocation instead of pushing the machine into the OOM killer, and one that opens
// a FIFO fails on the timeout (exit 124) instead of hanging the suite.
// Under AddressSanitizer (whose shadow memory needs terabytes of address space) the timeout alone.
#if SWELL_SANITIZE_BUILD
const std::string kGuarded = "timeout 20 ";
#else
const std::string kGuarded = "ulimit -v 4000000 && timeout 20 ";
#endif

// A render that must fail: non-zero exit (not a crash) and every fragment in the message.
void expect_failure(const std::string& args, const std::vector<std::string>& fragments,
                    const std::string& prefix = "") {
  CommandResult r =
      swell::test::run_command(prefix + kSwell + " render " + args +
                               " --spp 1 --width 8 --height 8 -q -o " + out_dir() + "/x.exr");
  EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;  // 1: a reported error, not a signal
  for (const std::string& f : fragments) {
    EXPECT_NE(r.output.find(f), std::string::npos) << args << ": no '" << f << "' in\n" << r.output;
  }
  EXPECT_EQ(r.output.find("terminate called"), std::string::npos) << r.output;
}

// A render that must succeed with a warning containing every fragment.
CommandResult expect_warning(const std::string& args, const std::vector<std::string>& fragments,
                             const std::string& prefix = "") {
  CommandResult r =
      swell::test::run_command(prefix + kSwell + " render " + args +
                               " --spp 2 --width 8 --height 8 -o " + out_dir() + "/w.exr");
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
  EXPECT_NE(r.output.find("warning"), std::string::npos) << r.output;
  for (const std::string& f : fragments) {
    EXPECT_NE(r.output.find(f), std::string::npos) << args << ": no '" << f << "' in\n" << r.output;
  }
  return r;
}

struct Case {
  std::string file;
  std::vector<std::string> fragments;  // beside the file name
};

TEST(BadInput, SceneFilesFailNamingFileAndLine) {
  const Case cases[] = {
      {"missing-file.obj", {"file not found"}},
      {"empty.obj", {"empty"}},
      {"no_faces.obj", {"no triangles"}},
      {"truncated_vertex.obj", {":3:", "three coordinates"}},
      {"truncated_face.obj", {":4:", "at least three vertices"}},
      {"index_out_of_range.obj", {":4:", "index 7 is out of range"}},
      {"index_zero.obj", {":4:", "index 0"}},
      {"negative_index_out_of_range.obj", {":4:", "index -5 is out of range"}},
      {"index_not_a_number.obj", {":4:", "not an integer"}},
      {"forward_index.obj", {":3:", "index 3 is out of range", "only 2 are defined"}},
      // Lone "\r" line ends: four lines, as tinyobjloader reads them, not one.
      {"cr_line_ends.obj", {":4:", "index 40 is out of range"}},
      // "v\v0 1 0" was once a vertex to the line check and not to tinyobjloader, so a face passed
      // the check and the loader read past the parser's vertices (an ASan crash).
      {"vertical_tab.obj", {":3:", "binary data (byte 11"}},
      {"nan_vertex.obj", {":2:", "not finite"}},
      {"inf_vertex.obj", {":3:", "not finite"}},
      {"overflow_vertex.obj", {":3:", "not finite"}},
      // Found by the OBJ fuzzer: a coordinate of 6.7e31 made traversal enter an unused child slot
      // of a node (slab distances overflowing to infinity) and loop for ever (scene.h).
      {"huge_vertex.obj", {":3:", "'066666666666666666666666666666666'", "beyond +-1e12"}},
      {"binary.obj", {"binary data", "not a text OBJ"}},
      {"negative_kd.obj", {"material 'bad'", "non-negative"}},
      {"negative_ks.obj", {"material 'bad'", "Ks must be finite and non-negative"}},
      {"glass_ni_zero.obj", {"material 'bad'", "Ni (the index of refraction", "must be positive"}},
      {"negative_ns.obj", {"material 'bad'", "Ns must be finite and non-negative"}},
      {"normal_index_out_of_range.obj", {":5:", "normal index 2 is out of range"}},
      {"normal_index_zero.obj", {":5:", "normal index 0"}},
      // tinyobjloader reads no normal from a bare "vn": the line check must not count one.
      {"bare_vn.obj", {":6:", "normal index 2 is out of range", "only 1 are defined"}},
      {"wrong_type.json", {"\"width\"", "integer"}},
      {"unknown_key.json", {"\"widht\"", "not a known key"}},
      {"missing_obj.json", {"objs[0]", "does-not-exist.obj", "file not found"}},
      {"truncated.json", {"truncated.json:1:", "not valid JSON"}},
      {"bad_transform.json", {"objs[0].scale", "three numbers"}},
      {"huge_transform.json",
       {"no_emitters.obj", "after the scene file's transform", "beyond +-1e12"}},
      {"no_objs.json", {"\"objs\"", "missing"}},
      {"camera_degenerate.json", {"camera.look_at", "must differ"}},
      {"camera_far_away.json", {"camera.pos", "beyond +-1e12"}},
      {"camera_look_at_far_away.json", {"camera.look_at", "beyond +-1e12"}},
      {"camera_up_along_view.json", {"camera.up", "parallel to the view direction"}},
      // "lights" was the light-sampling strategy; it is now the list of lights.
      {"bad_lights.json", {"\"lights\"", "moved to \"light_sampling\""}},
      {"bad_light_sampling.json", {"\"light_sampling\"", "bsdf, nee or mis"}},
      {"light_negative_intensity.json", {"\"lights[0].intensity\"", "non-negative"}},
      {"light_unknown_type.json", {"\"lights[0].type\"", "'area'", "not a known light type"}},
      {"light_zero_direction.json", {"\"lights[0].direction\"", "must not be zero"}},
      {"light_spot_outer_above_90.json", {"\"lights[0].outer_angle\"", "(0, 90]"}},
      {"light_spot_inner_above_outer.json", {"\"lights[0].inner_angle\"", "[0, outer_angle)"}},
      {"light_missing_position.json", {"\"lights[0].position\"", "is missing"}},
      {"light_far_away.json", {"\"lights[0].position\"", "beyond +-1e12"}},
      {"light_nan_intensity.json", {"light_nan_intensity.json:3:", "lights[0].intensity"}},
      // A directional light's power is its irradiance.
      {"light_directional_intensity.json", {"\"lights[0].intensity\"", "not a known key"}},
      {"bad_aovs.json", {"\"aovs\"", "unknown AOV 'colour' (expected albedo, normal or depth)"}},
      {"bad_aovs_type.json", {"\"aovs\"", "must be a list of names or a string"}},
      {"bad_quad_light.json", {"quad_lights[0].corners", "four"}},
      {"dark_quad_light.json", {"quad_lights[0].radiance", "not all zero"}},
      {"far_quad_light.json", {"quad_lights[0].corners[1]", "beyond +-1e12"}},
      {"material_negative_ior.json", {"\"materials.glassy.ior\"", "must be positive"}},
      {"material_alpha_cutoff_negative.json", {"\"materials.leaf.alpha_cutoff\"", "at least 0"}},
      {"material_alpha_mode_unknown.json",
       {"\"materials.leaf.alpha_mode\"", "\"opaque\", \"mask\" or \"blend\""}},
      {"material_alpha_above_one.json", {"\"materials.leaf.alpha\"", "must be in [0, 1]"}},
      {"material_ior_zero.json", {"\"materials.glassy.ior\"", "must be positive"}},
      // JSON has no inf: 1e39 is a double, but beyond float's range.
      {"material_ior_overflow.json", {"\"materials.glassy.ior\"", "must be finite"}},
      {"material_roughness_above_one.json", {"\"materials.shiny.roughness\"", "[0, 1]"}},
      {"material_glass_roughness_negative.json",
       {"\"materials.frosted.glass_roughness\"", "[0, 1]"}},
      {"material_unknown_lobe.json", {"\"materials.chrome.metallic\"", "not a known key"}},
      {"material_colour_two_numbers.json", {"\"materials.chrome.diffuse\"", "three numbers"}},
      {"materials_not_object.json", {"\"materials\"", "must be an object"}},
      {"obj_material_missing.json", {"\"objs[0].material\"", "'chrome'", "does not define"}},
      // Found by the fuzzer: nlohmann throws out_of_range, not parse_error, for 1e5555..., with
      // no position; the reader says where, and which key.
      {"fuzz_number_overflow.json",
       {"fuzz_number_overflow.json:1:49:", "\"cam+era.pos[3]\"", "out of range"}},
      // JSON has no NaN or Infinity, and a number beyond double's range is not one.
      {"json_nan_literal.json",
       {"json_nan_literal.json:3:20:", "\"camera.fov\" is NaN", "JSON has no NaN"}},
      {"json_infinity_literal.json",
       {"json_infinity_literal.json:2:34:", "\"environment.radiance[1]\" is -Infinity",
        "JSON has no NaN or infinity"}},
      {"json_number_out_of_range.json",
       {"json_number_out_of_range.json:3:20:", "\"camera.fov\" is 1e400", "out of range"}},
      // Texture coordinates and textures.
      {"vt_not_finite.obj", {":4:", "texture coordinate 'nan' is not finite"}},
      {"vt_not_a_number.obj", {":4:", "texture coordinate 'half' is not a number"}},
      {"texture_index_out_of_range.obj", {":6:", "texture index 3 is out of range"}},
      {"material_texture_not_string.json",
       {"\"materials.painted.diffuse_texture\"", "must be a string"}},
      // The environment.
      {"environment_not_object.json", {"\"environment\"", "must be an object"}},
      {"environment_unknown_key.json", {"\"environment.intensity\"", "not a known key"}},
      {"environment_path_and_radiance.json", {"\"environment\"", "gives both"}},
      {"environment_negative_strength.json", {"\"environment.strength\"", "must be non-negative"}},
      {"environment_strength_not_number.json", {"\"environment.strength\"", "must be a number"}},
      {"environment_negative_radiance.json", {"\"environment.radiance\"", "must be non-negative"}},
      {"environment_missing_map.json",
       {"\"environment.path\"", "does-not-exist.exr", "file not found"}},
      {"environment_corrupt_map.json",
       {"\"environment.path\"", "environment_corrupt_map.exr", "cannot read image"}},
      {"environment_negative_texel.json",
       {"\"environment.path\"", "environment_negative_texel.exr", "texel (1, 0) channel G is -0.5",
        "must be non-negative"}},
      {"environment_sampling_unknown.json",
       {"\"environment_sampling\"", "unknown environment sampling 'cosine'",
        "importance or uniform"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> f = c.fragments;
    f.push_back(c.file);
    expect_failure(kCorpus + c.file, f);
  }
}

// glTF files (tests/corpus/make_gltf_corpus.py writes them): each error names the file and the JSON
// pointer of the object at fault, or the GLB byte; never a crash.
TEST(BadInput, GltfFilesFailNamingFileAndPointer) {
  const Case cases[] = {
      {"gltf_truncated.glb", {"binary glTF (GLB)", "truncated", "length of 600 bytes"}},
      {"gltf_wrong_magic.glb", {"wrong magic 'gLTF' at byte 0"}},
      {"gltf_chunk_length.glb", {"chunk 0 at byte 12", "past the end"}},
      {"gltf_accessor_past_buffer.gltf",
       {"/accessors/0", "run past the 36 bytes of /bufferViews/0"}},
      {"gltf_buffer_view_past_buffer.gltf", {"/bufferViews/0", "past the 44 bytes of /buffers/0"}},
      {"gltf_byte_stride.gltf", {"/accessors/0", "byteStride 4"}},
      {"gltf_index_out_of_range.gltf", {"/accessors/1", "index 7", "past the 3 vertices"}},
      {"gltf_sparse_index_out_of_range.gltf", {"/accessors/0/sparse/indices", "index 9"}},
      {"gltf_nan_position.gltf", {"/accessors/0", "POSITION element 1 is NaN"}},
      {"gltf_missing_image.gltf", {"/images/0", "does-not-exist.png", "cannot be read"}},
      {"gltf_corrupt_image.gltf", {"/images/0", "cannot read image"}},
      {"gltf_camera_yfov_zero.gltf", {"/cameras/0/perspective/yfov", "is 0", "(0, pi)"}},
      // JSON has no NaN or infinity: the parser names the line and the number.
      {"gltf_camera_yfov_nan.gltf", {"cannot read glTF", "line 86", "\"yfov\": N"}},
      {"gltf_camera_yfov_infinite.gltf", {"cannot read glTF", "number overflow", "1e999"}},
      {"gltf_orthographic_camera.gltf", {"/cameras/0 'top' is orthographic"}},
      {"gltf_alpha_cutoff_negative.gltf", {"/materials/0/alphaCutoff", "at least 0"}},
      {"gltf_alpha_mode_unknown.gltf",
       {"/materials/0/alphaMode", "\"CLIP\"", "OPAQUE, MASK or BLEND"}},
      {"gltf_alpha_cutoff_nan.gltf", {"cannot read glTF", "\"alphaCutoff\": N"}},
      {"gltf_unknown_required_extension.gltf",
       {"/extensionsRequired/0", "'EXT_unknown_thing' is required"}},
      {"gltf_draco.gltf", {"/extensionsRequired/0", "Draco mesh compression", "not supported"}},
      {"gltf_meshopt.gltf", {"/extensionsUsed/0", "meshopt compression", "not supported"}},
      {"gltf_light_negative_intensity.gltf",
       {"/extensions/KHR_lights_punctual/lights/0/intensity", "is -5"}},
      {"gltf_light_unknown_type.gltf",
       {"/extensions/KHR_lights_punctual/lights/0/type", "'area'", "point, spot or directional"}},
      {"gltf_node_cycle.gltf", {"/nodes/1/children/0", "a cycle"}},
      {"gltf_missing_buffer.gltf", {"does-not-exist.bin", "(/buffers/0)"}},
      {"gltf_short_buffer.gltf", {"gltf_short_buffer.bin", "44", "got 10", "(/buffers/0)"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> f = c.fragments;
    f.push_back(c.file);
    expect_failure(kCorpus + c.file, f);
  }
}

TEST(BadInput, GltfWarningsNameTheFileAndWhat) {
  expect_warning(kCorpus + "gltf_unknown_used_extension.gltf",
                 {"/extensionsUsed/0", "'EXT_unknown_thing' is not supported and ignored"});
  expect_warning(kCorpus + "gltf_points_mode.gltf", {"mesh /meshes/1 'dots' draws points"});
  expect_warning(kCorpus + "gltf_light_range.gltf",
                 {"/extensions/KHR_lights_punctual/lights/0", "range is ignored"});
  // The file's camera is used without a word; --camera 0 names it.
  const std::string seed = std::string(SWELL_SOURCE_DIR) + "/tests/fuzz/seeds/gltf_features.gltf";
  for (const std::string& camera : {"", " --camera 0"}) {
    CommandResult r = expect_warning(seed + camera, {"3 punctual lights"});
    EXPECT_EQ(r.output.find("has no camera"), std::string::npos) << r.output;
  }
  // --camera names a camera the file does not place.
  expect_failure(kCorpus + "gltf_unknown_used_extension.gltf --camera 2",
                 {"--camera 2", "no camera 2"});
}

TEST(BadInput, AFolderIsNotAScene) {
  expect_failure(kCorpus, {"folder"});
}

TEST(BadInput, UnreadableFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions do not stop reading";
  std::string f = out_dir() + "/unreadable.obj";
  std::filesystem::copy_file(kCorpus + "no_emitters.obj", f,
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::permissions(f, std::filesystem::perms::none);
  expect_failure(f, {"unreadable.obj", "cannot be read"});
}

TEST(BadInput, DegenerateTrianglesAreSkippedAndCounted) {
  expect_warning(kCorpus + "degenerate.obj", {"degenerate.obj", "skipped 1 degenerate"});
}

TEST(BadInput, UnknownStatementWarnsOnce) {
  CommandResult r = expect_warning(kCorpus + "unknown_statement.obj", {":4:", "'wobble'"});
  EXPECT_EQ(r.output.find(":5:"), std::string::npos) << "warned twice:\n" << r.output;
}

TEST(BadInput, MissingMaterialLibraryWarnsAndUsesTheDefault) {
  expect_warning(kCorpus + "missing_mtl.obj", {"missing_mtl.obj", "'missing.mtl' not found"});
}

// Punctual lights are light-sampled only: with --lights bsdf a scene lit by them alone is black,
// and the render says so; a scene they light gets no white sky.
TEST(BadInput, DeltaLightsWithBsdfSamplingOnlyWarn) {
  CommandResult r = expect_warning(kCorpus + "point_light_only.json --lights bsdf",
                                   {"add nothing with --lights bsdf", "the image is black"});
  EXPECT_EQ(r.output.find("white sky"), std::string::npos) << r.output;
  r = swell::test::run_command(kSwell + " render " + kCorpus +
                               "point_light_only.json --spp 2 --width 8 --height 8 -o " +
                               out_dir() + "/w.exr");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
}

TEST(BadInput, UnknownMaterialKeyWarnsOnce) {
  CommandResult r = expect_warning(kCorpus + "unknown_mtl_key.obj", {"'sparkle'", "'glow'"});
  EXPECT_EQ(r.output.find("sparkle"), r.output.rfind("sparkle")) << "warned twice:\n" << r.output;
}

// A texture that cannot be read: a warning naming the MTL file and the line of its map_Kd (or the
// scene file and key), and the render goes on with the material's colour.
TEST(BadInput, MissingTextureWarnsNamingTheMtlLine) {
  expect_warning(kCorpus + "missing_texture.obj",
                 {"missing_texture.mtl:4: map_Kd 'missing.png' of material 'painted'",
                  "file not found", "diffuse colour alone"});
}

TEST(BadInput, CorruptTextureWarnsNamingTheMtlLine) {
  CommandResult r =
      expect_warning(kCorpus + "corrupt_texture.obj",
                     {"corrupt_texture.mtl:3: map_Kd 'corrupt_texture.png'", "cannot read image"});
  // OIIO's several lines of error are one line of the warning.
  EXPECT_EQ(r.output.find("\nPNG library error"), std::string::npos) << r.output;
}

TEST(BadInput, MissingJsonTextureWarnsNamingTheKey) {
  expect_warning(kCorpus + "missing_texture.json",
                 {"missing_texture.json: \"materials.painted.diffuse_texture\"", "missing.png",
                  "file not found"});
}

// Declared sizes are checked against image_io.h's caps before a pixel is read. The corpus's
// huge_texture.tif is 150 bytes declaring 16384 x 16384 texels of 16 channels (16 GiB as float):
// a texture over the cap warns, and the render goes on with the material's colour.
TEST(BadInput, HugeDeclaredTextureWarnsAndRenders) {
  CommandResult r = expect_warning(kCorpus + "huge_texture.obj",
                                   {"huge_texture.mtl:4: map_Kd 'huge_texture.tif'",
                                    "16384x16384 texels of 16 channels, 16.0 GiB as float",
                                    "more than the 4.0 GiB swell reads", "diffuse colour alone"},
                                   kGuarded);
  EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
}

// An environment map over the cap is an error naming the file and the declared size; this one
// declares 128 channels (of 8192 x 8192 texels), over the cap on channels.
TEST(BadInput, HugeDeclaredEnvironmentMapFailsNamingTheFileAndSize) {
  expect_failure(kCorpus + "environment_huge_map.json",
                 {"environment_huge_map.json: \"environment.path\"", "environment_huge_map.tif",
                  "8192x8192 texels of 128 channels", "more than the 64 channels swell reads"},
                 kGuarded);
  expect_failure(kCorpus + "no_emitters.obj --environment " + kCorpus + "huge_texture.tif",
                 {"--environment", "huge_texture.tif", "16384x16384 texels of 16 channels"},
                 kGuarded);
}

// swell compare reads its images through the same reader: huge_image.png is 69 bytes declaring
// 30000 x 30000 RGB (10.1 GiB as float). Exit 1, an error (2 is a failed threshold).
TEST(BadInput, CompareRefusesAHugeDeclaredImage) {
  const std::string small = out_dir() + "/small.exr";
  swell::Image image;
  image.width = image.height = 2;
  image.channels = 3;
  image.pixels.assign(12, 0.5f);
  swell::write_image(small, image);
  const std::string huge = kCorpus + "huge_image.png";
  for (const std::string& args : {huge + " " + small, small + " " + huge}) {
    CommandResult r = swell::test::run_command(kGuarded + kSwell + " compare " + args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    for (const char* f : {"huge_image.png", "30000x30000 texels of 3 channels, 10.1 GiB"}) {
      EXPECT_NE(r.output.find(f), std::string::npos) << args << ": no '" << f << "' in\n"
                                                     << r.output;
    }
  }
}

// Every input is checked to be a regular file before it is opened (core/file.h
// check_input_file): a FIFO would block for ever and /dev/zero would be read until memory runs
// out. Scene files and maps fail, textures and material libraries warn; none hangs.
TEST(BadInput, NonRegularFilesAreRefusedBeforeOpening) {
  const std::filesystem::path d = std::filesystem::path(out_dir()) / "fifo";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  for (const char* name : {"fifo.obj", "fifo.json", "fifo.png", "fifo.mtl", "fifo.exr"}) {
    ASSERT_EQ(::mkfifo((d / name).c_str(), 0600), 0) << (d / name);
  }
  const std::string dir = d.string() + "/";
  expect_failure(dir + "fifo.obj", {"fifo.obj: is a named pipe (FIFO), not an OBJ file"}, kGuarded);
  expect_failure(dir + "fifo.json", {"fifo.json: is a named pipe (FIFO)"}, kGuarded);
  expect_failure("/dev/zero", {"/dev/zero: is a character device, not an OBJ file"}, kGuarded);
  expect_failure(kCorpus + "no_emitters.obj --environment " + dir + "fifo.exr",
                 {"--environment", "fifo.exr: is a named pipe (FIFO), not an image"}, kGuarded);
  expect_failure(kCorpus + "no_emitters.obj --environment /dev/zero",
                 {"--environment", "/dev/zero: is a character device, not an image"}, kGuarded);
  // A texture and a material library that are FIFOs: warnings, and the render goes on.
  const std::string triangle =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl painted\nf 1/1 2/2 3/3\n";
  std::ofstream(d / "texture.mtl") << "newmtl painted\nKd 0.8 0.8 0.8\nmap_Kd fifo.png\n";
  std::ofstream(d / "texture.obj") << "mtllib texture.mtl\n" << triangle;
  expect_warning(dir + "texture.obj",
                 {"texture.mtl:3: map_Kd 'fifo.png'", "is a named pipe (FIFO), not an image"},
                 kGuarded);
  std::ofstream(d / "library.obj") << "mtllib fifo.mtl\n" << triangle;
  expect_warning(dir + "library.obj", {"material library 'fifo.mtl' not found"}, kGuarded);
  CommandResult r = swell::test::run_command(kGuarded + kSwell + " compare " + dir + "fifo.exr " +
                                             dir + "fifo.png");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("fifo.exr: is a named pipe (FIFO), not an image"), std::string::npos)
      << r.output;
}

TEST(BadInput, UnusedMaterialEntryWarnsNamingIt) {
  expect_warning(kCorpus + "unused_material.json",
                 {"unused_material.json", "\"materials.chrome\" is unused"});
  expect_warning(kCorpus + "duplicate_material_keys.json",
                 {"duplicate_material_keys.json", "\"materials.paint\" is given twice",
                  "at line 2 and at line 3"});
}

// No emitters and no environment: a warning that the scene gets a white sky, and an image lit by
// it (not a black one, not a hang).
// 1000 unused materials (100,000 once printed 15 MB): a few warnings of the kind, then one line
// that counts the rest.
TEST(BadInput, ManyWarningsOfOneKindAreSummarised) {
  const std::string scene = out_dir() + "/many_unused_materials.json";
  {
    std::ofstream f(scene);
    f << R"({"objs": [{"path": ")" << kCorpus << R"(no_emitters.obj"}], "materials": {)";
    for (int i = 0; i < 1000; ++i) f << (i ? ", " : "") << "\"m" << i << "\": {}";
    f << "}}";
  }
  CommandResult r = expect_warning(scene, {"\"materials.m0\" is unused", "... and 995 more like"});
  size_t unused = 0, lines = 0;
  std::istringstream in(r.output);
  for (std::string l; std::getline(in, l);) {
    ++lines;
    if (l.find("is unused") != std::string::npos) ++unused;
  }
  EXPECT_EQ(unused, 6u) << r.output;  // 5 shown and the summary, which quotes the first
  EXPECT_LT(lines, 30u) << r.output;
}

TEST(BadInput, NoEmittersGetAWhiteSkyWithAWarning) {
  CommandResult r = expect_warning(kCorpus + "no_emitters.obj",
                                   {"no emitters", "no environment", "constant white sky"});
  EXPECT_NE(r.output.find("environment constant (1, 1, 1), strength 1"), std::string::npos)
      << r.output;
  swell::Image im = swell::read_image(out_dir() + "/w.exr");
  float largest = 0.0f;
  for (float v : im.pixels) largest = std::max(largest, v);
  EXPECT_GT(largest, 0.99f) << "the sky, seen directly, has radiance 1";
}

TEST(BadInput, OptionsFailNamingTheOption) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::pair<std::string, std::string> cases[] = {
      {"--spp 0", "--spp"},
      {"--spp -3", "--spp"},
      {"--width 0", "--width"},
      {"--height -2", "--height"},
      {"--paths 0", "--paths"},
      {"--samples-per-slot 0", "--samples-per-slot 0: must be in 1..64"},
      {"--samples-per-slot 65", "--samples-per-slot 65: must be in 1..64"},
      {"--max-bounces -1", "--max-bounces"},
      {"--sampling stratified",
       "--sampling: unknown sampling 'stratified' (expected uniform, cosine or bsdf)"},
      {"--lights sun", "--lights: unknown light strategy 'sun' (expected bsdf, nee or mis)"},
      {"--roulette linear", "--roulette: unknown roulette 'linear' (expected sqrt or throughput)"},
      {"--roulette-start -1", "--roulette-start -1: must be in 0..1025"},
      {"--integrator magic", "--integrator"},
      {"--fov 0", "--fov"},
      {"--fov 200", "--fov"},
      {"--camera-pos 0,0,0 --look-at 0,0,0", "view direction"},
      {"--checkpoint-interval 0 --checkpoint /tmp/c.ck", "--checkpoint-interval"},
      {"--environment -1", "--environment -1: the radiance must be finite and non-negative"},
      {"--environment 1,2", "--environment 1,2: give one number (a grey radiance) or three"},
      {"--environment 1,inf,1", "--environment 1,inf,1: the radiance must be finite"},
      {"--environment /nonexistent/sky.exr", "--environment: /nonexistent/sky.exr: file not found"},
      {"--environment " + kCorpus + "environment_negative_texel.exr",
       "texel (1, 0) channel G is -0.5"},
      {"--environment-strength -1", "--environment-strength -1: the environment strength must be"},
      {"--environment-strength nan", "--environment-strength nan"},
      {"--environment-sampling cosine",
       "--environment-sampling: unknown environment sampling 'cosine' (expected importance or "
       "uniform)"},
  };
  for (const auto& [args, fragment] : cases) {
    CommandResult r = swell::test::run_command(kSwell + " render " + kScene + " " + args +
                                               " -q -o " + out_dir() + "/o.exr");
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
  }
}

// A render refused with exit 1 and every fragment in its message: never a signal, an abort, an
// uncaught exception, or another exit code. The arguments give the whole command line after the
// scene; `prefix` runs before it (a ulimit).
void expect_refused(const std::string& args, const std::vector<std::string>& fragments,
                    const std::string& prefix = "") {
  CommandResult r = swell::test::run_command(prefix + kSwell + " render " + kScene + " " + args +
                                             " -q -o " + out_dir() + "/r.exr");
  EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
  for (const std::string& f : fragments) {
    EXPECT_NE(r.output.find(f), std::string::npos) << args << ": no '" << f << "' in\n" << r.output;
  }
  for (const char* crash : {"terminate called", "Assertion", "bad_alloc", "stoul"}) {
    EXPECT_EQ(r.output.find(crash), std::string::npos) << args << "\n" << r.output;
  }
}

// Class 1 of issue 39: --local-size beyond its row (4096, and -64, which an unsigned parse once
// wrapped into a huge size that crashed PoCL) is refused; 0 picks a size from the device. Every
// unsigned option refuses a negative number instead of wrapping it, and a --device index beyond
// 64 bits is "no device", not a failed std::stoul.
TEST(BadInput, UnsignedOptionsAreParsedWithoutWrapping) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::string small = "--spp 1 --width 8 --height 8 ";
  expect_refused(small + "--local-size 4096", {"--local-size 4096: must be in 0..1024"});
  expect_refused(small + "--local-size -64", {"--local-size -64: must be in 0..1024"});
  expect_refused(small + "--paths -1", {"--paths -1: must be in 1..67108864"});
  expect_refused(small + "--seed -1", {"--seed -1: must be in 0..4294967295"});
  expect_refused(small + "--device-memory -1", {"--device-memory -1: must be in 0.."});
  expect_refused("--spp -1 --width 8 --height 8", {"--spp -1: must be positive"});
  expect_refused("--spp 99999999999999999999 --width 8 --height 8",
                 {"--spp 99999999999999999999: out of range (must be positive)"});
  expect_refused(small + "--device 99999999999999999999",
                 {"--device 99999999999999999999: there is no device 99999999999999999999",
                  "the devices are"});
  CommandResult r = swell::test::run_command(kSwell + " render " + kScene + " " + small +
                                             "--local-size 0 -o " + out_dir() + "/auto.exr");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("work-group 64"), std::string::npos) << r.output;
}

// Class 3 of issue 39: every number of the command line gets the check the same value gets from
// a scene file (the camera's camera_problem, scene.h), and seconds are finite: NaN never means
// "no limit" or a black image.
TEST(BadInput, CommandLineNumbersGetTheSceneFilesChecks) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::string small = "--spp 1 --width 8 --height 8 ";
  const std::pair<std::string, std::string> cases[] = {
      {"--camera-pos nan,0,0", "--camera-pos nan,0,0: must be finite"},
      {"--look-at 0,nan,0", "--look-at 0,nan,0: must be finite"},
      {"--up nan,1,0", "--up nan,1,0: must be finite"},
      {"--camera-pos inf,0,0", "--camera-pos inf,0,0: must be finite"},
      {"--camera-pos 0,1,1e13", "--camera-pos 0,1,1e+13: is beyond +-1e12"},
      {"--look-at 0,1,-1e13", "--look-at 0,1,-1e+13: is beyond +-1e12"},
      {"--up 0,1e-30,0", "--up must not be parallel to the view direction"},
      {"--up 0,0,-1", "--up must not be parallel to the view direction"},
      {"--fov nan", "--fov nan: must be between 0 and 180 degrees"},
      {"--time-limit -1", "--time-limit -1: must be a finite number of seconds, 0 or more"},
      {"--time-limit nan", "--time-limit nan: must be a finite number"},
      {"--time-limit inf", "--time-limit inf: must be a finite number"},
      {"--checkpoint-interval nan", "--checkpoint-interval nan: must be a finite, positive"},
      {"--checkpoint-interval 0", "--checkpoint-interval 0: must be a finite, positive"},
      {"--checkpoint-interval -1", "--checkpoint-interval -1: must be a finite, positive"},
  };
  for (const auto& [args, fragment] : cases) expect_refused(small + args, {fragment});
  // The scene file's camera beyond 1e12 gets the same words.
  expect_failure(kCorpus + "camera_far_away.json", {"camera.pos", "is beyond +-1e12"});
}

// Class 2 of issue 39: on a CPU device the device's memory is the host's, so the budget counts
// the host's films and outputs, the largest single allocation and what `ulimit -v` leaves; an
// image that does not fit is refused before anything is allocated, with figures that add up.
TEST(BadInput, ImagesBeyondHostMemoryAreRefusedBeforeAllocating) {
  SWELL_REQUIRE_DEFAULT_SCENE();
#if SWELL_SANITIZE_BUILD
  GTEST_SKIP() << "ulimit -v cannot bound a process under AddressSanitizer, which reserves "
                  "terabytes of address space; the Release suite runs this test";
#endif
  const std::string guard3 = "ulimit -v 3000000 && timeout 120 ";
  const std::string guard6 = "ulimit -v 6000000 && timeout 120 ";
  expect_refused("--width 20000 --height 20000 --spp 1", {"a 20000x20000 image needs"}, guard3);
  // Within the device's memory, beyond what the limit leaves: once std::bad_alloc.
  expect_refused(
      "--width 12000 --height 12000 --spp 1",
      {"a 12000x12000 image needs", "of host memory", "this process may still map", "ulimit -v"},
      guard6);
  // Once an assertion in PoCL (pocl_create_migration_commands).
  expect_refused("--width 22000 --height 22000 --spp 1", {"a 22000x22000 image needs"}, guard6);
  // The film's sums alone are one allocation larger than the device allows (PoCL: 8 GiB here);
  // the message names that limit, not the total budget.
  CommandResult devices = swell::test::run_command(kSwell + " devices");
  if (devices.output.find("pthread") != std::string::npos) {
    expect_refused("--width 30000 --height 30000 --spp 1",
                   {"a 30000x30000 image needs one allocation of 13733 MiB for the film's sums",
                    "largest single allocation", "CL_DEVICE_MAX_MEM_ALLOC_SIZE"},
                   guard6);
  }
}

// Outputs are checked before rendering starts, so a long render never fails at the end.
TEST(BadInput, OutputsAreCheckedBeforeRendering) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::pair<std::string, std::string> cases[] = {
      {"-o /tmp/x.unknownext", "cannot write '.unknownext' files"},
      {"-o /tmp/noextension", "no file extension"},
      {"-o /nonexistent-folder/x.png", "'/nonexistent-folder' does not exist"},
      {"-o /tmp/x.png --stats-json /nonexistent-folder/s.json", "--stats-json"},
      {"-o /tmp/x.png --checkpoint /nonexistent-folder/c.ck", "--checkpoint"},
  };
  for (const auto& [args, fragment] : cases) {
    // 100000 spp would take minutes: failing fast proves the check comes first.
    CommandResult r =
        swell::test::run_command(kSwell + " render " + kScene + " --spp 100000 -q " + args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
  }
  if (::geteuid() != 0) {
    std::string ro = out_dir() + "/readonly";
    std::filesystem::create_directories(ro);
    std::filesystem::permissions(
        ro, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    CommandResult r =
        swell::test::run_command(kSwell + " render " + kScene + " -q -o " + ro + "/x.png");
    EXPECT_NE(r.output.find("not writable"), std::string::npos) << r.output;
  }
}

TEST(BadInput, DeviceMatchingNothingListsTheDevices) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CommandResult r = swell::test::run_command(
      kSwell + " render " + kScene + " --device quantum-computer -q -o " + out_dir() + "/d.exr");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--device quantum-computer: no OpenCL device matches"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("index"), std::string::npos) << "no device list:\n" << r.output;
}

// A --device list: an empty entry, a device listed twice (by index or by name) and a device that
// matches nothing each fail naming the option before anything renders; so does --chunk-spp 0.
TEST(BadInput, DeviceListsFailNamingTheOption) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  // Device 0 by the first word of its name, in lower and in upper case, on whichever
  // implementation lists it: "pthread" on PoCL, "AMD" on Intel's runtime on an AMD CPU.
  std::string word = swell::list_devices().front().name;
  word = word.substr(0, word.find_first_of(" -"));
  std::string upper = word, lower = word;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::pair<std::string, std::string> cases[] = {
      {"--device ,", "--device ,: an empty entry in the list"},
      {"--device 0,", "--device 0,: an empty entry in the list"},
      {"--device 0,,0", "--device 0,,0: an empty entry in the list"},
      {"--device 0,0", "--device 0,0: device 0 ("},
      {"--device " + lower + "," + upper, "is listed twice"},
      {"--device 0,quantum-computer", "--device quantum-computer: no OpenCL device matches"},
      {"--chunk-spp 0 --device 0", "--chunk-spp 0: must be positive"},
  };
  for (const auto& [args, fragment] : cases) {
    CommandResult r = swell::test::run_command(kSwell + " render " + kScene + " --spp 100000 " +
                                               args + " -q -o " + out_dir() + "/l.exr");
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
  }
}

// With the ICD loader pointed at an empty vendor folder there is no platform at all.
TEST(BadInput, NoOpenClPlatformSaysHowToInstallPocl) {
  std::string empty = out_dir() + "/no-icd";
  std::filesystem::create_directories(empty);
  CommandResult r =
      swell::test::run_command("OCL_ICD_VENDORS=" + empty + " " + kSwell + " devices");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("no OpenCL platform"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pocl-opencl-icd"), std::string::npos) << r.output;
}

TEST(BadInput, KernelBuildFailurePrintsTheBuildLog) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CommandResult r = swell::test::run_command(
      kSwell + " render " + kScene + " --cl-options -Dfloat4=int -q -o " + out_dir() + "/k.exr");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("building kernel program"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("build log"), std::string::npos) << r.output;
  // Errors point into the kernel sources by file and line (the #line directives of the expanded
  // source), e.g. "error: accumulate.cl:23:19: ...".
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"([a-z_]+\.(cl|h):[0-9]+:)")))
      << "log without file:line\n"
      << r.output;
}

// The host sizes the shade launches by SWELL_SHADE_LANES, so a spelling of it that the host
// cannot read is refused instead of launching too few work-items.
TEST(BadInput, ShadeLanesOptionTheHostCannotReadIsRefused) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  for (const char* option : {"'-D SWELL_SHADE_LANES=1'", "-DSWELL_SHADE_LANES=eight"}) {
    CommandResult r = swell::test::run_command(kSwell + " render " + kScene + " --cl-options " +
                                               option + " -q -o " + out_dir() + "/lanes.exr");
    EXPECT_EQ(r.exit_code, 1) << option << "\n" << r.output;
    EXPECT_NE(r.output.find("SWELL_SHADE_LANES"), std::string::npos) << r.output;
  }
}

TEST(BadInput, WavefrontTooLargeForTheDeviceIsMadeSmaller) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  // 64 x 64 x 256 samples: a wavefront of 2^20 paths would be used in full.
  CommandResult r =
      swell::test::run_command(kSwell + " render " + kScene + " --spp 256 --width 64 --height 64 " +
                               "--paths 1048576 --device-memory 64 -o " + out_dir() + "/m.exr");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--paths 1048576 needs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("paths in flight instead"), std::string::npos) << r.output;
}

// The studio's 1024x512 sky takes 10 MiB of device memory (8 MiB of texels, 2 MiB of
// distribution): in an 8 MiB budget the render stops, saying what the textures and the map need.
TEST(BadInput, EnvironmentMapTooLargeForTheDeviceFailsWithTheSizes) {
  SWELL_REQUIRE_SHARED("reference/studio-sunset/scene.json");
  const std::string studio =
      (swell::test::shared_dir() / "reference/studio-sunset/scene.json").string();
  CommandResult r = swell::test::run_command(kSwell + " render " + studio +
                                             " --width 16 --height 16 --spp 1 --device-memory 8 "
                                             "-q -o " +
                                             out_dir() + "/env.exr");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("environment 11 MiB"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("of which textures 1 MiB"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("more than the 8 MiB allowed"), std::string::npos) << r.output;
}

TEST(BadInput, ImageTooLargeForTheDeviceFailsClearly) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CommandResult r =
      swell::test::run_command(kSwell + " render " + kScene + " --width 8192 --height 8192 " +
                               "--device-memory 64 -q -o " + out_dir() + "/m.exr");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("8192x8192 image needs"), std::string::npos) << r.output;
}

// --- Outputs (issue 39, classes 5 and 6). ---

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A small image, written with swell's own writer.
void write_test_image(const std::filesystem::path& path, int width, int height) {
  swell::Image image;
  image.width = width;
  image.height = height;
  image.channels = 3;
  image.pixels.assign(static_cast<size_t>(width) * height * 3, 0.5f);
  swell::write_image(path.string(), image);
}

// Names given twice, in a scene file's "materials" and in an MTL, are resolved silently by the
// parsers (JSON to the last, tinyobjloader to the first); a diffuse_texture on an OBJ without vt
// is read and never seen. Each warns, naming both lines, or the material and the OBJ.
TEST(BadInput, DuplicateNamesAndUnseenTexturesWarn) {
  const std::filesystem::path d = std::filesystem::path(out_dir()) / "duplicates";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  write_test_image(d / "wood.png", 2, 2);
  std::ofstream(d / "tri.mtl") << "newmtl paint\nKd 1 0 0\nnewmtl paint\nKd 0 1 0\n";
  std::ofstream(d / "tri.obj") << "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl paint\n"
                               << "f 1 2 3\n";
  std::ofstream(d / "scene.json") << "{\"objs\": [{\"path\": \"tri.obj\"}],\n"
                                  << " \"materials\": {\"paint\": {\"diffuse\": [1, 1, 1]},\n"
                                  << "   \"paint\": {\"diffuse_texture\": \"wood.png\"}}}\n";
  const std::string dir = d.string() + "/";
  expect_warning(
      dir + "scene.json",
      {"scene.json: \"materials.paint\" is given twice, at line 2 and at line 3",
       "tri.obj: material 'paint' is defined twice, at " + dir + "tri.mtl:1 and at " + dir +
           "tri.mtl:3",
       "\"materials.paint.diffuse_texture\" is never seen on objs[0] (" + dir + "tri.obj)",
       "have no vt"});
}

// A render long enough (256^2 pixels at 100000 spp: hours) that failing at once, under kGuarded's
// timeout, proves the check came before the render.
const std::string kLong = " --width 256 --height 256 --spp 100000 -q ";

// A path that is a device or a folder cannot take an output: refused before the render, naming
// the option and the path (not a 0-byte file and "wrote" after it, as /dev/full once gave).
TEST(BadInput, OutputsThatAreNotRegularFilesAreRefusedBeforeRendering) {
  const std::filesystem::path d = std::filesystem::path(out_dir()) / "not_files";
  std::filesystem::remove_all(d);
  for (const char* folder : {"dir.exr", "dir", "snap-1.exr"}) {
    std::filesystem::create_directories(d / folder);
  }
  const std::string dir = d.string() + "/";
  const std::string scene = kCorpus + "no_emitters.obj";
  const std::pair<std::string, std::vector<std::string>> cases[] = {
      {"-o /dev/full", {"--output /dev/full: is not a regular file"}},
      {"-o " + dir + "dir.exr", {"--output " + dir + "dir.exr: is a folder"}},
      {"-o " + dir + "ok.exr --checkpoint " + dir + "dir",
       {"--checkpoint " + dir + "dir: is a folder"}},
      {"-o " + dir + "ok.exr --stats-json " + dir + "dir",
       {"--stats-json " + dir + "dir: is a folder"}},
      {"-o " + dir + "ok.exr --stats-json /dev/full", {"--stats-json /dev/full: is not a regular"}},
      {"-o " + dir + "ok.exr --snapshot " + dir + "snap-{spp}.exr --snapshot-spp 1",
       {"--snapshot " + dir + "snap-1.exr: is a folder"}},
  };
  for (const auto& [args, fragments] : cases) {
    CommandResult r =
        swell::test::run_command(kGuarded + kSwell + " render " + scene + kLong + args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    for (const std::string& f : fragments) {
      EXPECT_NE(r.output.find(f), std::string::npos) << args << ": no '" << f << "' in\n"
                                                     << r.output;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(d / "ok.exr")) << "rendered before the check";
  // swell compare --json: checked before the images are read.
  const std::string image = dir + "image.exr";
  write_test_image(image, 2, 2);
  const std::pair<std::string, std::string> compare_cases[] = {
      {"/dev/full", "--json /dev/full: is not a regular file"},
      {dir + "dir", "--json " + dir + "dir: is a folder"},
      {image, "--json " + image + ": is an input of this render (the test image"},
  };
  const std::string before = file_bytes(image);
  for (const auto& [json, fragment] : compare_cases) {
    CommandResult r = swell::test::run_command(kGuarded + kSwell + " compare " + image + " " +
                                               image + " --json " + json);
    EXPECT_EQ(r.exit_code, 1) << json << "\n" << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << json << "\n" << r.output;
  }
  EXPECT_EQ(file_bytes(image), before);
}

// A full disk: a tmpfs of 64 KiB, mounted in a private mount namespace (root only). Each output
// that does not fit fails naming its file and leaves nothing at its path (not even a temporary
// file); the others are still written, and the exit code is 1. A JPEG too: libjpeg once ended the
// process on a full disk, without naming the file and before the other outputs.
TEST(BadInput, FullDiskFailsNamingTheFileAndWritesTheOthers) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::filesystem::path base = std::filesystem::path(out_dir()) / "full_disk";
  std::filesystem::remove_all(base);
  const std::filesystem::path disk = base / "disk", ok = base / "ok";
  std::filesystem::create_directories(disk);
  std::filesystem::create_directories(ok);
  const std::string D = disk.string(), O = ok.string();
  // 256^2 noisy pixels: the EXR (float) cannot fit in 64 KiB; the stats JSON can.
  const std::string render = kSwell + " render " + kScene + " --width 256 --height 256 --spp 1 ";
  std::ofstream(base / "run.sh") << "mount -t tmpfs -o size=64k tmpfs " << D
                                 << " || { echo NO-MOUNT; exit 0; }\n"
                                 << render << "-o " << D << "/big.exr -o " << O
                                 << "/ok.png --stats-json " << D << "/s.json\necho EXIT1=$?\n"
                                 << "echo LIST1=$(ls -A " << D << ")\n"
                                 << "cp " << D << "/s.json " << O
                                 << "/s.json\n"
                                 // Then nothing fits at all.
                                 << "dd if=/dev/zero of=" << D << "/filler bs=4096 2>/dev/null\n"
                                 << render << "-o " << D << "/full.jpg -o " << D << "/full.png -o "
                                 << O << "/ok2.exr --stats-json " << O << "/s2.json --snapshot "
                                 << D << "/snap-{spp}.hdr --snapshot-spp 1\necho EXIT2=$?\n"
                                 << "echo LIST2=$(ls -A " << D << ")\n";
  CommandResult r = swell::test::run_command("timeout 120 unshare -m --propagation private sh " +
                                             (base / "run.sh").string() + " 2>&1");
  if (r.output.find("NO-MOUNT") != std::string::npos || r.exit_code != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs in a private mount namespace (needs root):\n" << r.output;
  }
  auto has = [&](const std::string& f) { return r.output.find(f) != std::string::npos; };
  EXPECT_TRUE(has("EXIT1=1")) << r.output;
  EXPECT_TRUE(has("swell: error: " + D + "/big.exr: writing failed: No space left on device"))
      << r.output;
  EXPECT_FALSE(has("wrote " + D + "/big.exr")) << r.output;
  EXPECT_TRUE(has("wrote " + O + "/ok.png")) << r.output;
  EXPECT_TRUE(has("wrote " + D + "/s.json")) << r.output;
  EXPECT_TRUE(has("LIST1=s.json\n")) << "a partial or temporary file is left:\n" << r.output;
  EXPECT_EQ(swell::read_image(O + "/ok.png").width, 256);
  EXPECT_NO_THROW(nlohmann::json::parse(file_bytes(ok / "s.json"))) << file_bytes(ok / "s.json");

  EXPECT_TRUE(has("EXIT2=1")) << r.output;
  for (const char* f : {"/full.jpg", "/full.png", "/snap-1.hdr"}) {
    EXPECT_TRUE(has(D + f + ": writing failed: No space left on device")) << f << "\n" << r.output;
    EXPECT_FALSE(has("wrote " + D + f)) << r.output;
  }
  EXPECT_TRUE(has("LIST2=filler s.json\n")) << "a partial or temporary file is left:\n" << r.output;
  EXPECT_EQ(swell::read_image(O + "/ok2.exr").width, 256);
  const nlohmann::json stats = nlohmann::json::parse(file_bytes(ok / "s2.json"));
  ASSERT_TRUE(stats.contains("snapshots")) << stats.dump();
  EXPECT_TRUE(stats["snapshots"][0].contains("error")) << stats.dump();
  EXPECT_FALSE(std::filesystem::exists(disk / "s.json")) << "the tmpfs leaked out of its namespace";
}

// An output that is one of the render's inputs, or another output, under any spelling of its
// path (a link, "./", "..", relative to the working folder), is refused before the render, and
// the file is untouched: the scene file, an OBJ, its MTL, a texture, the environment map (the
// scene's or --environment's) and the checkpoint resumed.
TEST(BadInput, OutputsThatWouldOverwriteAFileAreRefusedBeforeRendering) {
  const std::filesystem::path d = std::filesystem::path(out_dir()) / "overwrite";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  write_test_image(d / "tex.png", 2, 2);
  write_test_image(d / "sky.exr", 4, 2);
  write_test_image(d / "out.exr", 2, 2);
  std::ofstream(d / "quad.mtl") << "newmtl painted\nKd 0.8 0.8 0.8\nmap_Kd tex.png\n";
  std::ofstream(d / "quad.obj") << "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                << "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl painted\n"
                                << "f 1/1 2/2 3/3 4/4\n";
  std::ofstream(d / "scene.json") << R"({"objs": [{"path": "quad.obj"}],
      "environment": {"path": "sky.exr"},
      "camera": {"pos": [0, 0, 3], "look_at": [0, 0, 0]}})";
  std::filesystem::create_symlink(d / "tex.png", d / "link.png");
  const std::string dir = d.string() + "/";
  const std::string scene = dir + "scene.json";
  // A checkpoint to resume, from a render of the same settings.
  CommandResult first = swell::test::run_command(kSwell + " render " + scene +
                                                 " --width 8 --height 8 --spp 1 -q -o " + dir +
                                                 "first.exr --checkpoint " + dir + "resume.ck");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  struct Overwrite {
    std::string args;
    std::string fragment;
    std::string file;  // that must be untouched
  };
  const std::string input = ": is an input of this render (";
  const Overwrite cases[] = {
      {"--checkpoint " + scene + " -o " + dir + "a.exr", "--checkpoint " + scene + input,
       "scene.json"},
      {"--stats-json " + dir + "quad.obj -o " + dir + "a.exr",
       "--stats-json " + dir + "quad.obj" + input, "quad.obj"},
      {"--stats-json " + dir + "quad.mtl -o " + dir + "a.exr",
       "--stats-json " + dir + "quad.mtl" + input, "quad.mtl"},
      {"-o " + dir + "tex.png", "--output " + dir + "tex.png" + input + "the texture", "tex.png"},
      {"-o " + dir + "./tex.png", "--output " + dir + "./tex.png" + input, "tex.png"},
      {"-o " + dir + "link.png", "--output " + dir + "link.png" + input, "tex.png"},
      {"-o " + dir + "../overwrite/tex.png", input, "tex.png"},
      {"-o " + dir + "sky.exr", "--output " + dir + "sky.exr" + input + "the environment map",
       "sky.exr"},
      {"--environment " + dir + "sky.exr -o " + dir + "sky.exr", input + "the environment map",
       "sky.exr"},
      {"--stats-json " + dir + "out.exr -o " + dir + "out.exr",
       "is also --output " + dir + "out.exr", "out.exr"},
      {"--checkpoint " + dir + "out.exr -o " + dir + "out.exr",
       "is also --output " + dir + "out.exr", "out.exr"},
      {"-o " + dir + "out.exr -o " + dir + "./out.exr", "is also --output " + dir + "out.exr",
       "out.exr"},
      {"--resume " + dir + "resume.ck --stats-json " + dir + "resume.ck -o " + dir + "a.exr",
       input + "--resume", "resume.ck"},
  };
  std::map<std::string, std::string> before;
  for (const char* f :
       {"scene.json", "quad.obj", "quad.mtl", "tex.png", "sky.exr", "out.exr", "resume.ck"}) {
    before[f] = file_bytes(d / f);
  }
  auto check = [&](const std::string& command, const Overwrite& c) {
    CommandResult r = swell::test::run_command(command);
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(file_bytes(d / c.file), before[c.file]) << c.args << ": " << c.file << " changed";
  };
  for (const Overwrite& c : cases) {
    check(kGuarded + kSwell + " render " + scene + kLong + c.args, c);
  }
  // Spelt relative to the working folder.
  check("cd " + dir + " && " + kGuarded + kSwell + " render scene.json" + kLong + "-o ./tex.png",
        {"-o ./tex.png", input + "the texture", "tex.png"});
  EXPECT_TRUE(std::filesystem::is_symlink(d / "link.png"));
  EXPECT_FALSE(std::filesystem::exists(d / "a.exr")) << "rendered before the check";
}

}  // namespace

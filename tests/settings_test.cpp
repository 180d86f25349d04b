// The settings table (host/render/settings_table.h), row by row: every setting's flag, range,
// scene-file key, --help default, checkpoint identity and FrameConstants field.
#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/error.h"
#include "render/renderer.h"
#include "render/settings.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace swell {
namespace {

using test::CommandResult;

const std::string kScene = std::string(SWELL_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.json";

// What `swell render scene.json ARGS...` gives, parsed in this process.
SettingsOverrides parse_overrides(std::vector<std::string> args) {
  args.insert(args.begin(), {"swell", "render", "scene.json"});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  CommandLine cli;
  cli.app.parse(static_cast<int>(argv.size()), argv.data());
  cli.finish();
  return cli.render_options.settings;
}

// The settings `swell render scene.json ARGS...` asks for (of a scene file that gives none).
RenderSettings parse_render(const std::vector<std::string>& args) {
  RenderSettings s;
  parse_overrides(args).apply_to(s);
  validate(s);
  return s;
}

// The command-line arguments that give a row this value.
std::vector<std::string> flag_args(const SettingRow& row, const std::string& value) {
  if (row.is_flag) return {row.flag + "=" + value};
  return {row.flag, value};
}

// Every row of `got` but `except` has its default.
void expect_defaults_but(const RenderSettings& got, const std::string& except) {
  const nlohmann::json defaults = settings_to_json(RenderSettings{});
  const nlohmann::json j = settings_to_json(got);
  for (auto it = defaults.begin(); it != defaults.end(); ++it) {
    if (it.key() != except) EXPECT_EQ(j[it.key()], it.value()) << it.key() << " (" << except << ")";
  }
}

TEST(SettingsTable, EveryFlagAcceptsItsDefaultAndSetsItsRow) {
  ASSERT_GE(setting_rows().size(), 17u);
  for (const SettingRow& row : setting_rows()) {
    SCOPED_TRACE(row.flag);
    RenderSettings d = parse_render(flag_args(row, row.default_text));
    expect_defaults_but(d, "");
    RenderSettings o = parse_render(flag_args(row, row.other_text));
    EXPECT_EQ(settings_to_json(o)[row.name], row.other_json);
    EXPECT_NE(settings_to_json(o)[row.name], settings_to_json(d)[row.name]);
    expect_defaults_but(o, row.name);
  }
}

// As a user runs it: a non-zero exit and the flag in the message, before any device is touched.
TEST(SettingsTable, EveryFlagRejectsAValueOutOfRangeNamingIt) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const std::string out = (std::filesystem::temp_directory_path() / "settings_x.exr").string();
  for (const SettingRow& row : setting_rows()) {
    const std::string bad = row.is_flag ? row.flag + "=maybe" : row.flag + " " + row.bad_text;
    CommandResult r = test::run_command(std::string(SWELL_BINARY) + " render " + kScene + " " +
                                        bad + " --spp 1 --width 8 --height 8 -q -o " + out);
    EXPECT_NE(r.exit_code, 0) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find(row.flag), std::string::npos) << bad << "\n" << r.output;
    EXPECT_EQ(r.output.find("rendering"), std::string::npos) << bad << "\n" << r.output;
  }
}

// Issue 39, class 1: a number row's option is read by the rows' own parse, in base 10 and checked
// against the row, so a negative never wraps in an unsigned type; the scene file's value gets the
// same range in the same words.
TEST(SettingsTable, NumberFlagsAreReadInBaseTenWithoutWrapping) {
  auto refused = [](const std::vector<std::string>& args, const std::string& message) {
    try {
      parse_overrides(args);
      ADD_FAILURE() << "no error for " << args[0] << " " << args[1];
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  };
  refused({"--paths", "-1"}, "--paths -1: must be in 1..67108864");
  refused({"--local-size", "-64"}, "--local-size -64: must be in 0..1024");
  refused({"--local-size", "4096"}, "--local-size 4096: must be in 0..1024");
  refused({"--seed", "-1"}, "--seed -1: must be in 0..4294967295");
  refused({"--spp", "99999999999999999999"},
          "--spp 99999999999999999999: out of range (must be positive)");
  refused({"--spp", "1.5"}, "--spp 1.5: not an integer (must be positive)");
  refused({"--spp", "0x10"}, "--spp 0x10: not an integer (must be positive)");
  refused({"--spp", ""}, "--spp : not an integer (must be positive)");
  EXPECT_EQ(parse_render({"--spp", "010"}).spp, 10);  // not octal
  EXPECT_EQ(parse_render({"--spp", "+3"}).spp, 3);
  EXPECT_EQ(parse_render({"--local-size", "0"}).local_size, 0u);
  for (const char* json : {R"({"objs": [{"path": "a.obj"}], "paths": -1})",
                           R"({"objs": [{"path": "a.obj"}], "paths": 18446744073709551615})"}) {
    try {
      overrides_from(parse_scene_json(json, "/s.json").settings);
      ADD_FAILURE() << "no error for " << json;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("\"paths\" must be in 1..67108864 (got "),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(SettingsTable, EverySceneFileKeyIsReadAndCheckedNamingFileAndKey) {
  std::set<std::string> keys;
  for (const SettingRow& row : setting_rows()) {
    if (row.key.empty()) continue;
    SCOPED_TRACE(row.key);
    keys.insert(row.key);
    auto scene = [&](const nlohmann::json& value) {
      nlohmann::json j = {{"objs", {{{"path", "a.obj"}}}}, {row.key, value}};
      return parse_scene_json(j.dump(), "/s/scene.json");
    };
    RenderSettings s;
    overrides_from(scene(row.other_json).settings).apply_to(s);
    validate(s);
    EXPECT_EQ(settings_to_json(s)[row.name], row.other_json);
    expect_defaults_but(s, row.name);
    // The command line overrides the scene file.
    RenderSettings d;
    overrides_from(scene(row.other_json).settings).apply_to(d);
    parse_overrides(flag_args(row, row.default_text)).apply_to(d);
    EXPECT_EQ(settings_to_json(d)[row.name], settings_to_json(RenderSettings{})[row.name]);
    try {
      overrides_from(scene(row.bad_json).settings);
      ADD_FAILURE() << "no error for " << row.bad_json.dump();
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("/s/scene.json: \"" + row.key + "\"", 0), 0u)
          << e.what();
    }
  }
  // The keys the scene files of scenes/ and the documentation use.
  for (const char* k :
       {"width", "height", "spp", "max_bounces", "seed", "sampling", "light_sampling", "paths",
        "two_sided_lights", "environment_sampling", "sampler"}) {
    EXPECT_TRUE(keys.count(k)) << k;
  }
  // A row without a key is the command line's only: a scene file may not give it.
  EXPECT_THROW(parse_scene_json(R"({"objs": [{"path": "a.obj"}], "roulette_start": 5})", "/s.json"),
               Error);
}

// `swell render --help` shows every row's default, and a default for every other option.
TEST(SettingsTable, HelpShowsEveryDefault) {
  CommandResult r = test::run_command(std::string(SWELL_BINARY) + " render --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // One entry per option: its line, and the next when the description starts there.
  std::vector<std::string> entries;
  std::istringstream in(r.output);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  -", 0) == 0) {
      entries.push_back(line);
    } else if (!entries.empty() && line.rfind("      ", 0) == 0) {
      entries.back() += line;
    }
  }
  auto entry_of = [&](const std::string& flag) {
    for (const std::string& e : entries) {
      if (e.rfind("  " + flag + " ", 0) == 0 || e.find("," + flag + " ") != std::string::npos) {
        return e;
      }
    }
    return std::string();
  };
  for (const SettingRow& row : setting_rows()) {
    const std::string e = entry_of(row.flag);
    ASSERT_FALSE(e.empty()) << row.flag << "\n" << r.output;
    const std::string shown = row.is_flag ? "(default: off)" : "=" + row.default_text + " ";
    EXPECT_NE(e.find(shown), std::string::npos) << row.flag << ": " << e;
  }
  for (const std::string& e : entries) {
    if (e.find("--help") != std::string::npos) continue;
    const std::string options = e.substr(0, e.find("  ", 2));
    EXPECT_TRUE(options.find('=') != std::string::npos || e.find("default: ") != std::string::npos)
        << "no default in: " << e;
  }
}

// Checkpoints written before the table must still resume: the identity has the same keys.
TEST(SettingsTable, CheckpointIdentityKeepsItsKeys) {
  const nlohmann::json j = identity_settings(RenderSettings{});
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  const std::set<std::string> expected = {"width",
                                          "height",
                                          "seed",
                                          "max_bounces",
                                          "sampling",
                                          "lights",
                                          "integrator",
                                          "roulette_start",
                                          "two_sided_lights",
                                          "environment_sampling",
                                          "emitter_sampling",
                                          "roulette",
                                          "sampler"};
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(j["sampling"], "bsdf");
  EXPECT_EQ(j["two_sided_lights"], false);
  EXPECT_EQ(j["seed"], 0);
  for (const SettingRow& row : setting_rows()) {
    EXPECT_EQ(row.identity, keys.count(row.name) == 1) << row.name;
  }
}

// Each kernel-side row lands in the FrameConstants field the kernels read, as the hand-written
// assignments before the table put it (a film must not change).
TEST(SettingsTable, FrameConstantsGetTheRowsTheKernelsRead) {
  RenderSettings s;
  s.width = 31;
  s.height = 17;
  s.max_bounces = 5;
  s.seed = 0xdeadbeefu;
  s.sampling = Sampling::cosine;
  s.lights = LightStrategy::nee;
  s.environment_sampling = EnvironmentSampling::uniform;
  s.emitter_sampling = EmitterSampling::area;
  s.sampler = Sampler::zsobol;
  s.roulette = Roulette::throughput;
  s.roulette_start = 7;
  s.two_sided_lights = true;
  s.spp = 200;
  FrameConstants fc{};
  put_frame_settings(fc, s);
  EXPECT_EQ(fc.width, 31);
  EXPECT_EQ(fc.height, 17);
  EXPECT_EQ(fc.max_bounces, 5);
  EXPECT_EQ(fc.seed, 0xdeadbeefu);
  EXPECT_EQ(fc.sampling, SWELL_SAMPLING_COSINE);
  EXPECT_EQ(fc.lights, SWELL_LIGHTS_NEE);
  EXPECT_EQ(fc.env_sampling, SWELL_ENV_SAMPLING_UNIFORM);
  EXPECT_EQ(fc.emitter_sampling, SWELL_EMITTER_SAMPLING_AREA);
  EXPECT_EQ(fc.sampler, SWELL_SAMPLER_ZSOBOL);
  EXPECT_EQ(fc.roulette_rule, SWELL_ROULETTE_THROUGHPUT);
  EXPECT_EQ(fc.roulette_start, 7);
  EXPECT_EQ(fc.two_sided_lights, 1);
  EXPECT_EQ(fc.log2_spp, 0);  // derived from spp by make_frame_constants, not a row's field
  Camera camera;
  FrameConstants full = make_frame_constants(s, camera, SceneConstants{});
  EXPECT_EQ(full.log2_spp, 8);
  EXPECT_EQ(full.seed, fc.seed);
  EXPECT_EQ(full.roulette_rule, fc.roulette_rule);
}

// Every enum: its names round-trip, and an unknown one lists them all as the messages always did.
TEST(SettingsTable, EnumNamesRoundTripAndListTheChoices) {
  EXPECT_EQ(parse_enum<EmitterSampling>("solid-angle", "x"), EmitterSampling::solid_angle);
  EXPECT_STREQ(to_string(Integrator::megakernel), "megakernel");
  auto message = [](auto parse) {
    try {
      parse();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message([] { parse_enum<Sampling>("x", "--sampling"); }),
            "--sampling: unknown sampling 'x' (expected uniform, cosine or bsdf)");
  EXPECT_EQ(message([] { parse_enum<EmitterSampling>("x", "--emitter-sampling"); }),
            "--emitter-sampling: unknown emitter sampling 'x' (expected area or solid-angle)");
  EXPECT_EQ(message([] { parse_enum<Integrator>("x", "--integrator"); }),
            "--integrator: unknown integrator 'x' (expected wavefront or megakernel)");
  EXPECT_EQ(message([] { parse_enum<Sampler>("x", "s.json: \"sampler\""); }),
            "s.json: \"sampler\": unknown sampler 'x' (expected independent, sobol or zsobol)");
}

}  // namespace
}  // namespace swell

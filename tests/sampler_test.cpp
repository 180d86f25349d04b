// The quasi-Monte Carlo samplers (kernels/sampler.h) on the device: the stratification they
// promise, checked exactly, and the same bits at every lane width.
//
// Stratification (Burley 2020; Ahmed and Wonka 2020): for `sobol`, the first 2^k samples of any
// pixel form a (0,k,2)-net in every 2D pair of dimensions (each of the 2^k elementary intervals
// of every shape 2^-a x 2^-(k-a) holds exactly one point) and fall one in each of 2^k equal
// intervals in every 1D dimension. For `zsobol` with spp = 2^m, the same holds for the whole
// pixel (k = m) and for the first 2^k samples when k = m mod 2 (its digit permutations act on
// base-4 digits above a base-2 one when m is odd). These are exact statements: no threshold.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "render/checkpoint.h"
#include "render/settings.h"
#include "scene/scene_file.h"
#include "support/probe.h"
#include "support/test_support.h"

namespace swell {
namespace {

using test::Probe;

Probe& sampler_probe() {
  static Probe probe("", "kernels/sampler_probe.cl");
  return probe;
}

FrameConstants frame(Sampler sampler, int width, int height, int spp, uint32_t seed) {
  FrameConstants fc{};
  fc.width = width;
  fc.height = height;
  fc.seed = seed;
  fc.sampler = static_cast<int>(sampler);
  fc.log2_spp = log2_spp_ceil(spp);
  return fc;
}

// Samples first .. first + n - 1 of `pixel` in dimension `dim` of `bounce`.
std::vector<float> draw(const FrameConstants& fc, uint32_t pixel, int bounce, int dim,
                        uint32_t first, uint32_t n) {
  Probe& probe = sampler_probe();
  std::vector<FrameConstants> one = {fc};
  cl::Buffer fcb = probe.upload(one);
  return probe.run<float>("probe_sampler", n, [&](cl::Kernel& k, const cl::Buffer& out) {
    test::ProbeSamplerArgs{.fc = fcb,
                           .pixel = cl_uint(pixel),
                           .bounce = cl_int(bounce),
                           .dimension = cl_int(dim),
                           .first_sample = cl_uint(first),
                           .n = cl_uint(n),
                           .out = out}
        .set(k);
  });
}

// Whether the points (u[i], v[i]) are a (0,k,2)-net in base 2 (n = 2^k points).
::testing::AssertionResult is_net(const std::vector<float>& u, const std::vector<float>& v, int k) {
  const size_t n = size_t{1} << k;
  if (u.size() != n || v.size() != n) return ::testing::AssertionFailure() << "size";
  for (int a = 0; a <= k; ++a) {
    std::set<std::pair<int, int>> cells;
    for (size_t i = 0; i < n; ++i) {
      if (!(u[i] >= 0.0f && u[i] < 1.0f && v[i] >= 0.0f && v[i] < 1.0f)) {
        return ::testing::AssertionFailure() << "point " << i << " outside [0,1)^2";
      }
      cells.insert(
          {static_cast<int>(u[i] * float(1 << a)), static_cast<int>(v[i] * float(1 << (k - a)))});
    }
    if (cells.size() != n) {
      return ::testing::AssertionFailure() << "intervals 2^-" << a << " x 2^-" << (k - a) << ": "
                                           << cells.size() << " of " << n << " occupied";
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult is_stratified(const std::vector<float>& u, int k) {
  std::set<int> cells;
  for (float x : u) {
    if (!(x >= 0.0f && x < 1.0f)) return ::testing::AssertionFailure() << x << " outside [0,1)";
    cells.insert(static_cast<int>(x * float(1 << k)));
  }
  if (cells.size() != (size_t{1} << k)) {
    return ::testing::AssertionFailure() << cells.size() << " of " << (1 << k) << " intervals";
  }
  return ::testing::AssertionSuccess();
}

struct Pair {
  int bounce, first;
};
// The 2D pairs of the dimension table (SWELL_RNG_*), at a few bounces.
const Pair kPairs[] = {{-1, SWELL_RNG_CAMERA_X},
                       {0, SWELL_RNG_LIGHT_U},
                       {0, SWELL_RNG_BSDF_U},
                       {5, SWELL_RNG_LIGHT_U},
                       {63, SWELL_RNG_BSDF_U}};
const int kSingles[] = {SWELL_RNG_ROULETTE, SWELL_RNG_LOBE, SWELL_RNG_FRESNEL};

// Checks the first 2^k samples of `pixel` for each k in ks.
void expect_nets(const FrameConstants& fc, uint32_t pixel, const std::vector<int>& ks) {
  for (int k : ks) {
    const uint32_t n = 1u << k;
    for (const Pair& p : kPairs) {
      std::vector<float> u = draw(fc, pixel, p.bounce, p.first, 0, n);
      std::vector<float> v = draw(fc, pixel, p.bounce, p.first + 1, 0, n);
      EXPECT_TRUE(is_net(u, v, k)) << "pixel " << pixel << ", bounce " << p.bounce << ", dims "
                                   << p.first << "," << p.first + 1 << ", k " << k;
    }
    for (int bounce : {0, 7}) {
      for (int d : kSingles) {
        EXPECT_TRUE(is_stratified(draw(fc, pixel, bounce, d, 0, n), k))
            << "pixel " << pixel << ", bounce " << bounce << ", dim " << d << ", k " << k;
      }
    }
  }
}

TEST(Sampler, SobolPairsAreNetsInEveryPixel) {
  FrameConstants fc = frame(Sampler::sobol, 97, 61, 256, 20261213);
  for (uint32_t pixel : {0u, 1u, 4242u, 97u * 61u - 1u}) expect_nets(fc, pixel, {2, 4, 6, 8});
}

TEST(Sampler, ZSobolPairsAreNetsInEveryPixel) {
  // spp = 256 (even log2): the first 4, 16, 64, 256 samples; spp = 128 (odd): 2, 8, 32, 128.
  for (auto [spp, ks] : {std::pair<int, std::vector<int>>{256, {2, 4, 6, 8}},
                         std::pair<int, std::vector<int>>{128, {1, 3, 5, 7}}}) {
    FrameConstants fc = frame(Sampler::zsobol, 97, 61, spp, 7);
    for (uint32_t pixel : {0u, 1u, 4242u, 97u * 61u - 1u}) expect_nets(fc, pixel, ks);
  }
}

// A non-power-of-two spp still gives each pixel a whole block of 2^ceil(log2 spp) indices.
TEST(Sampler, ZSobolNetsWithSppNotAPowerOfTwo) {
  FrameConstants fc = frame(Sampler::zsobol, 40, 30, 200, 3);  // index space 256 per pixel
  for (uint32_t pixel : {0u, 555u}) expect_nets(fc, pixel, {2, 4, 6, 8});
}

// Independent numbers are the renderer's old ones: rng_uniform(path_key(...), rng_counter(...)).
TEST(Sampler, IndependentIsTheOldHash) {
  FrameConstants fc = frame(Sampler::independent, 16, 16, 4, 99);
  auto hash = [](uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
  };
  std::vector<float> u = draw(fc, 37, 2, SWELL_RNG_BSDF_V, 0, 4);
  for (uint32_t s = 0; s < 4; ++s) {
    uint32_t key = hash(hash(hash(99) ^ 37u) ^ s);
    uint32_t counter = 3 * SWELL_RNG_DIMS_PER_BOUNCE + SWELL_RNG_BSDF_V;
    float expected = static_cast<float>(hash(key ^ hash(counter)) >> 8) * 0x1.0p-24f;
    EXPECT_EQ(u[s], expected) << s;
  }
}

// Different pixels (sobol) and different dimensions get different points.
TEST(Sampler, PixelsAndDimensionsAreDecorrelated) {
  for (Sampler s : {Sampler::sobol, Sampler::zsobol}) {
    FrameConstants fc = frame(s, 64, 64, 16, 5);
    std::vector<float> a = draw(fc, 10, 0, SWELL_RNG_BSDF_U, 0, 16);
    EXPECT_NE(a, draw(fc, 11, 0, SWELL_RNG_BSDF_U, 0, 16));
    EXPECT_NE(a, draw(fc, 10, 1, SWELL_RNG_BSDF_U, 0, 16));
    EXPECT_NE(a, draw(fc, 10, 0, SWELL_RNG_LIGHT_U, 0, 16));
  }
}

// sampler_uniform2, which computes a pair's Sobol index once, gives the bits of sampler_uniform on
// the pair's two dimensions.
TEST(Sampler, PairsMatchTheirTwoDimensions) {
  for (Sampler s : {Sampler::independent, Sampler::sobol, Sampler::zsobol}) {
    FrameConstants fc = frame(s, 50, 40, 64, 23);
    std::vector<FrameConstants> one = {fc};
    Probe& probe = sampler_probe();
    cl::Buffer fcb = probe.upload(one);
    for (const Pair& p : kPairs) {
      for (uint32_t pixel : {0u, 1234u}) {
        const uint32_t n = 64;
        std::vector<float> uv = probe.run<float>(
            "probe_sampler_pair", 2 * n, [&](cl::Kernel& k, const cl::Buffer& out) {
              test::ProbeSamplerPairArgs{.fc = fcb,
                                         .pixel = cl_uint(pixel),
                                         .bounce = cl_int(p.bounce),
                                         .first = cl_int(p.first),
                                         .first_sample = cl_uint(0),
                                         .n = cl_uint(n),
                                         .out = out}
                  .set(k);
            });
        std::vector<float> u = draw(fc, pixel, p.bounce, p.first, 0, n);
        std::vector<float> v = draw(fc, pixel, p.bounce, p.first + 1, 0, n);
        for (uint32_t i = 0; i < n; ++i) {
          ASSERT_EQ(uv[2 * i], u[i]) << to_string(s) << " pixel " << pixel << " sample " << i;
          ASSERT_EQ(uv[2 * i + 1], v[i]) << to_string(s) << " pixel " << pixel << " sample " << i;
        }
      }
    }
  }
}

// The sampler's bit-parallel Sobol second dimension against the definition: the generator matrix
// (Pascal's triangle mod 2, column k the one before it xor itself shifted by one) times the index.
TEST(Sampler, SobolSecondDimensionIsTheMatrixProduct) {
  const uint32_t n = 1u << 16, stride = 65537u * 40503u;
  std::vector<cl_uint> got = sampler_probe().run<cl_uint>(
      "probe_sobol_second", n, [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeSobolSecondArgs{.stride = cl_uint(stride), .n = cl_uint(n), .out = out}.set(k);
      });
  int bad = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t index = (i * stride) ^ i;
    uint32_t r = 0, v = 0x80000000u;
    for (int k = 0; k < 32; ++k, v ^= v >> 1) {
      if ((index >> k) & 1u) r ^= v;
    }
    uint32_t reversed = 0;
    for (int b = 0; b < 32; ++b) reversed |= ((r >> b) & 1u) << (31 - b);
    if (got[i] != reversed && ++bad <= 5) ADD_FAILURE() << "index " << index;
  }
  EXPECT_EQ(bad, 0);
}

TEST(Sampler, EightLanesMatchOneLane) {
  Probe probe("-DSWELL_SHADE_LANES=8", "kernels/sampler_probe.cl");
  for (Sampler s : {Sampler::independent, Sampler::sobol, Sampler::zsobol}) {
    FrameConstants fc = frame(s, 50, 40, 100, 11);
    std::vector<FrameConstants> one = {fc};
    cl::Buffer fcb = probe.upload(one);
    for (int d = 0; d < SWELL_RNG_DIMS_PER_BOUNCE; ++d) {
      const uint32_t items = 250;
      std::vector<cl_int> bad = probe.run<cl_int>(
          "probe_sampler_lanes", items, [&](cl::Kernel& k, const cl::Buffer& out) {
            test::ProbeSamplerLanesArgs{.fc = fcb,
                                        .bounce = cl_int(d == 1 ? -1 : 3),
                                        .dimension = cl_int(d),
                                        .n = cl_uint(items),
                                        .mismatches = out}
                .set(k);
          });
      int total = 0;
      for (cl_int b : bad) total += b;
      EXPECT_EQ(total, 0) << to_string(s) << " dim " << d;
    }
  }
}

// The setting: names, the default, the scene-file key and the checkpoint identity (zsobol's index
// space per pixel, 2^ceil(log2 spp), is part of what a sample is, so it keys the checkpoint too).
TEST(SamplerSetting, ParsesAndKeysTheCheckpoint) {
  EXPECT_EQ(parse_enum<Sampler>("independent", "x"), Sampler::independent);
  EXPECT_EQ(parse_enum<Sampler>("sobol", "x"), Sampler::sobol);
  EXPECT_EQ(parse_enum<Sampler>("zsobol", "x"), Sampler::zsobol);
  EXPECT_STREQ(to_string(Sampler::zsobol), "zsobol");
  EXPECT_EQ(RenderSettings{}.sampler, Sampler::sobol);
  EXPECT_THROW(parse_enum<Sampler>("halton", "--sampler"), Error);
  SceneSettings scene;
  scene.source = "/s/scene.json";
  scene.values["sampler"] = "sobol";
  RenderSettings s;
  overrides_from(scene).apply_to(s);
  EXPECT_EQ(s.sampler, Sampler::sobol);
  scene.values["sampler"] = "stratified";
  EXPECT_THROW(overrides_from(scene), Error);
  EXPECT_EQ(log2_spp_ceil(1), 0);
  EXPECT_EQ(log2_spp_ceil(2), 1);
  EXPECT_EQ(log2_spp_ceil(200), 8);
  EXPECT_EQ(log2_spp_ceil(256), 8);
  Camera camera;
  Scene empty;
  EXPECT_EQ(render_identity(s, camera, empty)["sampler"], "sobol");
  EXPECT_FALSE(render_identity(s, camera, empty).contains("zsobol_log2_spp"));
  s.sampler = Sampler::zsobol;
  s.spp = 100;
  EXPECT_EQ(render_identity(s, camera, empty)["zsobol_log2_spp"], 7);
}

}  // namespace
}  // namespace swell

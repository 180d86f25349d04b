// Texture lookups on the device (kernels/textures.h) against values worked out by hand: glTF 2.0's
// wrap modes (repeat, clamp-to-edge, mirrored repeat, section 5.26.1), its NEAREST and LINEAR
// filters, the transform from texture coordinates to the image, and alpha beside the colour.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "image/image_io.h"
#include "support/probe.h"

namespace swell {
namespace {

// A 4 x 2 image whose texel (i, j) has R = i (the column), G = j (the row, 0 the top) and alpha
// 0.25 (i + 1), as the texel buffer holds it.
std::vector<cl_float4> ramp_texels() {
  std::vector<cl_float4> t;
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 4; ++i) {
      t.push_back({{float(i), float(j), 0.0f, 0.25f * float(i + 1)}});
    }
  }
  return t;
}

TextureDesc ramp_desc(int wrap, int filter) {
  TextureDesc d{};
  d.width = 4;
  d.height = 2;
  d.format = SWELL_TEXELS_FLOAT4;
  d.wrap_s = wrap;
  d.wrap_t = wrap;
  d.filter = filter;
  // s = u, t = 1 - v: OBJ's vt.
  const float m[6] = {1.0f, 0.0f, 0.0f, 0.0f, -1.0f, 1.0f};
  for (int k = 0; k < 6; ++k) d.transform[k] = m[k];
  return d;
}

struct TextureProbe {
  test::Probe probe{"", "kernels/texture_probe.cl"};

  // Each point's (rgb, alpha) through texture `texture` of `descs`: mode 0 at image position
  // (x, y), mode 1 at barycentrics (x, y) on a triangle with texture coordinates `uv`.
  // `texels` and `texels8` are the two texel buffers (ramp_texels and none by default).
  std::vector<cl_float4> read(const std::vector<TextureDesc>& descs, int texture,
                              const std::vector<cl_float4>& points, TriangleUVs uv = TriangleUVs{},
                              const std::vector<cl_float4>& texels = ramp_texels(),
                              const std::vector<cl_uint>& texels8 = {0u}) {
    cl::Buffer d = probe.upload(descs), t = probe.upload(texels), t8 = probe.upload(texels8);
    cl::Buffer decode = probe.upload(texel_decode_table());
    cl::Buffer u = probe.upload(std::vector<TriangleUVs>{uv}), p = probe.upload(points);
    return probe.run<cl_float4>("probe_texture", points.size(),
                                [&](cl::Kernel& k, const cl::Buffer& out) {
                                  test::ProbeTextureArgs{.textures = d,
                                                         .texels = t,
                                                         .texels8 = t8,
                                                         .texel_decode = decode,
                                                         .uvs = u,
                                                         .texture = texture,
                                                         .n = static_cast<cl_uint>(points.size()),
                                                         .points = p,
                                                         .out = out}
                                      .set(k);
                                });
  }
};

struct Case {
  float s, t;
  float r, g;  // the expected R (column) and G (row)
};

void expect_reads(int wrap, int filter, const std::vector<Case>& cases, const char* what) {
  TextureProbe probe;
  std::vector<cl_float4> points;
  for (const Case& c : cases) points.push_back({{c.s, c.t, 0.0f, 0.0f}});
  std::vector<cl_float4> got = probe.read({ramp_desc(wrap, filter)}, 0, points);
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_NEAR(got[i].s[0], cases[i].r, 1e-5f) << what << " at s = " << cases[i].s;
    EXPECT_NEAR(got[i].s[1], cases[i].g, 1e-5f) << what << " at t = " << cases[i].t;
  }
}

// Texel centres are at (i + 0.5) / 4 across and (j + 0.5) / 2 down.
TEST(TextureSampling, NearestReadsTheTexelThePointLiesIn) {
  expect_reads(SWELL_WRAP_REPEAT, SWELL_FILTER_NEAREST,
               {{0.01f, 0.1f, 0, 0},
                {0.26f, 0.6f, 1, 1},
                {0.99f, 0.99f, 3, 1},
                // repeat: 1.3 is 0.3, -0.1 is 0.9
                {1.3f, 0.1f, 1, 0},
                {-0.1f, -0.1f, 3, 1}},
               "nearest, repeat");
  expect_reads(SWELL_WRAP_CLAMP_TO_EDGE, SWELL_FILTER_NEAREST,
               {{1.3f, 0.1f, 3, 0}, {-0.1f, 2.0f, 0, 1}, {5.0f, -3.0f, 3, 0}},
               "nearest, clamp to edge");
  expect_reads(SWELL_WRAP_MIRRORED_REPEAT, SWELL_FILTER_NEAREST,
               // 1.1 folds to 0.9, 1.9 to 0.1, -0.1 to 0.1, 2.3 to 0.3, -1.3 to 0.7
               {{1.1f, 0.1f, 3, 0},
                {1.9f, 0.1f, 0, 0},
                {-0.1f, 0.1f, 0, 0},
                {2.3f, 0.1f, 1, 0},
                {-1.3f, 0.1f, 2, 0}},
               "nearest, mirrored repeat");
}

TEST(TextureSampling, LinearBlendsTheFourNearestCentres) {
  // At a texel centre, the texel; halfway between two centres, their mean.
  expect_reads(SWELL_WRAP_REPEAT, SWELL_FILTER_LINEAR,
               {{0.125f, 0.25f, 0, 0},
                {0.375f, 0.75f, 1, 1},
                {0.25f, 0.25f, 0.5f, 0},
                {0.3125f, 0.5f, 0.75f, 0.5f}},
               "linear");
  // Past the last centre: repeat blends with the first column across the edge, clamp and mirror
  // with the edge texel itself.
  expect_reads(SWELL_WRAP_REPEAT, SWELL_FILTER_LINEAR, {{1.0f, 0.25f, 1.5f, 0}}, "linear, repeat");
  expect_reads(SWELL_WRAP_CLAMP_TO_EDGE, SWELL_FILTER_LINEAR,
               {{1.0f, 0.25f, 3, 0}, {0.0f, 0.0f, 0, 0}, {2.0f, 1.5f, 3, 1}},
               "linear, clamp to edge");
  expect_reads(SWELL_WRAP_MIRRORED_REPEAT, SWELL_FILTER_LINEAR,
               {{1.0f, 0.25f, 3, 0}, {0.0f, 0.25f, 0, 0}, {1.1875f, 0.25f, 2.75f, 0}},
               "linear, mirrored repeat");
}

TEST(TextureSampling, NonFiniteCoordinatesReadInsideTheImage) {
  TextureProbe probe;
  const float nan = std::nanf(""), inf = INFINITY;
  for (int wrap : {SWELL_WRAP_REPEAT, SWELL_WRAP_CLAMP_TO_EDGE, SWELL_WRAP_MIRRORED_REPEAT}) {
    std::vector<cl_float4> got =
        probe.read({ramp_desc(wrap, SWELL_FILTER_LINEAR)}, 0,
                   {{{nan, 0.5f, 0, 0}}, {{inf, -inf, 0, 0}}, {{1e30f, -1e30f, 0, 0}}});
    for (const cl_float4& v : got) {
      // Whatever texels it reads, they are the image's, with finite weights: R in [0, 3], G in
      // [0, 1].
      EXPECT_TRUE(v.s[0] >= 0.0f && v.s[0] <= 3.0f && v.s[1] >= 0.0f && v.s[1] <= 1.0f)
          << "wrap " << wrap << ": " << v.s[0] << ", " << v.s[1];
    }
  }
}

TEST(TextureSampling, AlphaIsFilteredBesideTheColour) {
  TextureProbe probe;
  std::vector<cl_float4> got =
      probe.read({ramp_desc(SWELL_WRAP_CLAMP_TO_EDGE, SWELL_FILTER_LINEAR)}, 0,
                 {{{0.125f, 0.25f, 0, 0}}, {{0.25f, 0.25f, 0, 0}}, {{0.875f, 0.75f, 0, 0}}});
  EXPECT_NEAR(got[0].s[3], 0.25f, 1e-6f);
  EXPECT_NEAR(got[1].s[3], 0.375f, 1e-6f);
  EXPECT_NEAR(got[2].s[3], 1.0f, 1e-6f);
}

// The transform maps interpolated texture coordinates to the image: with OBJ's plain mapping, vt
// v = 1 is the top row; a second texture of the table with another transform (u and v swapped,
// offset by a quarter) reads where that transform says, and a texture whose texcoord is 1 reads
// the triangle's second set.
TEST(TextureSampling, TransformMapsTextureCoordinatesToTheImage) {
  TextureProbe probe;
  TextureDesc swapped = ramp_desc(SWELL_WRAP_REPEAT, SWELL_FILTER_NEAREST);
  const float m[6] = {0.0f, 1.0f, 0.25f, 1.0f, 0.0f, 0.0f};  // s = v + 0.25, t = u
  for (int k = 0; k < 6; ++k) swapped.transform[k] = m[k];
  // Vertex 0 at (u, v) = (0.1, 0.9), vertex 1 at (0.6, 0.9), vertex 2 at (0.1, 0.4).
  // Set 1 holds set 0's coordinates with vertices 1 and 2 exchanged.
  TriangleUVs uv{{0.1f, 0.9f, 0.6f, 0.9f, 0.1f, 0.4f, 0.1f, 0.9f, 0.1f, 0.4f, 0.6f, 0.9f},
                 -1,
                 -1,
                 {0.0f, 0.0f}};
  const std::vector<cl_float4> corners = {{{0, 0, 1, 0}}, {{1, 0, 1, 0}}, {{0, 1, 1, 0}}};
  std::vector<TextureDesc> descs = {ramp_desc(SWELL_WRAP_REPEAT, SWELL_FILTER_NEAREST), swapped};
  std::vector<cl_float4> plain = probe.read(descs, 0, corners, uv);
  // (0.1, 0.9) is s 0.1, t 0.1: texel (0, 0); (0.6, 0.9): (2, 0); (0.1, 0.4): (0, 1).
  EXPECT_EQ(plain[0].s[0], 0.0f);
  EXPECT_EQ(plain[0].s[1], 0.0f);
  EXPECT_EQ(plain[1].s[0], 2.0f);
  EXPECT_EQ(plain[1].s[1], 0.0f);
  EXPECT_EQ(plain[2].s[0], 0.0f);
  EXPECT_EQ(plain[2].s[1], 1.0f);
  std::vector<cl_float4> moved = probe.read(descs, 1, corners, uv);
  // (0.1, 0.9): s = 1.15 (repeat: 0.15), t = 0.1: texel (0, 0); (0.6, 0.9): s 0.15, t 0.6:
  // (0, 1); (0.1, 0.4): s 0.65, t 0.1: (2, 0).
  EXPECT_EQ(moved[0].s[0], 0.0f);
  EXPECT_EQ(moved[0].s[1], 0.0f);
  EXPECT_EQ(moved[1].s[0], 0.0f);
  EXPECT_EQ(moved[1].s[1], 1.0f);
  EXPECT_EQ(moved[2].s[0], 2.0f);
  EXPECT_EQ(moved[2].s[1], 0.0f);
  // The plain mapping through set 1 (TextureDesc::texcoord 1): corners 1 and 2 read each other's
  // texels.
  descs[0].texcoord = 1;
  std::vector<cl_float4> second = probe.read(descs, 0, corners, uv);
  EXPECT_EQ(second[0].s[0], 0.0f);
  EXPECT_EQ(second[0].s[1], 0.0f);
  EXPECT_EQ(second[1].s[0], 0.0f);
  EXPECT_EQ(second[1].s[1], 1.0f);
  EXPECT_EQ(second[2].s[0], 2.0f);
  EXPECT_EQ(second[2].s[1], 0.0f);
}

// An 8-bit image (SWELL_TEXELS_SRGB8 and _LINEAR8, and the grey formats) reads bit-identically to
// its decoded float form at any point, with either filter and any wrap: the kernel decodes each
// texel through the texel_decode table before it filters, as the host decodes the float form.
TEST(TextureSampling, EightBitTexelsReadAsTheirFloatForm) {
  const int w = 5, h = 3;
  std::vector<cl_uint> codes;
  for (int i = 0; i < w * h; ++i) codes.push_back(0x9E3779B9u * static_cast<cl_uint>(i + 1));
  const std::vector<float>& decode = texel_decode_table();
  std::vector<cl_float4> points;
  for (int i = 0; i < 64; ++i) {
    points.push_back({{-1.3f + 0.061f * static_cast<float>(i),
                       2.1f - 0.047f * static_cast<float>(i), 0.0f, 0.0f}});
  }
  // The grey formats read byte k % 4 of word k / 4 (so the words above hold four images' worth,
  // and the image starts at word `grey_offset`): R = G = B, alpha 1 or, as coverage, the code.
  const int grey_offset = 1;
  std::vector<cl_uint> grey_words(static_cast<size_t>(grey_offset), 0xFFFFFFFFu);
  grey_words.insert(grey_words.end(), codes.begin(), codes.end());
  TextureProbe probe;
  for (int format : {SWELL_TEXELS_SRGB8, SWELL_TEXELS_LINEAR8, SWELL_TEXELS_GREY_SRGB8,
                     SWELL_TEXELS_GREY_LINEAR8, SWELL_TEXELS_GREY_COVERAGE_SRGB8,
                     SWELL_TEXELS_GREY_COVERAGE_LINEAR8}) {
    const size_t base = SWELL_TEXELS_IS_LINEAR(format) ? SWELL_TEXEL_DECODE_LINEAR : 0;
    std::vector<cl_float4> floats;
    for (size_t k = 0; k < codes.size(); ++k) {
      const cl_uint c = codes[k];
      if (SWELL_TEXELS_IS_GREY(format)) {
        const cl_uint g = codes[k / 4] >> (k % 4 * 8) & 255u;
        const float a =
            SWELL_TEXELS_IS_COVERAGE(format) ? decode[SWELL_TEXEL_DECODE_LINEAR + g] : 1;
        floats.push_back({{decode[base + g], decode[base + g], decode[base + g], a}});
        continue;
      }
      floats.push_back(
          {{decode[base + (c & 255u)], decode[base + (c >> 8 & 255u)],
            decode[base + (c >> 16 & 255u)], decode[SWELL_TEXEL_DECODE_LINEAR + (c >> 24)]}});
    }
    for (int wrap : {SWELL_WRAP_REPEAT, SWELL_WRAP_CLAMP_TO_EDGE, SWELL_WRAP_MIRRORED_REPEAT}) {
      for (int filter : {SWELL_FILTER_LINEAR, SWELL_FILTER_NEAREST}) {
        TextureDesc d = ramp_desc(wrap, filter);
        d.width = w;
        d.height = h;
        std::vector<cl_float4> expected = probe.read({d}, 0, points, TriangleUVs{}, floats);
        d.format = format;
        if (SWELL_TEXELS_IS_GREY(format)) d.offset = grey_offset;
        std::vector<cl_float4> got = probe.read({d}, 0, points, TriangleUVs{}, {{{0, 0, 0, 0}}},
                                                SWELL_TEXELS_IS_GREY(format) ? grey_words : codes);
        for (size_t i = 0; i < points.size(); ++i) {
          for (int k = 0; k < 4; ++k) {
            ASSERT_EQ(got[i].s[k], expected[i].s[k]) << "format " << format << " wrap " << wrap
                                                     << " filter " << filter << " point " << i;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace swell

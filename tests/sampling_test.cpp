// Every sampling routine against its pdf: chi-square goodness of fit of samples drawn on the
// OpenCL device with the renderer's own random numbers, and the pdfs integrating to one.
//
// Significance: each test rejects at alpha = 1e-3. With the six chi-square tests here the chance
// that a correct sampler fails somewhere is below 0.6%; the seeds are fixed, so the outcome is
// reproducible, and ChiSquareHasPower shows the test does reject a wrong pdf.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include <glm/glm.hpp>

#include "cl/program.h"
#include "render/device_scene.h"
#include "support/chi_square.h"
#include "support/probe.h"
#include "support/test_support.h"

namespace swell {
namespace {

constexpr double kAlpha = 1e-3;
constexpr uint32_t kSeed = 20261213;
constexpr double kPi = std::numbers::pi;

using test::Probe;

// Bins of the hemisphere: cos(theta) in [0, 1] by `nc` and phi in [0, 2 pi) by `np`.
struct HemisphereBins {
  int nc = 10, np = 20;
  int index(const cl_float4& w) const {
    double phi = std::atan2(w.s[1], w.s[0]);
    if (phi < 0.0) phi += 2.0 * kPi;
    int ic = std::min(nc - 1, static_cast<int>(w.s[2] * nc));
    int ip = std::min(np - 1, static_cast<int>(phi / (2.0 * kPi) * np));
    return ic * np + ip;
  }
};

// Integral of the device pdf over each bin (dw = d cos(theta) d phi), by the midpoint rule on a
// sub x sub grid per bin.
std::vector<double> integrate_hemisphere_pdf(Probe& probe, bool cosine, const HemisphereBins& bins,
                                             int sub = 8) {
  std::vector<cl_float4> dirs;
  for (int ic = 0; ic < bins.nc * sub; ++ic) {
    for (int ip = 0; ip < bins.np * sub; ++ip) {
      double c = (ic + 0.5) / (bins.nc * sub);
      double phi = (ip + 0.5) / (bins.np * sub) * 2.0 * kPi;
      double s = std::sqrt(1.0 - c * c);
      dirs.push_back(
          cl_float4{{static_cast<float>(s * std::cos(phi)), static_cast<float>(s * std::sin(phi)),
                     static_cast<float>(c), 0.0f}});
    }
  }
  cl::Buffer d = probe.upload(dirs);
  std::vector<float> pdf = probe.run<float>(
      "probe_hemisphere_pdf", dirs.size(), [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeHemispherePdfArgs{.cosine = cl_int(cosine),
                                     .n = static_cast<cl_uint>(dirs.size()),
                                     .directions = d,
                                     .pdf = out}
            .set(k);
      });
  double cell = (1.0 / (bins.nc * sub)) * (2.0 * kPi / (bins.np * sub));
  std::vector<double> integral(static_cast<size_t>(bins.nc * bins.np), 0.0);
  for (size_t i = 0; i < dirs.size(); ++i) integral[bins.index(dirs[i])] += pdf[i] * cell;
  return integral;
}

std::vector<cl_float4> hemisphere_samples(Probe& probe, bool cosine, size_t n) {
  return probe.run<cl_float4>("probe_hemisphere", n, [&](cl::Kernel& k, const cl::Buffer& out) {
    test::ProbeHemisphereArgs{
        .seed = cl_uint(kSeed), .cosine = cl_int(cosine), .n = static_cast<cl_uint>(n), .out = out}
        .set(k);
  });
}

void check_hemisphere_sampler(bool cosine) {
  Probe probe;
  HemisphereBins bins;
  const size_t n = 1 << 20;
  std::vector<cl_float4> samples = hemisphere_samples(probe, cosine, n);
  std::vector<double> observed(static_cast<size_t>(bins.nc * bins.np), 0.0);
  for (const cl_float4& w : samples) {
    double len = std::sqrt(w.s[0] * w.s[0] + w.s[1] * w.s[1] + w.s[2] * w.s[2]);
    ASSERT_NEAR(len, 1.0, 1e-5);
    ASSERT_GE(w.s[2], 0.0f);
    // The pdf the sampler reports is the pdf of the direction it returned.
    double expected_pdf = cosine ? w.s[2] / kPi : 1.0 / (2.0 * kPi);
    ASSERT_NEAR(w.s[3], expected_pdf, 1e-5);
    observed[bins.index(w)] += 1.0;
  }
  std::vector<double> integral = integrate_hemisphere_pdf(probe, cosine, bins);
  std::vector<double> expected;
  for (double p : integral) expected.push_back(p * n);
  test::ChiSquareResult r = test::chi_square_test(observed, expected);
  EXPECT_GT(r.p_value, kAlpha) << "chi2 = " << r.statistic << " with " << r.degrees_of_freedom
                               << " degrees of freedom";
}

TEST(Sampling, CosineHemisphereChiSquare) {
  check_hemisphere_sampler(true);
}

TEST(Sampling, UniformHemisphereChiSquare) {
  check_hemisphere_sampler(false);
}

// Each pdf integrates to 1 over the hemisphere (midpoint rule on 80 x 160 cells; the cosine pdf's
// integrand is linear in cos(theta), so the rule is exact up to float rounding).
TEST(Sampling, HemispherePdfsIntegrateToOne) {
  Probe probe;
  HemisphereBins bins;
  for (bool cosine : {true, false}) {
    std::vector<double> integral = integrate_hemisphere_pdf(probe, cosine, bins);
    double total = 0.0;
    for (double p : integral) total += p;
    EXPECT_NEAR(total, 1.0, 1e-4) << (cosine ? "cosine" : "uniform");
  }
}

// The test can fail: cosine-weighted samples are rejected as uniform ones, and vice versa.
TEST(Sampling, ChiSquareHasPower) {
  Probe probe;
  HemisphereBins bins;
  const size_t n = 1 << 16;
  for (bool cosine : {true, false}) {
    std::vector<cl_float4> samples = hemisphere_samples(probe, cosine, n);
    std::vector<double> observed(static_cast<size_t>(bins.nc * bins.np), 0.0);
    for (const cl_float4& w : samples) observed[bins.index(w)] += 1.0;
    std::vector<double> expected;
    for (double p : integrate_hemisphere_pdf(probe, !cosine, bins)) expected.push_back(p * n);
    EXPECT_LT(test::chi_square_test(observed, expected).p_value, 1e-12);
  }
}

// Uniform points on a triangle, in barycentric coordinates: uniform in area is uniform over the
// barycentric triangle {b1, b2 >= 0, b1 + b2 <= 1}, since the map to any triangle is affine.
// Bins: a 16 x 16 grid over [0, 1]^2; a bin's probability is the area of its part inside the
// triangle (exact for cells below or above the diagonal, half for cells it cuts) divided by 1/2.
TEST(Sampling, UniformTriangleChiSquare) {
  Probe probe;
  const size_t n = 1 << 20;
  std::vector<cl_float2> samples =
      probe.run<cl_float2>("probe_triangle", n, [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeTriangleArgs{.seed = cl_uint(kSeed), .n = static_cast<cl_uint>(n), .out = out}
            .set(k);
      });
  const int g = 16;
  std::vector<double> observed(g * g, 0.0), expected(g * g, 0.0);
  for (const cl_float2& b : samples) {
    ASSERT_GE(b.s[0], 0.0f);
    ASSERT_GE(b.s[1], 0.0f);
    ASSERT_LE(b.s[0] + b.s[1], 1.0f + 1e-6f);
    int i = std::min(g - 1, static_cast<int>(b.s[0] * g));
    int j = std::min(g - 1, static_cast<int>(b.s[1] * g));
    observed[static_cast<size_t>(i * g + j)] += 1.0;
  }
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < g; ++j) {
      double inside = i + j < g - 1 ? 1.0 : (i + j == g - 1 ? 0.5 : 0.0);
      expected[static_cast<size_t>(i * g + j)] = n * inside / (g * g) / 0.5;
    }
  }
  test::ChiSquareResult r = test::chi_square_test(observed, expected);
  EXPECT_GT(r.p_value, kAlpha) << "chi2 = " << r.statistic << " dof " << r.degrees_of_freedom;
}

// The light-sampling table of a scene with emitters of different areas and radiances: each is
// chosen with probability proportional to its power, and the table is consistent.
// One triangle per emission, each with its own material and a different area.
Scene emitter_scene(const std::vector<glm::vec3>& emission) {
  Scene scene;
  for (size_t i = 0; i < emission.size(); ++i) {
    int m = static_cast<int>(i);
    scene.materials.push_back(SceneMaterial{"m" + std::to_string(m), glm::vec3(0.5f), emission[i]});
    float s = 0.2f + 0.3f * static_cast<float>(m);
    glm::vec3 o(static_cast<float>(m), 0, 0);
    scene.triangles.push_back(Triangle{{o, o + glm::vec3(s, 0, 0), o + glm::vec3(0, s, 0)}, m});
  }
  return scene;
}

// Runs one of the probes that take (seed, n, emitter table, table length, out), with the
// arguments `Args`, over n work-items.
template <typename T, typename Args>
std::vector<T> run_emitter_probe(Probe& probe, const char* kernel, size_t n,
                                 const std::vector<Emitter>& table) {
  cl::Buffer emitters = probe.upload(table);
  return probe.run<T>(kernel, n, [&](cl::Kernel& k, const cl::Buffer& out) {
    Args{.seed = cl_uint(kSeed),
         .n = static_cast<cl_uint>(n),
         .emitters = emitters,
         .n_emitters = static_cast<cl_int>(table.size()),
         .out = out}
        .set(k);
  });
}

TEST(Sampling, EmitterSelectionProportionalToPowerChiSquare) {
  std::vector<glm::vec3> emission;
  for (float r : {1.0f, 5.0f, 0.5f, 20.0f, 2.0f, 0.0f}) emission.emplace_back(r, r * 0.5f, r);
  Scene scene = emitter_scene(emission);
  std::vector<ShadingTriangle> tris = shading_triangles(scene);
  std::vector<Emitter> table = build_emitter_table(scene, tris);
  ASSERT_EQ(table.size(), 5u);  // the material with zero emission is not a light
  double total_power = 0.0, total_pdf = 0.0;
  std::vector<double> power;
  for (const Emitter& e : table) {
    const SceneMaterial& m =
        scene.materials[static_cast<size_t>(scene.triangles[e.triangle].material)];
    power.push_back(scene.triangles[e.triangle].area() *
                    (0.2126 * m.emission.x + 0.7152 * m.emission.y + 0.0722 * m.emission.z));
    total_power += power.back();
    total_pdf += e.pdf_select;
    EXPECT_NEAR(tris[e.triangle].light_pdf_area, e.pdf_select / e.area, 1e-6f);
  }
  EXPECT_NEAR(total_pdf, 1.0, 1e-6);
  EXPECT_EQ(table.back().cdf, 1.0f);
  for (size_t i = 0; i < table.size(); ++i) {
    EXPECT_NEAR(table[i].pdf_select, power[i] / total_power, 1e-6);
    if (i > 0) {
      EXPECT_GT(table[i].cdf, table[i - 1].cdf);
    }
  }

  Probe probe;
  const size_t n = 1 << 20;
  std::vector<cl_int> picks =
      run_emitter_probe<cl_int, test::ProbeEmitterArgs>(probe, "probe_emitter", n, table);
  std::vector<double> observed(table.size(), 0.0), expected;
  for (cl_int p : picks) {
    ASSERT_GE(p, 0);
    ASSERT_LT(p, static_cast<cl_int>(table.size()));
    observed[static_cast<size_t>(p)] += 1.0;
  }
  for (const Emitter& e : table) expected.push_back(e.pdf_select * n);
  test::ChiSquareResult r = test::chi_square_test(observed, expected);
  EXPECT_GT(r.p_value, kAlpha) << "chi2 = " << r.statistic << " dof " << r.degrees_of_freedom;
}

// Light sampling draws the point on the chosen emitter from what remains of the choosing number
// within the emitter's cdf step (emitter_remainder). That remainder must be uniform on [0, 1)
// whichever emitter was chosen, or the points would crowd on some part of each light. Joint
// chi-square over (emitter, remainder in 16 equal bins) against pdf_select / 16 each, 2^20
// numbers; and every remainder within [0, 1).
TEST(Sampling, EmitterRemainderUniformPerEmitterChiSquare) {
  std::vector<glm::vec3> emission;
  for (float r : {1.0f, 5.0f, 0.5f, 20.0f, 2.0f}) emission.emplace_back(r, r * 0.5f, r);
  Scene scene = emitter_scene(emission);
  std::vector<ShadingTriangle> tris = shading_triangles(scene);
  std::vector<Emitter> table = build_emitter_table(scene, tris);
  ASSERT_EQ(table.size(), 5u);
  Probe probe;
  const size_t n = 1 << 20;
  const size_t bins = 16;
  std::vector<cl_float2> picks = run_emitter_probe<cl_float2, test::ProbeEmitterRemainderArgs>(
      probe, "probe_emitter_remainder", n, table);
  std::vector<double> observed(table.size() * bins, 0.0), expected;
  for (const cl_float2& p : picks) {
    const int e = static_cast<int>(p.s[0]);
    ASSERT_GE(e, 0);
    ASSERT_LT(e, static_cast<int>(table.size()));
    ASSERT_GE(p.s[1], 0.0f);
    ASSERT_LT(p.s[1], 1.0f);
    observed[static_cast<size_t>(e) * bins + static_cast<size_t>(p.s[1] * float(bins))] += 1.0;
  }
  for (const Emitter& e : table) {
    for (size_t b = 0; b < bins; ++b) expected.push_back(e.pdf_select * n / double(bins));
  }
  test::ChiSquareResult r = test::chi_square_test(observed, expected);
  EXPECT_GT(r.p_value, kAlpha) << "chi2 = " << r.statistic << " dof " << r.degrees_of_freedom;
}

// The CPU shade kernel runs the sampling routines 8 paths at a time (kernels/lanes.h). The
// chi-square tests above check the one-path routines; this checks that the 8-lane ones return
// exactly the same bits for the same random numbers, over 2^20 samples, with a 5-light table like
// the test above's (a length that is not a power of two, so the lanes' binary searches end at
// different steps).
TEST(Sampling, EightLaneRoutinesMatchTheOnePathRoutines) {
  std::vector<glm::vec3> emission;
  for (int m = 0; m < 5; ++m) emission.emplace_back(1.0f + 3.0f * static_cast<float>(m));
  Scene scene = emitter_scene(emission);
  std::vector<ShadingTriangle> tris = shading_triangles(scene);
  std::vector<Emitter> table = build_emitter_table(scene, tris);
  ASSERT_EQ(table.size(), 5u);
  Probe probe("-DSWELL_SHADE_LANES=8");
  const size_t work_items = (1 << 20) / 8;
  cl::Buffer emitters = probe.upload(table);
  std::vector<cl_int> bad =
      probe.run<cl_int>("probe_lanes_match", work_items, [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeLanesMatchArgs{.seed = cl_uint(kSeed),
                                  .n = static_cast<cl_uint>(work_items),
                                  .emitters = emitters,
                                  .n_emitters = static_cast<cl_int>(table.size()),
                                  .mismatches = out}
            .set(k);
      });
  size_t mismatches = 0;
  for (cl_int b : bad) mismatches += static_cast<size_t>(b);
  EXPECT_EQ(mismatches, 0u);
}

// ray_may_find_emission (kernels/path_vertex.h) decides that a path's last ray finds no light,
// and the path ends without tracing it: it may let a dark ray through, but must never stop a
// ray towards a light. Rays from a floor and the air above it towards points of the lights
// (vertices, edges and insides) must all pass; random rays that a double-precision slab test
// finds clear of the lights' box by 1e-3 of the scene's size must all fail; and width 8 must
// agree with width 1 on every ray. Three scenes: a flat axis-aligned quad light (its box has no
// thickness), the same 1000 units from the origin, and a small tilted triangle.
TEST(Sampling, EmissionBoxTestNeverStopsARayTowardsALight) {
  struct Case {
    const char* name;
    glm::vec3 offset;
    std::vector<std::array<glm::vec3, 3>> lights;
  };
  const glm::vec3 a(-0.25f, 2.0f, -0.25f), b(0.25f, 2.0f, -0.25f), c(0.25f, 2.0f, 0.25f),
      d(-0.25f, 2.0f, 0.25f);
  const std::vector<Case> cases = {
      {"flat quad", glm::vec3(0.0f), {{a, b, c}, {a, c, d}}},
      {"flat quad far away", glm::vec3(1000.0f, 0.0f, -1000.0f), {{a, b, c}, {a, c, d}}},
      {"small tilted triangle",
       glm::vec3(0.0f),
       {{glm::vec3(0.3f, 1.0f, 0.2f), glm::vec3(0.31f, 1.004f, 0.2f),
         glm::vec3(0.3f, 1.007f, 0.209f)}}}};
  Probe probe("-DSWELL_SHADE_LANES=8");
  const size_t n = 1 << 16;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (const Case& k : cases) {
    Scene scene;
    scene.materials.push_back(SceneMaterial{"floor", glm::vec3(0.5f)});
    scene.materials.push_back(SceneMaterial{"light", glm::vec3(0.5f), glm::vec3(4.0f)});
    const glm::vec3 f0(-5.0f, 0.0f, -5.0f), f1(5.0f, 0.0f, -5.0f), f2(5.0f, 0.0f, 5.0f),
        f3(-5.0f, 0.0f, 5.0f);
    scene.triangles.push_back(Triangle{{f0 + k.offset, f1 + k.offset, f2 + k.offset}, 0});
    scene.triangles.push_back(Triangle{{f0 + k.offset, f2 + k.offset, f3 + k.offset}, 0});
    for (const auto& l : k.lights) {
      scene.triangles.push_back(Triangle{{l[0] + k.offset, l[1] + k.offset, l[2] + k.offset}, 1});
    }
    std::vector<ShadingTriangle> tris = shading_triangles(scene);
    std::vector<Emitter> table = build_emitter_table(scene, tris);
    Bounds box = emission_bounds(scene, table);
    ASSERT_FALSE(box.empty()) << k.name;
    FrameConstants fc{};
    fc.has_emission = 1;
    for (int axis = 0; axis < 3; ++axis) {
      fc.emission_lo[axis] = box.lo[axis];
      fc.emission_hi[axis] = box.hi[axis];
    }
    // Half the rays aim at the lights, half go anywhere.
    std::vector<cl_float4> origins(n), directions(n);
    std::vector<bool> aimed(n);
    for (size_t i = 0; i < n; ++i) {
      glm::vec3 o = k.offset + glm::vec3(10.0f * unit(rng) - 5.0f, 0.0f, 10.0f * unit(rng) - 5.0f);
      if (i % 3 != 0) o.y = 3.0f * unit(rng);  // a third start on the floor itself
      glm::vec3 dir;
      aimed[i] = i % 2 == 0;
      if (aimed[i]) {
        const auto& l = k.lights[(i / 2) % k.lights.size()];
        float b1 = unit(rng), b2 = unit(rng);
        if (b1 + b2 > 1.0f) b1 = 1.0f - b1, b2 = 1.0f - b2;
        switch ((i / 2) % 4) {
          case 0:
            b1 = (i / 8) % 3 == 1 ? 1.0f : 0.0f, b2 = (i / 8) % 3 == 2 ? 1.0f : 0.0f;
            break;
          case 1:
            b2 = 0.0f;
            break;  // the edge v0 v1
          case 2:
            b2 = 1.0f - b1;
            break;  // the edge v1 v2
          default:
            break;  // inside
        }
        glm::vec3 target =
            (1.0f - b1 - b2) * (l[0] + k.offset) + b1 * (l[1] + k.offset) + b2 * (l[2] + k.offset);
        dir = glm::normalize(target - o);
      } else {
        float z = 2.0f * unit(rng) - 1.0f, phi = 2.0f * static_cast<float>(kPi) * unit(rng);
        float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        dir = glm::vec3(r * std::cos(phi), z, r * std::sin(phi));
      }
      origins[i] = {{o.x, o.y, o.z, 0.0f}};
      directions[i] = {{dir.x, dir.y, dir.z, 0.0f}};
    }
    cl::Buffer o_buffer = probe.upload(origins), d_buffer = probe.upload(directions);
    // The probe over every ray with these frame constants: n work-items, of which the first
    // n / 8 test 8 rays each and the others nothing.
    auto test_rays = [&](const FrameConstants& constants) {
      cl::Buffer fc_buffer = probe.upload(std::vector<FrameConstants>{constants});
      return probe.run<cl_int>("probe_emission_box", n, [&](cl::Kernel& kk, const cl::Buffer& out) {
        test::ProbeEmissionBoxArgs{.fc = fc_buffer,
                                   .n = static_cast<cl_uint>(n),
                                   .origins = o_buffer,
                                   .directions = d_buffer,
                                   .out = out}
            .set(kk);
      });
    };
    std::vector<cl_int> out = test_rays(fc);
    // The lights' box without its padding, grown by 1e-3 of the scene's size, in double.
    Bounds all = scene.bounds();
    double margin = 1e-3 * glm::length(glm::dvec3(all.extent()));
    glm::dvec3 lo = glm::dvec3(box.lo) - margin, hi = glm::dvec3(box.hi) + margin;
    size_t stopped_aimed = 0, wide_differs = 0, clear = 0, clear_passed = 0;
    for (size_t i = 0; i < n; ++i) {
      bool one = (out[i] & 1) != 0, wide = (out[i] & 2) != 0;
      wide_differs += one != wide ? 1 : 0;
      if (aimed[i]) {
        stopped_aimed += one ? 0 : 1;
        continue;
      }
      glm::dvec3 o(origins[i].s[0], origins[i].s[1], origins[i].s[2]);
      glm::dvec3 dir(directions[i].s[0], directions[i].s[1], directions[i].s[2]);
      double t_near = 0.0, t_far = std::numeric_limits<double>::infinity();
      for (int axis = 0; axis < 3; ++axis) {
        double t0 = (lo[axis] - o[axis]) / dir[axis], t1 = (hi[axis] - o[axis]) / dir[axis];
        t_near = std::max(t_near, std::min(t0, t1));
        t_far = std::min(t_far, std::max(t0, t1));
      }
      if (t_near > t_far) {
        ++clear;
        clear_passed += one ? 1 : 0;
      }
    }
    EXPECT_EQ(stopped_aimed, 0u) << k.name;
    EXPECT_EQ(wide_differs, 0u) << k.name;
    EXPECT_EQ(clear_passed, 0u) << k.name;
    EXPECT_GT(clear, n / 4) << k.name;  // the rays that must fail are most of the random ones
    // Without emission nothing passes.
    fc.has_emission = 0;
    std::vector<cl_int> dark = test_rays(fc);
    EXPECT_EQ(std::count(dark.begin(), dark.end(), 0), static_cast<std::ptrdiff_t>(n)) << k.name;
  }
}

// Solid-angle light sampling (kernels/triangle_light.h, Arvo 1995). Directions towards a triangle
// in the plane z = 0 are binned by where they cross it, in the barycentric cells of
// UniformTriangleChiSquare; a cell's expected share is its solid angle over the triangle's, both
// by the formula of Van Oosterom and Strackee (1983) in double precision:
// tan(Omega / 2) = |a . (b x c)| / (|a||b||c| + (a . b)|c| + (a . c)|b| + (b . c)|a|).
double solid_angle(const glm::dvec3& x, const glm::dvec3& p0, const glm::dvec3& p1,
                   const glm::dvec3& p2) {
  glm::dvec3 a = p0 - x, b = p1 - x, c = p2 - x;
  double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
  double num = std::abs(glm::dot(a, glm::cross(b, c)));
  double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
  return 2.0 * std::atan2(num, den);
}

struct SphericalCase {
  glm::vec3 x;                // where the light is seen from
  bool area_density_differs;  // near enough that area sampling's density is far from uniform
};

void spherical_triangle_chi_square(const SphericalCase& c) {
  const glm::dvec3 v0(0, 0, 0), v1(1, 0, 0), v2(0.3, 0.9, 0);
  const glm::dvec3 x(c.x);
  Probe probe;
  const size_t n = 1 << 20;
  auto f4 = [](glm::dvec3 v) { return cl_float4{{float(v.x), float(v.y), float(v.z), 0.0f}}; };
  std::vector<cl_float4> samples = probe.run<cl_float4>(
      "probe_spherical_triangle", n, [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeSphericalTriangleArgs{.seed = cl_uint(kSeed),
                                         .n = static_cast<cl_uint>(n),
                                         .x = f4(x),
                                         .v0 = f4(v0),
                                         .v1 = f4(v1),
                                         .v2 = f4(v2),
                                         .out = out}
            .set(k);
      });
  const double omega = solid_angle(x, v0, v1, v2);
  EXPECT_NEAR(samples[0].s[3], omega, 1e-4 * omega);
  const int g = 12;
  std::vector<double> observed(g * g, 0.0), by_angle(g * g, 0.0), by_area(g * g, 0.0);
  const glm::dvec3 e1 = v1 - v0, e2 = v2 - v0;
  size_t off_triangle = 0;
  for (const cl_float4& s : samples) {
    glm::dvec3 w(s.s[0], s.s[1], s.s[2]);
    glm::dvec3 p = x + w * (-x.z / w.z);  // where w crosses z = 0
    // Barycentrics (b1, b2) of p: solve p - v0 = b1 e1 + b2 e2 in the plane.
    double det = e1.x * e2.y - e1.y * e2.x;
    double b1 = ((p.x - v0.x) * e2.y - (p.y - v0.y) * e2.x) / det;
    double b2 = (e1.x * (p.y - v0.y) - e1.y * (p.x - v0.x)) / det;
    if (b1 < -1e-4 || b2 < -1e-4 || b1 + b2 > 1.0 + 1e-4) {
      ++off_triangle;
      continue;
    }
    int i = std::clamp(static_cast<int>(b1 * g), 0, g - 1);
    int j = std::clamp(static_cast<int>(b2 * g), 0, g - 1);
    if (i + j > g - 1) j = g - 1 - i;  // rounding across the diagonal
    observed[static_cast<size_t>(i * g + j)] += 1.0;
  }
  EXPECT_EQ(off_triangle, 0u);
  auto at = [&](double b1, double b2) { return v0 + b1 * e1 + b2 * e2; };
  for (int i = 0; i < g; ++i) {
    for (int j = 0; i + j < g; ++j) {
      double a = double(i) / g, b = double(j) / g, d = 1.0 / g;
      // The cell's lower triangle, and its upper one unless it lies on the diagonal.
      double cell = solid_angle(x, at(a, b), at(a + d, b), at(a, b + d));
      double area = 1.0;
      if (i + j < g - 1) {
        cell += solid_angle(x, at(a + d, b), at(a + d, b + d), at(a, b + d));
        area = 2.0;
      }
      by_angle[static_cast<size_t>(i * g + j)] = n * cell / omega;
      by_area[static_cast<size_t>(i * g + j)] = n * area / (g * g);
    }
  }
  test::ChiSquareResult r = test::chi_square_test(observed, by_angle);
  EXPECT_GT(r.p_value, kAlpha) << "chi2 = " << r.statistic << " dof " << r.degrees_of_freedom;
  // The test has the power to tell solid angle from area where the two differ.
  if (c.area_density_differs) {
    EXPECT_LT(test::chi_square_test(observed, by_area).p_value, kAlpha);
  }
}

TEST(Sampling, SphericalTriangleChiSquareNearTheLight) {
  spherical_triangle_chi_square({glm::vec3(0.8f, 0.6f, 0.08f), true});
}

TEST(Sampling, SphericalTriangleChiSquareAtAGrazingAngle) {
  spherical_triangle_chi_square({glm::vec3(-0.6f, 0.2f, 0.25f), true});
}

TEST(Sampling, SphericalTriangleChiSquareFarAway) {
  spherical_triangle_chi_square({glm::vec3(0.4f, 0.3f, 3.0f), false});
}

TEST(Sampling, EightLaneSphericalTriangleMatchesTheOnePathRoutine) {
  Probe probe("-DSWELL_SHADE_LANES=8");
  const size_t work_items = (1 << 18) / 8;
  std::vector<cl_int> bad = probe.run<cl_int>(
      "probe_spherical_lanes_match", work_items, [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeSphericalLanesMatchArgs{.seed = cl_uint(kSeed),
                                           .n = static_cast<cl_uint>(work_items),
                                           .v0 = cl_float4{{-0.3f, -0.2f, 0.5f, 0.0f}},
                                           .v1 = cl_float4{{0.6f, -0.1f, 0.55f, 0.0f}},
                                           .v2 = cl_float4{{0.1f, 0.7f, 0.45f, 0.0f}},
                                           .mismatches = out}
            .set(k);
      });
  size_t mismatches = 0;
  for (cl_int b : bad) mismatches += static_cast<size_t>(b);
  EXPECT_EQ(mismatches, 0u);
}

// The random numbers themselves: uniform on [0, 1) in 64 bins, for one dimension across pixels
// and for many dimensions of one path.
TEST(Sampling, RandomNumbersUniformChiSquare) {
  Probe probe;
  const size_t n = 1 << 20;
  std::vector<cl_float4> samples = hemisphere_samples(probe, false, n);
  // The uniform sampler's z is the first random number of the bounce, unchanged.
  std::vector<double> observed(64, 0.0), expected(64, n / 64.0);
  for (const cl_float4& w : samples) observed[std::min(63, static_cast<int>(w.s[2] * 64))] += 1.0;
  test::ChiSquareResult r = test::chi_square_test(observed, expected);
  EXPECT_GT(r.p_value, kAlpha) << "chi2 = " << r.statistic;
}

TEST(Sampling, OrthonormalBasisIsOrthonormal) {
  Probe probe;
  std::mt19937 rng(5);
  std::vector<cl_float4> normals;
  for (int i = 0; i < 10000; ++i) {
    glm::vec3 n = test::random_direction(rng);
    normals.push_back(cl_float4{{n.x, n.y, n.z, 0.0f}});
  }
  // The branch of Duff et al.'s construction, and the poles.
  for (float z : {1.0f, -1.0f, -0.99999f, 0.99999f}) {
    glm::vec3 n = glm::normalize(glm::vec3(std::sqrt(1 - z * z), 0.0f, z));
    normals.push_back(cl_float4{{n.x, n.y, n.z, 0.0f}});
  }
  cl::Buffer nb = probe.upload(normals);
  cl::Buffer bb(test::default_device().context, CL_MEM_WRITE_ONLY,
                normals.size() * sizeof(cl_float4));
  std::vector<cl_float4> t = probe.run<cl_float4>(
      "probe_basis", normals.size(), [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeBasisArgs{
            .n = static_cast<cl_uint>(normals.size()), .normals = nb, .t_out = out, .b_out = bb}
            .set(k);
      });
  std::vector<cl_float4> b(normals.size());
  test::default_device().queue.enqueueReadBuffer(bb, CL_TRUE, 0, b.size() * sizeof(cl_float4),
                                                 b.data());
  for (size_t i = 0; i < normals.size(); ++i) {
    glm::vec3 n(normals[i].s[0], normals[i].s[1], normals[i].s[2]);
    glm::vec3 tv(t[i].s[0], t[i].s[1], t[i].s[2]), bv(b[i].s[0], b[i].s[1], b[i].s[2]);
    ASSERT_NEAR(glm::length(tv), 1.0f, 1e-4f) << i;
    ASSERT_NEAR(glm::length(bv), 1.0f, 1e-4f) << i;
    ASSERT_NEAR(glm::dot(tv, bv), 0.0f, 1e-4f) << i;
    ASSERT_NEAR(glm::dot(tv, n), 0.0f, 1e-4f) << i;
    ASSERT_NEAR(glm::dot(bv, n), 0.0f, 1e-4f) << i;
  }
}

}  // namespace
}  // namespace swell

// The material lobes of kernels/bsdf.h and kernels/microfacet.h, run on the OpenCL device through
// tests/kernels/bsdf_probe.cl: each sampling routine against its pdf (chi-square), the pdfs
// integrating to one, GGX reciprocity, sampled weight = f cos / pdf, and the GGX albedo.
//
// Significance: each chi-square test rejects at alpha = 1e-3, with fixed seeds; expected counts
// are the device pdf integrated over each bin by the midpoint rule on a fine sub-grid, and the
// samples a routine gives up on (a direction under the horizon) have their own bin, whose
// expectation is one minus the pdf's integral.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "render/device_scene.h"
#include "support/chi_square.h"
#include "support/probe.h"

namespace swell {
namespace {

constexpr double kAlpha = 1e-3;
constexpr uint32_t kSeed = 20261216;
constexpr double kPi = std::numbers::pi;

test::Probe& probe() {
  static test::Probe p("", "kernels/bsdf_probe.cl");
  return p;
}

SceneMaterial glossy(float roughness, glm::vec3 diffuse = glm::vec3(0.0f)) {
  SceneMaterial m{"glossy", diffuse};
  m.glossy = glm::vec3(1.0f);
  m.roughness = roughness;
  return m;
}

SceneMaterial glass(float ior, float roughness) {
  SceneMaterial m{"glass", glm::vec3(0.0f)};
  m.glass = glm::vec3(1.0f);
  m.ior = ior;
  m.glass_roughness = roughness;
  return m;
}

// A metallic-roughness material (kernels/metallic_roughness.h).
SceneMaterial metallic_roughness(glm::vec3 base, float metallic, float roughness, float ior = 1.5f,
                                 float transmission = 0.0f) {
  SceneMaterial m{"metallic_roughness", base};
  m.metallic_roughness = true;
  m.metallic = metallic;
  m.roughness = roughness;
  m.ior = ior;
  m.transmission = transmission;
  return m;
}

// The same as a closed volume (KHR_materials_volume, thickness > 0): its transmission refracts.
SceneMaterial volume(glm::vec3 base, float metallic, float roughness, float ior,
                     float transmission) {
  SceneMaterial m = metallic_roughness(base, metallic, roughness, ior, transmission);
  m.thickness = 1.0f;
  return m;
}

cl_float4 direction_at(double cos_theta, double phi = 0.3) {
  double s = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  return cl_float4{{static_cast<float>(s * std::cos(phi)), static_cast<float>(s * std::sin(phi)),
                    static_cast<float>(cos_theta), 0.0f}};
}

struct Sample {
  glm::vec3 wi, weight;
  float pdf;
  bool ok;
};

std::vector<Sample> sample(const SceneMaterial& m, bool front, cl_float4 wo, size_t n,
                           Sampling sampling = Sampling::bsdf) {
  ::Material d = device_material(m);
  cl::Buffer mb = probe().upload(std::vector<::Material>{d});
  std::vector<cl_float8> raw =
      probe().run<cl_float8>("probe_bsdf_sample", n, [&](cl::Kernel& k, const cl::Buffer& out) {
        test::ProbeBsdfSampleArgs{.seed = cl_uint(kSeed),
                                  .n = static_cast<cl_uint>(n),
                                  .material = mb,
                                  .front = cl_int(front),
                                  .wo = wo,
                                  .sampling = static_cast<cl_int>(sampling),
                                  .out = out}
            .set(k);
      });
  std::vector<Sample> out;
  for (const cl_float8& r : raw) {
    out.push_back({{r.s[0], r.s[1], r.s[2]}, {r.s[4], r.s[5], r.s[6]}, r.s[3], r.s[7] > 0.5f});
  }
  return out;
}

// f (xyz) and pdf (w) at each direction.
std::vector<cl_float4> eval(const SceneMaterial& m, bool front, cl_float4 wo,
                            const std::vector<cl_float4>& dirs,
                            Sampling sampling = Sampling::bsdf) {
  ::Material d = device_material(m);
  cl::Buffer mb = probe().upload(std::vector<::Material>{d});
  cl::Buffer db = probe().upload(dirs);
  return probe().run<cl_float4>("probe_bsdf_eval", dirs.size(),
                                [&](cl::Kernel& k, const cl::Buffer& out) {
                                  test::ProbeBsdfEvalArgs{.n = static_cast<cl_uint>(dirs.size()),
                                                          .material = mb,
                                                          .front = cl_int(front),
                                                          .wo = wo,
                                                          .sampling = static_cast<cl_int>(sampling),
                                                          .directions = db,
                                                          .out = out}
                                      .set(k);
                                });
}

// Bins of the sphere (or the upper hemisphere): cos(theta) in [lo, 1] by nc, phi by np, and one
// more bin for the samples that gave no direction.
struct SphereBins {
  double lo = 0.0;
  int nc = 16, np = 32;
  int count() const { return nc * np + 1; }
  int failed() const { return nc * np; }
  int index(const glm::vec3& w) const {
    double phi = std::atan2(w.y, w.x);
    if (phi < 0.0) phi += 2.0 * kPi;
    int ic = std::clamp(static_cast<int>((w.z - lo) / (1.0 - lo) * nc), 0, nc - 1);
    int ip = std::min(np - 1, static_cast<int>(phi / (2.0 * kPi) * np));
    return ic * np + ip;
  }
};

// The integral of the device pdf over each bin (midpoint rule, sub_c x sub_p cells per bin in
// cos(theta) and phi), and in the failure bin one minus the total. Rough glass needs a fine
// sub-grid in cos(theta): its transmission ends in a step where the microfacet normals reach
// the horizon (GGX's D is not zero there), and the midpoint rule is only first-order at a step.
std::vector<double> bin_probabilities(const SceneMaterial& m, bool front, cl_float4 wo,
                                      const SphereBins& bins, int sub_c, int sub_p) {
  std::vector<cl_float4> dirs;
  const int nc = bins.nc * sub_c, np = bins.np * sub_p;
  const double dc = (1.0 - bins.lo) / nc, dphi = 2.0 * kPi / np;
  for (int ic = 0; ic < nc; ++ic) {
    for (int ip = 0; ip < np; ++ip)
      dirs.push_back(direction_at(bins.lo + (ic + 0.5) * dc, (ip + 0.5) * dphi));
  }
  std::vector<cl_float4> f = eval(m, front, wo, dirs);
  std::vector<double> p(static_cast<size_t>(bins.count()), 0.0);
  double total = 0.0;
  for (size_t i = 0; i < dirs.size(); ++i) {
    glm::vec3 w(dirs[i].s[0], dirs[i].s[1], dirs[i].s[2]);
    double cell = f[i].s[3] * dc * dphi;
    p[static_cast<size_t>(bins.index(w))] += cell;
    total += cell;
  }
  p[static_cast<size_t>(bins.failed())] = std::max(0.0, 1.0 - total);
  return p;
}

void check_chi_square(const SceneMaterial& m, bool front, double cos_o, const SphereBins& bins,
                      const std::string& what, int sub_c = 12) {
  const size_t n = 1 << 20;
  cl_float4 wo = direction_at(cos_o, 1.1);
  std::vector<Sample> samples = sample(m, front, wo, n);
  std::vector<double> observed(static_cast<size_t>(bins.count()), 0.0);
  for (const Sample& s : samples) {
    observed[static_cast<size_t>(s.ok ? bins.index(s.wi) : bins.failed())] += 1.0;
  }
  std::vector<double> expected;
  for (double p : bin_probabilities(m, front, wo, bins, sub_c, 12)) expected.push_back(p * n);
  test::ChiSquareResult r = test::chi_square_test(observed, expected);
  EXPECT_GT(r.p_value, kAlpha) << what << ": chi2 = " << r.statistic << " with "
                               << r.degrees_of_freedom << " degrees of freedom";
}

// Visible-normal sampling of GGX, alone and mixed with a diffuse lobe (the lobe choice and the
// one-sample mixture pdf), at a steep, a middle and a grazing view.
TEST(Bsdf, GgxVisibleNormalSamplingChiSquare) {
  SphereBins upper;
  check_chi_square(glossy(0.5f), true, 0.8, upper, "roughness 0.5, cos 0.8");
  check_chi_square(glossy(0.8f), true, 0.3, upper, "roughness 0.8, cos 0.3");
  check_chi_square(glossy(0.35f), true, 0.95, upper, "roughness 0.35, cos 0.95");
  check_chi_square(glossy(0.6f), true, 0.15, upper, "roughness 0.6, cos 0.15");
  check_chi_square(glossy(0.5f, glm::vec3(0.6f)), true, 0.6, upper, "diffuse 0.6 + glossy 0.5");
}

// Rough glass: a visible normal, then reflection or refraction by Fresnel, entering and leaving
// (leaving at this angle includes total internal reflection for part of the normals).
TEST(Bsdf, RoughGlassChiSquare) {
  SphereBins sphere;
  sphere.lo = -1.0;
  sphere.nc = 32;
  check_chi_square(glass(1.5f, 0.5f), true, 0.7, sphere, "entering, roughness 0.5", 128);
  check_chi_square(glass(1.5f, 0.5f), false, 0.7, sphere, "leaving, roughness 0.5", 128);
  check_chi_square(glass(1.33f, 0.8f), true, 0.3, sphere, "entering, roughness 0.8", 128);
}

// The test can fail: samples of one roughness are rejected against the pdf of another.
TEST(Bsdf, ChiSquareHasPower) {
  const size_t n = 1 << 18;
  SphereBins upper;
  cl_float4 wo = direction_at(0.8, 1.1);
  std::vector<Sample> samples = sample(glossy(0.5f), true, wo, n);
  std::vector<double> observed(static_cast<size_t>(upper.count()), 0.0);
  for (const Sample& s : samples) {
    observed[static_cast<size_t>(s.ok ? upper.index(s.wi) : upper.failed())] += 1.0;
  }
  std::vector<double> expected;
  for (double p : bin_probabilities(glossy(0.6f), true, wo, upper, 12, 12))
    expected.push_back(p * n);
  EXPECT_LT(test::chi_square_test(observed, expected).p_value, 1e-9);
}

// Exact Fresnel reflectance of a smooth dielectric (independent of the device's formula:
// written with the angles, Hecht's form).
double fresnel(double cos_i, double eta) {
  double sin_i = std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i));
  double sin_t = sin_i / eta;
  if (sin_t >= 1.0) return 1.0;
  double ti = std::acos(cos_i), tt = std::asin(sin_t);
  if (ti == 0.0) return std::pow((eta - 1.0) / (eta + 1.0), 2.0);
  double rs = std::sin(ti - tt) / std::sin(ti + tt), rp = std::tan(ti - tt) / std::tan(ti + tt);
  return 0.5 * (rs * rs + rp * rp);
}

// Smooth glass: reflection is chosen with probability F (chi-square on the two outcomes), the
// directions are the mirror direction and Snell's, and the weight is the colour (F cancels).
TEST(Bsdf, SmoothGlassChoosesByFresnelChiSquare) {
  const size_t n = 1 << 18;
  for (bool front : {true, false}) {
    for (double cos_o : {0.95, 0.6, 0.2}) {
      const double ior = 1.5, eta = front ? ior : 1.0 / ior;
      cl_float4 wo = direction_at(cos_o, 0.7);
      std::vector<Sample> samples = sample(glass(static_cast<float>(ior), 0.0f), front, wo, n);
      std::vector<double> observed(2, 0.0);
      glm::vec3 o(wo.s[0], wo.s[1], wo.s[2]);
      for (const Sample& s : samples) {
        ASSERT_TRUE(s.ok);
        ASSERT_EQ(s.pdf, 0.0f);  // a delta lobe
        ASSERT_NEAR(s.weight.x, 1.0f, 1e-6f);
        ASSERT_NEAR(glm::length(s.wi), 1.0f, 1e-5f);
        if (s.wi.z > 0.0f) {
          observed[0] += 1.0;
          ASSERT_NEAR(s.wi.x, -o.x, 1e-6f);
          ASSERT_NEAR(s.wi.y, -o.y, 1e-6f);
          ASSERT_NEAR(s.wi.z, o.z, 1e-6f);
        } else {
          observed[1] += 1.0;
          // Snell: sin_t = sin_i / eta, in the plane of incidence, on the far side.
          ASSERT_NEAR(s.wi.x, -o.x / eta, 1e-5);
          ASSERT_NEAR(s.wi.y, -o.y / eta, 1e-5);
        }
      }
      double f = fresnel(cos_o, eta);
      std::vector<double> expected = {f * n, (1.0 - f) * n};
      if (f >= 1.0) {
        EXPECT_EQ(observed[1], 0.0) << "total internal reflection";
        continue;
      }
      test::ChiSquareResult r = test::chi_square_test(observed, expected, 5.0);
      EXPECT_GT(r.p_value, kAlpha) << (front ? "entering" : "leaving") << " cos " << cos_o
                                   << ": reflected " << observed[0] << ", expected " << f * n;
    }
  }
}

// D(m) cos(theta_m) and the visible-normal density D_wo(m) each integrate to one over the
// hemisphere of normals (Heitz 2014, eqs. 4 and 13). Midpoint rule in theta, dense near the pole
// where D peaks.
TEST(Bsdf, GgxDistributionsIntegrateToOne) {
  for (float alpha : {0.1f, 0.3f, 0.7f}) {
    for (double cos_o : {0.95, 0.5, 0.17}) {
      const int nt = 1500, np = 96;
      std::vector<cl_float4> normals;
      std::vector<double> weights;  // sin(theta) dtheta dphi
      for (int it = 0; it < nt; ++it) {
        double t = (it + 0.5) / nt * (kPi / 2);
        for (int ip = 0; ip < np; ++ip) {
          cl_float4 m = direction_at(std::cos(t), (ip + 0.5) / np * 2 * kPi);
          m.s[3] = alpha;
          normals.push_back(m);
          weights.push_back(std::sin(t) * (kPi / 2 / nt) * (2 * kPi / np));
        }
      }
      cl::Buffer nb = probe().upload(normals);
      std::vector<cl_float2> d = probe().run<cl_float2>(
          "probe_ggx", normals.size(), [&](cl::Kernel& k, const cl::Buffer& out) {
            test::ProbeGgxArgs{.n = static_cast<cl_uint>(normals.size()),
                               .wo = direction_at(cos_o),
                               .normals = nb,
                               .out = out}
                .set(k);
          });
      double projected = 0.0, visible = 0.0;
      for (size_t i = 0; i < d.size(); ++i) {
        projected += d[i].s[1] * normals[i].s[2] * weights[i];
        visible += d[i].s[0] * weights[i];
      }
      EXPECT_NEAR(projected, 1.0, 2e-3) << "alpha " << alpha;
      EXPECT_NEAR(visible, 1.0, 2e-3) << "alpha " << alpha << ", cos " << cos_o;
    }
  }
}

glm::vec3 random_upper(std::mt19937& rng) {
  glm::vec3 w = test::random_direction(rng);
  w.z = std::fabs(w.z);
  return w;
}

// GGX reflection is reciprocal, f(wo, wi) = f(wi, wo), alone and beside a diffuse lobe.
TEST(Bsdf, GgxIsReciprocal) {
  std::mt19937 rng(7);
  std::vector<glm::vec3> a, b;
  for (int i = 0; i < 4096; ++i) {
    a.push_back(random_upper(rng));
    b.push_back(random_upper(rng));
  }
  for (const SceneMaterial& m : {glossy(0.4f), glossy(0.9f, glm::vec3(0.3f))}) {
    for (size_t i = 0; i < a.size(); ++i) {
      cl_float4 wo{{a[i].x, a[i].y, a[i].z, 0.0f}}, wi{{b[i].x, b[i].y, b[i].z, 0.0f}};
      float f1 = eval(m, true, wo, {wi})[0].s[0];
      float f2 = eval(m, true, wi, {wo})[0].s[0];
      ASSERT_NEAR(f1, f2, 1e-4f * std::max(1.0f, f1)) << i;
      if (i == 256) break;  // each call is a launch; 257 pairs per material are plenty
    }
  }
}

// The weight bsdf_sample returns is f cos / pdf at the direction it returned, and the pdf is
// bsdf_eval's: for GGX alone, mixed with diffuse, rough glass, and GGX sampled by the cosine.
TEST(Bsdf, SampledWeightIsEvalOverPdf) {
  struct Case {
    SceneMaterial m;
    bool front;
    Sampling sampling;
  };
  for (const Case& c :
       {Case{glossy(0.5f), true, Sampling::bsdf},
        Case{glossy(0.3f, glm::vec3(0.5f)), true, Sampling::bsdf},
        Case{glass(1.5f, 0.4f), true, Sampling::bsdf},
        Case{glass(1.5f, 0.4f), false, Sampling::bsdf}, Case{glossy(0.5f), true, Sampling::cosine},
        Case{metallic_roughness(glm::vec3(0.7f, 0.5f, 0.2f), 0.3f, 0.4f), true, Sampling::bsdf},
        Case{metallic_roughness(glm::vec3(0.9f), 0.0f, 0.6f, 1.5f, 0.7f), true, Sampling::bsdf},
        Case{metallic_roughness(glm::vec3(0.5f), 0.5f, 0.5f), true, Sampling::uniform}}) {
    cl_float4 wo = direction_at(0.6, 0.4);
    std::vector<Sample> s = sample(c.m, c.front, wo, 4096, c.sampling);
    std::vector<cl_float4> dirs;
    for (const Sample& x : s) dirs.push_back(cl_float4{{x.wi.x, x.wi.y, x.wi.z, 0.0f}});
    std::vector<cl_float4> f = eval(c.m, c.front, wo, dirs, c.sampling);
    size_t ok = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      if (!s[i].ok) continue;
      ++ok;
      ASSERT_NEAR(s[i].pdf, f[i].s[3], 1e-3f * f[i].s[3]) << c.m.name << " " << i;
      double expected = f[i].s[0] * std::fabs(s[i].wi.z) / f[i].s[3];
      ASSERT_NEAR(s[i].weight.x, expected, 1e-3 * std::max(1.0, expected)) << c.m.name << " " << i;
    }
    EXPECT_GT(ok, s.size() / 2) << c.m.name;
  }
}

// The directional albedo of a colour-1 GGX lobe, the mean sampled weight: never above one, and
// falling with roughness at a grazing view, as a single-scattering model must (the energy of
// multiple scattering between microfacets is lost). Roughness 0.7 at cos 0.17 is 0.751 by
// numerical integration, which Cycles 3.4 matched (../shared/reference/cbox-glossy/README.md).
TEST(Bsdf, GgxAlbedoAtMostOneAndFallingWithRoughness) {
  const size_t n = 1 << 18;
  for (double cos_o : {0.98, 0.5, 0.17}) {
    double previous = 2.0;
    for (float r : {0.1f, 0.3f, 0.5f, 0.7f, 0.9f, 1.0f}) {
      std::vector<Sample> s = sample(glossy(r), true, direction_at(cos_o), n);
      double sum = 0.0, sum2 = 0.0;
      for (const Sample& x : s) {
        double w = x.ok ? x.weight.x : 0.0;
        sum += w;
        sum2 += w * w;
      }
      double mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
      EXPECT_LE(mean, 1.0 + 4.0 * se) << "roughness " << r << ", cos " << cos_o;
      if (cos_o < 0.2) {
        EXPECT_LT(mean, previous) << "roughness " << r;
        if (r == 0.7f) EXPECT_NEAR(mean, 0.751, 0.006);
      }
      previous = mean;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The glTF 2.0 metallic-roughness BSDF (kernels/metallic_roughness.h).

// The glTF BSDF written again from the specification's text (glTF 2.0 Appendix B, with
// KHR_materials_ior and the thin-walled KHR_materials_transmission), in double precision and
// without the kernels' code: f(v, l) cos(l) per channel; l below the surface is the transmission.
glm::dvec3 gltf_f_cos(const SceneMaterial& m, const glm::dvec3& v, const glm::dvec3& l_in) {
  const bool transmitted = l_in.z < 0.0;
  const glm::dvec3 l(l_in.x, l_in.y, std::fabs(l_in.z));  // the light mirrored to v's side
  const glm::dvec3 h = glm::normalize(v + l);
  const double nl = l.z, nv = v.z, nh = h.z, vh = glm::dot(v, h);
  if (nl <= 0.0 || nv <= 0.0 || vh <= 0.0 || nh <= 0.0) return glm::dvec3(0.0);
  const double alpha = std::max(double(m.roughness) * m.roughness, 1e-3);
  const double a2 = alpha * alpha;
  const double d = a2 / (kPi * std::pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
  // B.3.2: the height-correlated Smith joint masking-shadowing function, as V = G / (4 NL NV).
  const double vis = 1.0 / (2.0 * (nl * std::sqrt(nv * nv * (1.0 - a2) + a2) +
                                   nv * std::sqrt(nl * nl * (1.0 - a2) + a2)));
  const double specular = vis * d;
  const double fw = std::pow(1.0 - vh, 5.0);
  const double f0 = std::pow((1.0 - m.ior) / (1.0 + m.ior), 2.0);
  const double fr = f0 + (1.0 - f0) * fw;  // fresnel_mix's
  const glm::dvec3 base(m.diffuse);
  const double t = m.transmission, metallic = m.metallic;
  // fresnel_mix(ior, mix(diffuse_brdf, base specular_btdf, t), specular_brdf)
  const glm::dvec3 under = transmitted ? t * base * specular : (1.0 - t) * base / kPi;
  const glm::dvec3 dielectric =
      transmitted ? (1.0 - fr) * under : (1.0 - fr) * under + glm::dvec3(fr * specular);
  // conductor_fresnel(base, specular_brdf)
  const glm::dvec3 metal =
      transmitted ? glm::dvec3(0.0) : specular * (base + (glm::dvec3(1.0) - base) * fw);
  return ((1.0 - metallic) * dielectric + metallic * metal) * nl;
}

// The directional albedo at cos_o by the midpoint rule in (theta, phi) over the hemisphere (the
// sphere with transmission): 2000 x 720 cells per hemisphere, fine enough for roughness >= 0.3
// (the lobe of alpha 0.09 spans hundreds of cells).
glm::dvec3 gltf_albedo(const SceneMaterial& m, double cos_o) {
  const int nt = 2000, np = 720;
  const glm::dvec3 v(std::sqrt(1.0 - cos_o * cos_o), 0.0, cos_o);
  glm::dvec3 sum(0.0);
  for (int side = 0; side < (m.transmission > 0.0f ? 2 : 1); ++side) {
    for (int it = 0; it < nt; ++it) {
      const double t = (it + 0.5) / nt * (kPi / 2), st = std::sin(t), ct = std::cos(t);
      for (int ip = 0; ip < np; ++ip) {
        const double p = (ip + 0.5) / np * 2.0 * kPi;
        sum +=
            gltf_f_cos(m, v, glm::dvec3(st * std::cos(p), st * std::sin(p), side ? -ct : ct)) * st;
      }
    }
  }
  return sum * (kPi / 2 / nt) * (2.0 * kPi / np);
}

// The kernel's albedo at cos_o: the mean sampled weight, with its standard error (of channel x).
struct Albedo {
  glm::dvec3 mean;
  double se;
};
Albedo kernel_albedo(const SceneMaterial& m, double cos_o, size_t n = 1 << 20, bool front = true) {
  glm::dvec3 sum(0.0);
  double sum2 = 0.0;
  for (const Sample& x : sample(m, front, direction_at(cos_o, 0.0), n)) {
    glm::dvec3 w = x.ok ? glm::dvec3(x.weight) : glm::dvec3(0.0);
    sum += w;
    sum2 += w.x * w.x;
  }
  glm::dvec3 mean = sum / double(n);
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean.x * mean.x) / n)};
}

// The sampling of every strategy (cosine diffuse, visible-normal specular, mirrored transmission,
// chosen by the Fresnel-weighted albedo) against the pdf bsdf_eval reports, for several metallic,
// roughness, ior and transmission values and views.
TEST(MetallicRoughness, SamplingChiSquare) {
  SphereBins upper, sphere;
  sphere.lo = -1.0;
  sphere.nc = 32;
  check_chi_square(metallic_roughness(glm::vec3(0.8f), 0.0f, 0.5f), true, 0.8, upper,
                   "dielectric, roughness 0.5, cos 0.8");
  check_chi_square(metallic_roughness(glm::vec3(0.9f, 0.6f, 0.3f), 1.0f, 0.4f), true, 0.5, upper,
                   "metal, roughness 0.4, cos 0.5");
  check_chi_square(metallic_roughness(glm::vec3(0.5f), 0.5f, 0.7f, 1.33f), true, 0.2, upper,
                   "metallic 0.5, roughness 0.7, ior 1.33, cos 0.2");
  check_chi_square(metallic_roughness(glm::vec3(0.7f, 0.2f, 0.1f), 0.0f, 0.3f, 2.5f), true, 0.95,
                   upper, "dielectric, roughness 0.3, ior 2.5, cos 0.95");
  check_chi_square(metallic_roughness(glm::vec3(0.9f), 0.0f, 0.5f, 1.5f, 1.0f), true, 0.6, sphere,
                   "transmission 1, roughness 0.5, cos 0.6");
  check_chi_square(metallic_roughness(glm::vec3(0.8f), 0.2f, 0.8f, 1.5f, 0.5f), true, 0.3, sphere,
                   "transmission 0.5, metallic 0.2, roughness 0.8, cos 0.3");
}

// f(wo, wi) = f(wi, wo), and across a thin wall f(wo, wi) = f(wi', wo') with ' the mirror image
// through the surface (the frame has wo above).
TEST(MetallicRoughness, IsReciprocal) {
  std::mt19937 rng(11);
  for (const SceneMaterial& m : {metallic_roughness(glm::vec3(0.8f, 0.5f, 0.2f), 0.0f, 0.4f),
                                 metallic_roughness(glm::vec3(0.9f, 0.7f, 0.4f), 1.0f, 0.6f),
                                 metallic_roughness(glm::vec3(0.6f), 0.4f, 0.9f, 1.8f, 0.6f)}) {
    for (int i = 0; i < 200; ++i) {
      glm::vec3 a = random_upper(rng), b = random_upper(rng);
      if (m.transmission > 0.0f && i % 2 == 1) b.z = -b.z;
      cl_float4 wo{{a.x, a.y, a.z, 0.0f}}, wi{{b.x, b.y, b.z, 0.0f}};
      // The reverse path, in the frame whose z is on the side of its own wo (b).
      float flip = b.z < 0.0f ? -1.0f : 1.0f;
      cl_float4 ro{{b.x, b.y, flip * b.z, 0.0f}}, ri{{a.x, a.y, flip * a.z, 0.0f}};
      cl_float4 f1 = eval(m, true, wo, {wi})[0], f2 = eval(m, true, ro, {ri})[0];
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(f1.s[c], f2.s[c], 1e-4f * std::max(1.0f, f1.s[c])) << i << " channel " << c;
      }
    }
  }
}

// White furnace: with a white base, the albedo is at most one wherever the specification's model
// conserves energy: metals, and a dielectric whose base is all transmission (F and 1 - F of one
// specular lobe). A dielectric with a diffuse base is not among them: fresnel_mix weights the
// diffuse base by 1 - F(V.H) at every light direction while the specular layer takes F, so at
// grazing views the sum exceeds one (1.22 at roughness 0.3, cos 0.17, by the integration below),
// as the specification says of its own model; IndependentIntegration checks that case's value.
TEST(MetallicRoughness, WhiteFurnaceAlbedoAtMostOne) {
  const size_t n = 1 << 18;
  for (float roughness : {0.0f, 0.2f, 0.5f, 1.0f}) {
    for (double cos_o : {0.98, 0.5, 0.17}) {
      for (const SceneMaterial& m :
           {metallic_roughness(glm::vec3(1.0f), 1.0f, roughness),
            metallic_roughness(glm::vec3(1.0f), 0.0f, roughness, 1.5f, 1.0f)}) {
        Albedo a = kernel_albedo(m, cos_o, n);
        EXPECT_LE(a.mean.x, 1.0 + 4.0 * a.se)
            << "metallic " << m.metallic << ", transmission " << m.transmission << ", roughness "
            << roughness << ", cos " << cos_o;
        EXPECT_GT(a.mean.x, 0.25) << "roughness " << roughness << ", cos " << cos_o;
      }
    }
  }
}

// A metal at roughness 0 is a mirror (alpha clamped to 1e-3) that reflects Schlick's
// base + (1 - base)(1 - cos)^5 of each channel, in the mirror direction. GGX's tails reach far
// even at alpha 1e-3 (P(tan theta_m > t) = alpha^2 / (alpha^2 + t^2): 4% of the normals are 5
// alpha off), so the test is on the mean weight and on 99% of the directions within 0.05.
TEST(MetallicRoughness, SmoothMetalIsSchlicksReflectance) {
  const glm::vec3 base(0.9f, 0.6f, 0.3f);
  for (double cos_o : {0.95, 0.6, 0.3, 0.1}) {
    cl_float4 wo = direction_at(cos_o, 0.8);
    const size_t n = 1 << 16;
    std::vector<Sample> samples = sample(metallic_roughness(base, 1.0f, 0.0f), true, wo, n);
    const double s = std::pow(1.0 - cos_o, 5.0);
    glm::dvec3 sum(0.0);
    size_t near_mirror = 0;
    for (const Sample& x : samples) {
      if (!x.ok) continue;
      sum += glm::dvec3(x.weight);
      if (std::fabs(x.wi.x + wo.s[0]) < 5e-2f && std::fabs(x.wi.y + wo.s[1]) < 5e-2f) ++near_mirror;
    }
    EXPECT_GE(near_mirror, n * 99 / 100) << "cos " << cos_o;
    for (int c = 0; c < 3; ++c) {
      double expected = base[c] + (1.0 - base[c]) * s;
      EXPECT_NEAR(sum[c] / n, expected, 2e-3 * expected) << "cos " << cos_o << " channel " << c;
    }
  }
}

// The kernel's albedo (the mean sampled weight, so sampling and evaluation together) within 1% of
// the independent numerical integration of the specification's formulas, per channel, at several
// (metallic, roughness, ior, transmission, angle) points.
TEST(MetallicRoughness, AlbedoMatchesIndependentIntegration) {
  struct Point {
    SceneMaterial m;
    double cos_o;
  };
  const glm::vec3 base(0.9f, 0.6f, 0.3f);
  for (const Point& p : {Point{metallic_roughness(base, 0.0f, 0.5f), 0.8},
                         Point{metallic_roughness(base, 0.0f, 1.0f), 0.5},
                         Point{metallic_roughness(glm::vec3(1.0f), 0.0f, 0.3f), 0.17},
                         Point{metallic_roughness(base, 1.0f, 0.3f), 0.6},
                         Point{metallic_roughness(base, 0.5f, 0.7f, 1.33f), 0.3},
                         Point{metallic_roughness(base, 0.0f, 0.4f, 2.0f), 0.9},
                         Point{metallic_roughness(base, 0.0f, 0.5f, 1.5f, 1.0f), 0.7},
                         Point{metallic_roughness(base, 0.3f, 0.6f, 1.5f, 0.5f), 0.2}}) {
    glm::dvec3 expected = gltf_albedo(p.m, p.cos_o);
    Albedo a = kernel_albedo(p.m, p.cos_o);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(a.mean[c], expected[c], 0.01 * expected[c])
          << "metallic " << p.m.metallic << ", roughness " << p.m.roughness << ", ior " << p.m.ior
          << ", transmission " << p.m.transmission << ", cos " << p.cos_o << ", channel " << c
          << " (standard error of channel 0: " << a.se << ")";
    }
  }
}

// KHR_materials_volume: the refracting transmission (a visible normal, then refraction through it,
// none under total internal reflection) against bsdf_eval's pdf, entering (front) and leaving,
// alone and mixed with the diffuse base and a metal part.
TEST(MetallicRoughness, VolumeSamplingChiSquare) {
  SphereBins sphere;
  sphere.lo = -1.0;
  sphere.nc = 32;
  check_chi_square(volume(glm::vec3(0.9f), 0.0f, 0.5f, 1.5f, 1.0f), true, 0.7, sphere,
                   "volume entering, roughness 0.5, cos 0.7", 128);
  check_chi_square(volume(glm::vec3(0.9f), 0.0f, 0.5f, 1.5f, 1.0f), false, 0.7, sphere,
                   "volume leaving, roughness 0.5, cos 0.7", 128);
  check_chi_square(volume(glm::vec3(0.8f, 0.6f, 0.9f), 0.0f, 0.3f, 1.33f, 1.0f), false, 0.4, sphere,
                   "volume leaving, roughness 0.3, ior 1.33, cos 0.4 (partly total)", 128);
  check_chi_square(volume(glm::vec3(0.7f), 0.2f, 0.8f, 2.0f, 0.5f), true, 0.3, sphere,
                   "volume entering, transmission 0.5, metallic 0.2, roughness 0.8, ior 2", 128);
}

// Across a volume's interface f(wo, wi) = eta^2 f(wi, wo), with eta the index of wi's side over
// wo's (swell's transmission keeps no 1 / eta^2 radiance factor, as its glass); reflections on
// either side are reciprocal as they are.
TEST(MetallicRoughness, VolumeIsReciprocal) {
  std::mt19937 rng(12);
  for (const SceneMaterial& m : {volume(glm::vec3(0.9f, 0.7f, 0.5f), 0.0f, 0.4f, 1.5f, 1.0f),
                                 volume(glm::vec3(0.6f), 0.3f, 0.8f, 1.33f, 0.7f)}) {
    for (bool front : {true, false}) {
      const float eta = front ? m.ior : 1.0f / m.ior;
      int refractions = 0;
      for (int i = 0; i < 400; ++i) {
        glm::vec3 a = random_upper(rng), b = random_upper(rng);
        const bool refracts = i % 2 == 1;
        if (refracts) b.z = -b.z;
        cl_float4 wo{{a.x, a.y, a.z, 0.0f}}, wi{{b.x, b.y, b.z, 0.0f}};
        // The reverse path in the frame whose z is on its own wo's side, from the other side.
        float flip = refracts ? -1.0f : 1.0f;
        cl_float4 ro{{b.x, b.y, flip * b.z, 0.0f}}, ri{{a.x, a.y, flip * a.z, 0.0f}};
        cl_float4 f1 = eval(m, front, wo, {wi})[0];
        cl_float4 f2 = eval(m, refracts ? !front : front, ro, {ri})[0];
        const float k = refracts ? eta * eta : 1.0f;
        if (refracts && f1.s[0] > 0.0f) ++refractions;
        for (int c = 0; c < 3; ++c) {
          ASSERT_NEAR(f1.s[c], k * f2.s[c], 2e-3f * std::max(1.0f, f1.s[c]))
              << i << (front ? " front" : " back") << " channel " << c;
        }
      }
      EXPECT_GT(refractions, 10);  // the test saw refractions, not only zeros
    }
  }
}

// White furnace of a volume with a white base and no absorption: from either side the albedo
// is at most one (each sampled weight is G2 / G1 times F or 1 - F); at roughness 0 (alpha 1e-3)
// it is one, since a smooth interface reflects F and transmits 1 - F of the same microfacet
// (Schlick at the outer cosine, 1 under total internal reflection, which cos 0.2 inside is).
TEST(MetallicRoughness, VolumeWhiteFurnace) {
  const size_t n = 1 << 18;
  for (bool front : {true, false}) {
    for (float roughness : {0.0f, 0.3f, 0.7f}) {
      for (double cos_o : {0.95, 0.5, 0.2}) {
        Albedo a =
            kernel_albedo(volume(glm::vec3(1.0f), 0.0f, roughness, 1.5f, 1.0f), cos_o, n, front);
        const std::string what = std::string(front ? "entering" : "leaving") + ", roughness " +
                                 std::to_string(roughness) + ", cos " + std::to_string(cos_o);
        EXPECT_LE(a.mean.x, 1.0 + 4.0 * a.se + 1e-5) << what;  // 1e-5: float sums of weights 1
        EXPECT_GT(a.mean.x, roughness == 0.0f ? 0.99 : 0.5) << what;
      }
    }
  }
}

// The sampled albedo of a volume (the mean weight) equals the integral of bsdf_eval's f |cos| over
// the sphere (the midpoint rule, 600 x 360 cells per hemisphere), entering and leaving: sampling
// and evaluation are one BSDF, so light sampling (which evaluates) and BSDF sampling agree.
TEST(MetallicRoughness, VolumeAlbedoIsTheIntegralOfEval) {
  const int nt = 600, np = 360;
  for (bool front : {true, false}) {
    for (float roughness : {0.3f, 0.6f}) {
      const SceneMaterial m = volume(glm::vec3(0.9f, 0.7f, 0.5f), 0.1f, roughness, 1.5f, 0.8f);
      const double cos_o = 0.6;
      cl_float4 wo = direction_at(cos_o, 0.0);
      std::vector<cl_float4> dirs;
      std::vector<double> weights;
      for (int side = 0; side < 2; ++side) {
        for (int it = 0; it < nt; ++it) {
          const double t = (it + 0.5) / nt * (kPi / 2), st = std::sin(t), ct = std::cos(t);
          for (int ip = 0; ip < np; ++ip) {
            const double p = (ip + 0.5) / np * 2.0 * kPi;
            dirs.push_back(cl_float4{{static_cast<float>(st * std::cos(p)),
                                      static_cast<float>(st * std::sin(p)),
                                      static_cast<float>(side ? -ct : ct), 0.0f}});
            weights.push_back(ct * st * (kPi / 2 / nt) * (2.0 * kPi / np));
          }
        }
      }
      std::vector<cl_float4> f = eval(m, front, wo, dirs);
      glm::dvec3 integral(0.0);
      for (size_t k = 0; k < f.size(); ++k) {
        integral += glm::dvec3(f[k].s[0], f[k].s[1], f[k].s[2]) * weights[k];
      }
      Albedo a = kernel_albedo(m, cos_o, 1 << 20, front);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(a.mean[c], integral[c], 0.01 * integral[c])
            << (front ? "entering" : "leaving") << ", roughness " << roughness << ", channel " << c;
      }
    }
  }
}

}  // namespace
}  // namespace swell

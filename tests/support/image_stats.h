// Statistics on images for tests: means, and whether two renders agree within their noise.
#pragma once

#include <glm/glm.hpp>
#include <vector>

namespace swell::test {

// Mean of each channel of an RGB image (3 floats per pixel).
glm::dvec3 mean_rgb(const std::vector<float>& rgb);

// How far apart two independent renders of the same image are, in units of their noise.
// The difference image d = a - b has mean 0 where both are unbiased. For the whole image and for
// each block x block tile, z = mean(d) / (stddev(d) / sqrt(n)), with stddev estimated from d
// itself (pixels are independent samples). Reports the largest |z| per channel.
struct NoiseAgreement {
  double whole_image_z = 0.0;
  double worst_block_z = 0.0;
  int blocks = 0;
};
NoiseAgreement compare_within_noise(const std::vector<float>& a, const std::vector<float>& b,
                                    int width, int height, int block);

}  // namespace swell::test

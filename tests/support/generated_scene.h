// A scene generated in code, for the traversal benchmark and its test: a finely tessellated,
// displaced sphere (about `triangles` triangles) standing in an open Cornell-style box under a
// ceiling light. Deterministic: the same arguments give the same triangles, bit for bit.
#pragma once

#include <cstddef>

#include "scene/scene.h"

namespace swell::test {

struct GeneratedScene {
  Scene scene;
  Camera camera;
};

// The box's 11 triangles (5 walls and a light of two triangles) plus the sphere's
// (triangles - 11 rounded to a grid of n x n/2 quads).
GeneratedScene displaced_sphere_in_box(size_t triangles);

}  // namespace swell::test

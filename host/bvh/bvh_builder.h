// Bounding volume hierarchy construction on the host, in the layout the kernels traverse.
//
// 0. Optionally (BvhBuildOptions::presplit, off by default), the triangles with the largest boxes
//    are cut into pieces, each a reference with a tighter box (Karras and Aila, HPG 2013).
// 1. A binary tree by binned SAH (Wald, "On fast Construction of SAH-based Bounding Volume
//    Hierarchies", IEEE RT 2007): at each node the triangles' centroids are binned along each
//    axis and the split plane with the lowest surface-area-heuristic cost is taken. Leaf cost
//    counts blocks of SWELL_BLOCK_SIZE triangles, since a block costs one vector test.
//    Optionally (BvhBuildOptions::spatial_alpha, `swell render --spatial-splits`), planes that
//    cut triangles are binned too, and a triangle may go to both sides (SBVH, Stich et al. 2009).
// 2. Collapsed into a SWELL_BVH_WIDTH-wide tree: each wide node adopts up to that many
//    descendants of the binary node, repeatedly opening the child with the largest surface area
//    (as in Embree's wide BVH builders), so each traversal step tests all children's boxes with
//    one vector slab test.
//    Where a wide node is left with unused child slots, its leaf children are cut in two into
//    them while the SAH says the cut pays (BvhBuildOptions::free_slot_cut).
// 3. Flattened: nodes depth-first with the root at 0, leaves as runs of TriangleBlocks; child
//    boxes quantised to 8 bits on a grid over each node (kernels/shared/device_types.h).
#pragma once

#include <cstddef>
#include <vector>

#include "kernels/shared/device_types.h"
#include "scene/scene.h"

namespace swell {

struct BvhBuildOptions {
  int bins = 16;
  float node_cost = 1.0f;   // SAH cost of testing one binary node
  float block_cost = 1.0f;  // SAH cost of testing one block (SWELL_BLOCK_SIZE triangles)
  int max_leaf_blocks = SWELL_MAX_LEAF_BLOCKS;
  // Build subtrees larger than this in a second thread (0 disables threading).
  size_t parallel_threshold = 32768;
  // At and below this binary depth, split at the object median instead of by SAH. The builder
  // lowers it by itself when an SAH tree would be deeper than the traversal stack allows.
  int median_split_depth = 1 << 30;
  // Deepest wide tree allowed; the traversal stack is sized for SWELL_MAX_TREE_DEPTH.
  int max_depth = SWELL_MAX_TREE_DEPTH;
  // Pre-splitting (bvh_builder.cpp): triangles whose boxes are this many times the mean
  // triangle box are cut into pieces (0: none, the default). A measured candidate, not the
  // default: at 16, Sponza's rays were 1.04-1.16x faster, but the bunny's and the 1M mesh's
  // bounce and shadow rays 0.84-0.98x (traversal_bench --candidate-bvh presplit=16).
  float presplit = 0.0f;
  // Spatial splits (SBVH; Stich et al., HPG 2009; bvh_builder.cpp): tried at nodes whose best
  // object split leaves its sides overlapping by more than spatial_alpha of the root's surface
  // area (0: never, the default; Stich et al. use 1e-5), until they have added spatial_budget
  // times the triangle count in references.
  float spatial_alpha = 0.0f;
  float spatial_budget = 0.5f;
  // Leaf cuts into free child slots (bvh_builder.cpp, WideFlattener::fill_free_slots): a leaf
  // child of a wide node with unused slots is cut in two when the cut's SAH cost, with no node
  // cost (the node is tested anyway), is below this fraction of the leaf's (0: never). On by
  // default because it pays where a scene is a handful of blocks and costs nothing elsewhere: the
  // Cornell box's renders took 0.96x the time, the 1M mesh's primary rays were 1.15x as fast, the
  // bunny's and Sponza's the same (docs/design.md, "The wide BVH").
  float free_slot_cut = 1.0f;
};

struct BvhStats {
  size_t triangles = 0;
  size_t references = 0;  // triangles plus the extra pieces of pre-splitting
  size_t nodes = 0;       // wide inner nodes
  size_t leaves = 0;
  size_t blocks = 0;
  int depth = 0;           // wide levels, root = 1
  double lane_fill = 0.0;  // used triangle lanes / all lanes of the blocks
  double sah_cost = 0.0;   // expected cost of a random ray hitting the root box, in SAH units
  double build_seconds = 0.0;
  // Binary depth from which splits were object medians because the SAH tree was too deep
  // (-1: pure SAH, the normal case).
  int median_split_depth = -1;
};

struct Bvh {
  std::vector<BvhNode> nodes;  // root at index 0
  std::vector<TriangleBlock> blocks;
  BvhStats stats;
};

// Builds the BVH of `triangles`; TriangleBlock::prim holds indices into `triangles`.
Bvh build_bvh(const std::vector<Triangle>& triangles, const BvhBuildOptions& options = {});

// The quantised bound of child c in `row` (axis * 2 for the lower bound, axis * 2 + 1 for the
// upper), in grid steps.
int node_q(const BvhNode& node, int row, int c);

// The box of child c as the traversal tests it: its quantised bounds as floats, rounded outwards.
// An unused slot has lo > hi on every axis.
struct ChildBox {
  glm::vec3 lo, hi;
};
ChildBox child_box(const BvhNode& node, int c);

}  // namespace swell

#include "bvh/bvh_builder.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <future>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>

#include "core/error.h"

namespace swell {
namespace {

// Boxes are 4-wide vectors (GCC and Clang vector extensions; the fourth lane is unused), so that
// growing a box is one vector min and max: binning, which grows one bin box per primitive and
// axis, is most of the build time, and left to itself the compiler kept it scalar.
typedef float float4_v __attribute__((vector_size(16)));
typedef int int4_v __attribute__((vector_size(16)));

struct Box {
  static constexpr float kInf = std::numeric_limits<float>::infinity();
  float4_v lo = {kInf, kInf, kInf, kInf};
  float4_v hi = {-kInf, -kInf, -kInf, -kInf};
  void grow(const Box& b) {
    lo = lo < b.lo ? lo : b.lo;
    hi = hi > b.hi ? hi : b.hi;
  }
  void grow(float4_v p) {
    lo = lo < p ? lo : p;
    hi = hi > p ? hi : p;
  }
  float4_v centroid() const { return 0.5f * (lo + hi); }
  float area() const {
    float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    if (dx < 0.0f) return 0.0f;
    return 2.0f * (dx * dy + dy * dz + dz * dx);
  }
};

// A primitive as the builder sorts it: its box and its index. The builder partitions these
// records themselves rather than an index array into separate box and centroid arrays, so every
// pass over a node's range reads memory in order (the centroid is recomputed from the box).
struct PrimRef {
  Box box;
  uint32_t index;
};

struct BinaryNode {
  Box box;
  int left = -1;  // leaf when < 0
  int right = -1;
  uint32_t first = 0;  // leaf: range of `prims()`
  uint32_t count = 0;
};

// The builder constructs nodes in raw storage and never destroys them.
static_assert(std::is_trivially_destructible_v<BinaryNode>);

// A row of a node's quantised bounds as bytes (device_types.h stores them in unsigned ints).
uint8_t* q_bytes(BvhNode& node, int row) {
  return reinterpret_cast<uint8_t*>(node.q[row]);
}
const uint8_t* q_bytes(const BvhNode& node, int row) {
  return reinterpret_cast<const uint8_t*>(node.q[row]);
}
void set_q(BvhNode& node, int row, int c, double q) {
  q_bytes(node, row)[c] = static_cast<uint8_t>(q);
}

int blocks_for(uint32_t n) {
  return static_cast<int>((n + SWELL_BLOCK_SIZE - 1) / SWELL_BLOCK_SIZE);
}

// Triangle pre-splitting (Karras and Aila, "Fast Parallel Construction of High-Quality Bounding
// Volume Hierarchies", HPG 2013, section 4; after Ernst and Greiner's early split clipping, RT
// 2007). A large or diagonal triangle has a box far larger than itself, and every node above it
// inherits that box: rays enter nodes the triangle is nowhere near. Before the build, the
// triangles with the largest boxes are cut into pieces at planes of a power-of-two grid over the
// scene, each piece a reference with the tight box of the triangle's part on its side, so the
// SAH build can separate the parts. The leaves still hold whole triangles, so the hits do not
// change; a leaf that gets two pieces of one triangle keeps it once.

// A convex polygon: the part of a triangle left after some cuts.
struct Polygon {
  // A triangle clipped by six planes has at most 9 vertices; spatial splits clip the part inside
  // a reference's box again at a split plane, and the spare room keeps a vertex that rounding
  // puts beside a redundant plane.
  static constexpr int kMax = 16;
  float4_v v[kMax];
  int n = 0;
};

// Cuts a convex polygon at the plane x[axis] = plane into its parts below and above
// (Sutherland and Hodgman's clipping, both sides at once).
void clip_polygon(const Polygon& in, int axis, float plane, Polygon& below, Polygon& above) {
  below.n = above.n = 0;
  for (int i = 0; i < in.n; ++i) {
    const float4_v a = in.v[i], b = in.v[(i + 1) % in.n];
    const float da = a[axis] - plane, db = b[axis] - plane;
    if (da <= 0.0f && below.n < Polygon::kMax) below.v[below.n++] = a;
    if (da >= 0.0f && above.n < Polygon::kMax) above.v[above.n++] = a;
    if ((da < 0.0f && db > 0.0f) || (da > 0.0f && db < 0.0f)) {
      float4_v c = a + (b - a) * (da / (da - db));
      c[axis] = plane;  // exactly on the plane, whatever the rounding of the lerp
      if (below.n < Polygon::kMax) below.v[below.n++] = c;
      if (above.n < Polygon::kMax) above.v[above.n++] = c;
    }
  }
}

Box polygon_box(const Polygon& p) {
  Box b;
  for (int i = 0; i < p.n; ++i) b.grow(p.v[i]);
  return b;
}

// The box of a clipped part of a triangle, kept inside `within` (the box of what was clipped). A
// clipped vertex is rounded by an ulp or so of its coordinates, so the box grows by a few ulps of
// its coordinates' magnitude: grown only relative to its own extent, a small piece far from the
// origin was left an ulp short of the triangle: in a spatial-split BVH, 1 in 1100-2400 of Sponza's
// bounce rays then found another hit than in the plain BVH (traversal_bench), and none now.
Box part_box(const Polygon& part, const Box& within) {
  Box b = polygon_box(part);
  const float4_v magnitude = (b.hi > -b.lo ? b.hi : -b.lo);
  const float4_v slack = (b.hi - b.lo) * 1e-6f + magnitude * 1e-6f + 1e-30f;
  b.lo = b.lo - slack;
  b.hi = b.hi + slack;
  b.lo = b.lo > within.lo ? b.lo : within.lo;
  b.hi = b.hi < within.hi ? b.hi : within.hi;
  return b;
}

// The coarsest plane of the power-of-two grid over `scene` strictly inside (lo, hi) on `axis`.
// Cutting there lines the pieces up with the node boundaries a top-down build makes.
bool grid_plane(const Box& scene, int axis, float lo, float hi, float* plane) {
  const double extent = static_cast<double>(scene.hi[axis]) - scene.lo[axis];
  if (!(extent > 0.0) || !(hi > lo)) return false;
  for (int level = 1; level <= 24; ++level) {
    const double step = extent / static_cast<double>(1 << level);
    const double k = std::floor((static_cast<double>(hi) - scene.lo[axis]) / step);
    const float candidate = static_cast<float>(scene.lo[axis] + k * step);
    if (candidate > lo && candidate < hi) {
      *plane = candidate;
      return true;
    }
    if (step < (static_cast<double>(hi) - lo) * 0.5) break;
  }
  *plane = 0.5f * (lo + hi);
  return *plane > lo && *plane < hi;
}

// Cuts the polygon (whose box is `box`) into at most `pieces` references, each the box of its part
// (grown by a few ulps for the rounding of the clipped vertices, and kept inside `box`).
void split_reference(const Polygon& poly, const Box& box, const Box& scene, uint32_t index,
                     int pieces, std::vector<PrimRef>& out) {
  if (pieces > 1) {
    const float4_v e = box.hi - box.lo;
    const int axis = e[0] >= e[1] ? (e[0] >= e[2] ? 0 : 2) : (e[1] >= e[2] ? 1 : 2);
    float plane;
    if (grid_plane(scene, axis, box.lo[axis], box.hi[axis], &plane)) {
      Polygon below, above;
      clip_polygon(poly, axis, plane, below, above);
      if (below.n >= 3 && above.n >= 3) {
        for (const Polygon* part : {&below, &above}) {
          const Box b = part_box(*part, box);
          const int half = part == &below ? pieces / 2 : pieces - pieces / 2;
          split_reference(*part, b, scene, index, half, out);
        }
        return;
      }
    }
  }
  out.push_back(PrimRef{box, index});
}

// Cuts every triangle whose box is `threshold` times larger than the mean triangle box (in what
// splitting can save, below) into about that many pieces, at most 64. A fine, even mesh has no
// such triangle and is left alone: its pieces would only fill the leaves' lanes with duplicates.
void presplit(const std::vector<Triangle>& triangles, float threshold, std::vector<PrimRef>& refs) {
  if (!(threshold > 0.0f) || refs.empty()) return;
  Box scene;
  double mean_area = 0.0;
  for (const PrimRef& r : refs) {
    scene.grow(r.box);
    mean_area += r.box.area();
  }
  mean_area /= static_cast<double>(refs.size());
  if (!(mean_area > 0.0)) return;
  // What splitting can save: the box's surface area less the limit of its pieces' total area,
  // 2 A (|nx| + |ny| + |nz|) for a triangle of area A and unit normal n (Karras and Aila's
  // A_aabb - A_ideal). An axis-aligned triangle gains little; a long diagonal one a lot.
  auto pieces_of = [&](const PrimRef& r) {
    const Triangle& t = triangles[r.index];
    const glm::vec3 n2 = glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]);  // 2 A n
    const double ideal = std::fabs(n2.x) + std::fabs(n2.y) + std::fabs(n2.z);
    const double saving = std::max(0.0, static_cast<double>(r.box.area()) - ideal);
    return static_cast<int>(std::clamp(std::floor(saving / (threshold * mean_area)), 1.0, 64.0));
  };
  std::vector<PrimRef> out;
  out.reserve(refs.size());
  for (const PrimRef& r : refs) {
    const int pieces = pieces_of(r);
    if (pieces == 1) {
      out.push_back(r);
      continue;
    }
    Polygon poly;
    for (const glm::vec3& v : triangles[r.index].v) poly.v[poly.n++] = float4_v{v.x, v.y, v.z, 0};
    split_reference(poly, r.box, scene, r.index, pieces, out);
  }
  refs.swap(out);
}

// The cheapest plane between `bins` bins by SAH: the sum over both sides of area x blocks. Bin b
// has the box box_of(b); left_count(b) references count on the left of a plane above it and
// right_count(b) on the right of a plane below it (the same for object splits; for spatial
// splits, the references that start and that end in the bin).
struct Sweep {
  float cost = std::numeric_limits<float>::infinity();
  int split = 0;  // the first bin on the right
};
template <class BoxOf, class LeftCount, class RightCount>
Sweep sah_sweep(int bins, BoxOf box_of, LeftCount left_count, RightCount right_count) {
  constexpr int kMaxBins = 64;
  std::array<float, kMaxBins> right_area;
  std::array<uint32_t, kMaxBins> right_total;
  Box acc;
  uint32_t count = 0;
  for (int b = bins - 1; b > 0; --b) {
    acc.grow(box_of(b));
    count += right_count(b);
    right_area[b] = acc.area();
    right_total[b] = count;
  }
  Sweep best;
  acc = Box{};
  count = 0;
  for (int b = 0; b < bins - 1; ++b) {
    acc.grow(box_of(b));
    count += left_count(b);
    if (count == 0 || right_total[b + 1] == 0) continue;
    float cost = acc.area() * static_cast<float>(blocks_for(count)) +
                 right_area[b + 1] * static_cast<float>(blocks_for(right_total[b + 1]));
    if (cost < best.cost) {
      best.cost = cost;
      best.split = b + 1;
    }
  }
  return best;
}

class BinaryBuilder {
 public:
  BinaryBuilder(const std::vector<Triangle>& triangles, const BvhBuildOptions& options)
      : options_(options),
        triangles_(triangles),
        refs_(references(triangles, options)),
        spatial_budget_(options.spatial_alpha > 0.0f
                            ? static_cast<size_t>(static_cast<double>(refs_.size()) *
                                                  std::max(0.0f, options.spatial_budget))
                            : 0),
        // A binary tree over n references has at most 2n - 1 nodes. Spatial splits are tried
        // while fewer than spatial_budget_ references were added, and one split adds at most
        // the references there are, so there are at most 2 (n + budget) of them.
        capacity_(std::max<size_t>(1, options.spatial_alpha > 0.0f
                                          ? 4 * (refs_.size() + spatial_budget_)
                                          : 2 * refs_.size())),
        // The array is allocated uninitialised and each node constructed when allocated, so that
        // only the pages of the nodes actually used are touched (value-initialising 2n nodes cost
        // ~10% of the build).
        nodes_(static_cast<BinaryNode*>(::operator new (capacity_ * sizeof(BinaryNode),
                                                        std::align_val_t{alignof(BinaryNode)}))) {}

  // One reference per triangle, then the pieces of pre-splitting.
  static std::vector<PrimRef> references(const std::vector<Triangle>& triangles,
                                         const BvhBuildOptions& options) {
    std::vector<PrimRef> refs(triangles.size());
    for (size_t i = 0; i < triangles.size(); ++i) {
      Box b;
      for (const glm::vec3& v : triangles[i].v) {
        b.grow(float4_v{v.x, v.y, v.z, 0.0f});
      }
      refs[i] = PrimRef{b, static_cast<uint32_t>(i)};
    }
    presplit(triangles, options.presplit, refs);
    return refs;
  }

  int build() {
    int root = allocate();
    if (options_.spatial_alpha > 0.0f) {
      std::vector<PrimRef> all;
      all.swap(refs_);
      refs_.reserve(all.size() + spatial_budget_);
      build_spatial(root, std::move(all), 0);
    } else {
      build_node(root, 0, static_cast<uint32_t>(refs_.size()), 0);
    }
    return root;
  }

  const BinaryNode* nodes() const { return nodes_.get(); }
  size_t node_count() const { return next_node_.load(); }
  // The primitives in leaf order: a leaf's range [first, first + count) indexes this.
  // (The flattener reorders a leaf's range when it cuts the leaf: WideFlattener::fill_free_slots.)
  std::vector<PrimRef>& prims() { return refs_; }

 private:
  int allocate() {
    uint32_t index = next_node_.fetch_add(1);
    if (index >= capacity_) throw Error("BVH builder: node storage exhausted");
    new (&nodes_[index]) BinaryNode();
    return static_cast<int>(index);
  }

  void make_leaf(BinaryNode& node, uint32_t first, uint32_t count) {
    node.left = node.right = -1;
    node.first = first;
    node.count = count;
  }

  // Splits [first, first + count) at its middle along the widest centroid axis.
  uint32_t median_split(uint32_t first, uint32_t count, const Box& centroid_box) {
    median_order(refs_.begin() + first, refs_.begin() + first + count, centroid_box);
    return first + count / 2;
  }

  // Orders [begin, end) so its first half has the lower centroids along the widest axis.
  static void median_order(std::vector<PrimRef>::iterator begin, std::vector<PrimRef>::iterator end,
                           const Box& centroid_box) {
    int axis = widest_axis(centroid_box);
    std::nth_element(begin, begin + (end - begin) / 2, end,
                     [&](const PrimRef& a, const PrimRef& b) {
                       return a.box.centroid()[axis] < b.box.centroid()[axis];
                     });
  }

  static int widest_axis(const Box& b) {
    float dx = b.hi[0] - b.lo[0], dy = b.hi[1] - b.lo[1], dz = b.hi[2] - b.lo[2];
    return dx >= dy ? (dx >= dz ? 0 : 2) : (dy >= dz ? 1 : 2);
  }

  void build_node(int index, uint32_t first, uint32_t count, int depth) {
    Box box, centroid_box;
    for (uint32_t i = first; i < first + count; ++i) {
      box.grow(refs_[i].box);
      centroid_box.grow(refs_[i].box.centroid());
    }
    nodes_[index].box = box;
    if (count <= SWELL_BLOCK_SIZE) {
      make_leaf(nodes_[index], first, count);
      return;
    }
    uint32_t mid;
    if (depth >= options_.median_split_depth) {
      mid = median_split(first, count, centroid_box);
    } else {
      mid = sah_split(first, count, box, centroid_box);
      if (mid == first) {  // a leaf is cheapest
        make_leaf(nodes_[index], first, count);
        return;
      }
    }
    int left = allocate();
    int right = allocate();
    nodes_[index].left = left;
    nodes_[index].right = right;
    uint32_t left_count = mid - first;
    if (options_.parallel_threshold > 0 && count > options_.parallel_threshold) {
      auto task =
          std::async(std::launch::async, [&] { build_node(left, first, left_count, depth + 1); });
      build_node(right, mid, count - left_count, depth + 1);
      task.get();
    } else {
      build_node(left, first, left_count, depth + 1);
      build_node(right, mid, count - left_count, depth + 1);
    }
  }

  // The best binned-SAH object split of p[0, n) (Wald 2007): centroids binned along each axis.
  struct ObjectSplit {
    float cost = std::numeric_limits<float>::infinity();  // sum of area x blocks of both sides
    int axis = -1;                                        // -1: no plane separates the centroids
    int split = 0;                                        // the first bin of the right side
    float4_v lo = {0, 0, 0, 0}, scale = {0, 0, 0, 0};     // bin = (centroid - lo) * scale
    Box left, right;                                      // the boxes of both sides
    int bins = 0;
    int4_v bins_of(const PrimRef& prim) const {
      int4_v b = __builtin_convertvector((prim.box.centroid() - lo) * scale, int4_v);
      b = b < 0 ? 0 : b;
      return b > bins - 1 ? bins - 1 : b;
    }
    bool goes_left(const PrimRef& prim) const { return bins_of(prim)[axis] < split; }
  };

  ObjectSplit find_object_split(const PrimRef* p, uint32_t n, const Box& centroid_box) const {
    constexpr int kMaxBins = 64;
    ObjectSplit s;
    s.bins = std::clamp(options_.bins, 2, kMaxBins);
    const int bins = s.bins;
    // Trivially constructible, so that only the bins in use are reset: initialising all
    // 3 x kMaxBins on every one of the ~n/4 calls took longer than binning the small nodes.
    struct Bin {
      Box box() const { return Box{lo, hi}; }
      float4_v lo, hi;
      uint32_t count;
    };
    std::array<std::array<Bin, kMaxBins>, 3> bin;
    const Box empty;
    for (auto& axis_bins : bin) std::fill_n(axis_bins.begin(), bins, Bin{empty.lo, empty.hi, 0});
    s.lo = centroid_box.lo;
    for (int a = 0; a < 3; ++a) {
      float extent = centroid_box.hi[a] - centroid_box.lo[a];
      s.scale[a] = extent > 0.0f ? static_cast<float>(bins) * (1.0f - 1e-6f) / extent : 0.0f;
    }
    for (uint32_t i = 0; i < n; ++i) {
      const PrimRef& r = p[i];
      int4_v b = s.bins_of(r);  // the bin of a primitive on all three axes at once
      for (int a = 0; a < 3; ++a) {
        Bin& target = bin[a][b[a]];
        target.lo = target.lo < r.box.lo ? target.lo : r.box.lo;
        target.hi = target.hi > r.box.hi ? target.hi : r.box.hi;
        ++target.count;
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (s.scale[a] == 0.0f) continue;
      auto count = [&](int b) { return bin[a][b].count; };
      Sweep sweep = sah_sweep(
          bins, [&](int b) { return bin[a][b].box(); }, count, count);
      if (sweep.cost < s.cost) {
        s.cost = sweep.cost;
        s.axis = a;
        s.split = sweep.split;
      }
    }
    if (s.axis >= 0) {
      for (int b = 0; b < bins; ++b) (b < s.split ? s.left : s.right).grow(bin[s.axis][b].box());
    }
    return s;
  }

  // Binned SAH. Returns the partition point, or `first` (an empty left side) when a leaf is
  // cheaper than any split (only for leaves that fit max_leaf_blocks).
  uint32_t sah_split(uint32_t first, uint32_t count, const Box& box, const Box& centroid_box) {
    const ObjectSplit s = find_object_split(&refs_[first], count, centroid_box);
    int leaf_blocks = blocks_for(count);
    if (s.axis < 0) {
      // All centroids coincide: no plane separates them. Keep a leaf if it fits, else split the
      // range in two arbitrarily so the tree stays valid.
      if (leaf_blocks <= options_.max_leaf_blocks) return first;
      return first + count / 2;
    }
    if (leaf_blocks <= options_.max_leaf_blocks && leaf_cost(count) <= split_cost(s.cost, box))
      return first;
    auto middle = std::partition(refs_.begin() + first, refs_.begin() + first + count,
                                 [&](const PrimRef& p) { return s.goes_left(p); });
    return static_cast<uint32_t>(middle - refs_.begin());
  }

  float leaf_cost(size_t count) const {
    return static_cast<float>(blocks_for(static_cast<uint32_t>(count))) * options_.block_cost;
  }
  // The SAH cost of a split whose sides sum to `sides` (area x blocks), relative to the node.
  float split_cost(float sides, const Box& box) const {
    float parent_area = box.area();
    return options_.node_cost +
           (parent_area > 0.0f ? sides / parent_area : 0.0f) * options_.block_cost;
  }

  // --- Spatial splits (Stich, Friedrich, Dietrich, "Spatial Splits in Bounding Volume
  // Hierarchies", HPG 2009): where the best object split leaves its two sides overlapping by more
  // than spatial_alpha of the root's area, planes that cut references in two are binned as well,
  // each straddling triangle clipped at the bin planes so a bin grows by the box of its part
  // only, and the cheaper of the two splits is taken. References are copied into the subtrees,
  // each a vector of its own, and leaves append theirs to refs_ in leaf order. ---

  // The part of triangle `index` inside `box`.
  Polygon part_in_box(uint32_t index, const Box& box) const {
    Polygon poly, below, above;
    bool inside = true;
    for (const glm::vec3& v : triangles_[index].v) {
      const float4_v p{v.x, v.y, v.z, 0};
      poly.v[poly.n++] = p;
      for (int a = 0; a < 3; ++a) inside = inside && p[a] >= box.lo[a] && p[a] <= box.hi[a];
    }
    // A triangle inside the box, as every reference that was never split is, comes through the
    // six clips unchanged (clip_polygon keeps a vertex on the plane, in order, and adds none), so
    // they are skipped: the same BVH, built 1.5x as fast for Sponza and 1.8x for the bunny in the
    // box (medians of 4 alternating runs, `swell render --spatial-splits`).
    if (inside) return poly;
    for (int a = 0; a < 3; ++a) {
      clip_polygon(poly, a, box.lo[a], below, above);
      poly = above;
      clip_polygon(poly, a, box.hi[a], below, above);
      poly = below;
    }
    return poly;
  }

  struct SpatialSplit {
    float cost = std::numeric_limits<float>::infinity();
    int axis = -1;
    float plane = 0.0f;
  };

  SpatialSplit find_spatial_split(const std::vector<PrimRef>& refs, const Box& box) const {
    constexpr int kMaxBins = 64;
    const int bins = std::clamp(options_.bins, 2, kMaxBins);
    SpatialSplit best;
    for (int a = 0; a < 3; ++a) {
      const float extent = box.hi[a] - box.lo[a];
      if (!(extent > 0.0f)) continue;
      const float width = extent / static_cast<float>(bins);
      auto plane_at = [&](int b) { return box.lo[a] + static_cast<float>(b) * width; };
      auto bin_at = [&](float x) {
        return std::clamp(static_cast<int>((x - box.lo[a]) / width), 0, bins - 1);
      };
      std::array<Box, kMaxBins> bin_box;
      std::array<uint32_t, kMaxBins> enter{}, exit{};
      for (const PrimRef& r : refs) {
        const int b0 = bin_at(r.box.lo[a]), b1 = std::max(b0, bin_at(r.box.hi[a]));
        ++enter[b0];
        ++exit[b1];
        if (b0 == b1) {
          bin_box[b0].grow(r.box);
          continue;
        }
        Polygon poly = part_in_box(r.index, r.box), below, above;
        for (int b = b0; b < b1 && poly.n > 0; ++b) {
          clip_polygon(poly, a, plane_at(b + 1), below, above);
          if (below.n > 0) bin_box[b].grow(part_box(below, r.box));
          poly = above;
        }
        if (poly.n > 0) bin_box[b1].grow(part_box(poly, r.box));
      }
      Sweep sweep = sah_sweep(
          bins, [&](int b) { return bin_box[b]; }, [&](int b) { return enter[b]; },
          [&](int b) { return exit[b]; });
      if (sweep.cost < best.cost) {
        best.cost = sweep.cost;
        best.axis = a;
        best.plane = plane_at(sweep.split);
      }
    }
    return best;
  }

  // Splits the references at the plane; a reference across it becomes two, each the box of its
  // part (unless one part is empty: a triangle that only touches the plane).
  void spatial_partition(const std::vector<PrimRef>& refs, const SpatialSplit& s,
                         std::vector<PrimRef>& left, std::vector<PrimRef>& right) {
    for (const PrimRef& r : refs) {
      if (r.box.hi[s.axis] <= s.plane) {
        left.push_back(r);
      } else if (r.box.lo[s.axis] >= s.plane) {
        right.push_back(r);
      } else {
        Polygon below, above;
        clip_polygon(part_in_box(r.index, r.box), s.axis, s.plane, below, above);
        if (below.n < 3) {
          right.push_back(r);
        } else if (above.n < 3) {
          left.push_back(r);
        } else {
          left.push_back(PrimRef{part_box(below, r.box), r.index});
          right.push_back(PrimRef{part_box(above, r.box), r.index});
          ++extra_refs_;
        }
      }
    }
  }

  void spatial_leaf(int index, const std::vector<PrimRef>& refs) {
    make_leaf(nodes_[index], static_cast<uint32_t>(refs_.size()),
              static_cast<uint32_t>(refs.size()));
    refs_.insert(refs_.end(), refs.begin(), refs.end());
  }

  void build_spatial(int index, std::vector<PrimRef> refs, int depth) {
    Box box, centroid_box;
    for (const PrimRef& r : refs) {
      box.grow(r.box);
      centroid_box.grow(r.box.centroid());
    }
    nodes_[index].box = box;
    const uint32_t count = static_cast<uint32_t>(refs.size());
    if (depth == 0) root_area_ = box.area();
    if (count <= SWELL_BLOCK_SIZE) {
      spatial_leaf(index, refs);
      return;
    }
    const bool fits = blocks_for(count) <= options_.max_leaf_blocks;
    std::vector<PrimRef> left, right;
    bool halve = false;  // split the references in the middle of their order
    if (depth >= options_.median_split_depth) {
      median_order(refs.begin(), refs.end(), centroid_box);
      halve = true;
    } else {
      const ObjectSplit object = find_object_split(refs.data(), count, centroid_box);
      SpatialSplit spatial;
      Box overlap;
      if (object.axis >= 0) {
        overlap.lo = object.left.lo > object.right.lo ? object.left.lo : object.right.lo;
        overlap.hi = object.left.hi < object.right.hi ? object.left.hi : object.right.hi;
      }
      const bool overlapping =
          object.axis < 0 || overlap.area() > options_.spatial_alpha * root_area_;
      if (overlapping && extra_refs_ < spatial_budget_) spatial = find_spatial_split(refs, box);
      const float best = std::min(object.cost, spatial.cost);
      if (object.axis < 0 && spatial.axis < 0) {
        if (fits) {
          spatial_leaf(index, refs);
          return;
        }
        halve = true;
      } else if (fits && leaf_cost(count) <= split_cost(best, box)) {
        spatial_leaf(index, refs);
        return;
      } else if (spatial.cost < object.cost) {
        spatial_partition(refs, spatial, left, right);
      } else {
        for (const PrimRef& r : refs) (object.goes_left(r) ? left : right).push_back(r);
      }
      if (left.empty() || right.empty()) halve = true;  // a spatial split that moved nothing
    }
    if (halve) {
      left.assign(refs.begin(), refs.begin() + count / 2);
      right.assign(refs.begin() + count / 2, refs.end());
    }
    refs = std::vector<PrimRef>();  // free this level's copy before the subtrees' own
    int l = allocate();
    int r = allocate();
    nodes_[index].left = l;
    nodes_[index].right = r;
    build_spatial(l, std::move(left), depth + 1);
    build_spatial(r, std::move(right), depth + 1);
  }

  const BvhBuildOptions& options_;
  const std::vector<Triangle>& triangles_;
  std::vector<PrimRef> refs_;
  size_t spatial_budget_ = 0;  // how many references spatial splits may add
  size_t capacity_ = 0;        // nodes allocated
  size_t extra_refs_ = 0;      // references spatial splits added so far
  float root_area_ = 0.0f;
  // BinaryNode is trivially destructible: freeing the storage is enough.
  struct FreeStorage {
    void operator()(BinaryNode* p) const {
      ::operator delete (p, std::align_val_t{alignof(BinaryNode)});
    }
  };
  std::unique_ptr<BinaryNode[], FreeStorage> nodes_;
  std::atomic<uint32_t> next_node_{0};
};

// Turns the binary tree into the wide, flat device layout.
class WideFlattener {
 public:
  WideFlattener(const BinaryNode* nodes, size_t node_count, std::vector<PrimRef>& prims,
                const std::vector<Triangle>& triangles, const BvhBuildOptions& options, Bvh& out)
      : binary_(nodes),
        node_count_(node_count),
        prims_(prims),
        triangles_(triangles),
        options_(options),
        out_(out) {}

  void flatten(int root) {
    // Reserve the output: growing a million-triangle BVH's arrays by doubling spent ~10% of the
    // build copying and faulting in pages. Every binary leaf becomes its own blocks; every wide
    // node but the root replaces at least one binary inner node.
    size_t blocks = 0, inner = 0;
    for (size_t i = 0; i < node_count_; ++i) {
      if (binary_[i].left < 0) {
        blocks += static_cast<size_t>(blocks_for(binary_[i].count));
      } else {
        ++inner;
      }
    }
    out_.blocks.reserve(blocks);
    out_.nodes.reserve(inner + 1);
    root_area_ = binary_[root].box.area();
    const Box& scene = binary_[root].box;
    double magnitude = 0.0;
    for (int a = 0; a < 3; ++a) {
      magnitude = std::max({magnitude, std::fabs(static_cast<double>(scene.lo[a])),
                            std::fabs(static_cast<double>(scene.hi[a]))});
    }
    slack_ = std::ldexp(magnitude, -19);
    out_.nodes.push_back(BvhNode{});
    if (binary_[root].left < 0) {
      // A single leaf: a root with one leaf child (cut into the root's free slots where that
      // pays).
      std::vector<int> children = {root};
      fill_free_slots(children);
      fill_node(0, children, 1);
    } else {
      fill_node(0, collect_children(root), 1);
    }
  }

  int max_depth() const { return max_depth_; }
  double sah_cost() const { return sah_cost_; }

 private:
  // Binary node i: the builder's, or past them a leaf cut by fill_free_slots.
  const BinaryNode& binary(int i) const {
    return static_cast<size_t>(i) < node_count_ ? binary_[i] : cut_leaves_[i - node_count_];
  }
  // The references of leaf i, binary(i).count of them.
  const PrimRef* leaf_refs(int i) const { return &prims_[binary(i).first]; }

  std::vector<int> collect_children(int binary_index) {
    std::vector<int> children = {binary(binary_index).left, binary(binary_index).right};
    while (children.size() < SWELL_BVH_WIDTH) {
      int best = -1;
      float best_area = -1.0f;
      for (size_t i = 0; i < children.size(); ++i) {
        const BinaryNode& c = binary(children[i]);
        if (c.left >= 0 && c.box.area() > best_area) {
          best_area = c.box.area();
          best = static_cast<int>(i);
        }
      }
      if (best < 0) break;  // all leaves
      int opened = children[best];
      children[best] = binary(opened).left;
      children.push_back(binary(opened).right);
    }
    fill_free_slots(children);
    return children;
  }

  // A leaf holds at most this many references (emit_leaf).
  static constexpr uint32_t kMaxLeafRefs = SWELL_MAX_LEAF_BLOCKS * SWELL_BLOCK_SIZE;
  static_assert(kMaxLeafRefs <= 64, "best_cut gives each reference a bin of sah_sweep's 64");
  using LeafOrder = std::array<uint8_t, kMaxLeafRefs>;

  // The positions of a leaf's n references in the order of their centroids along `axis`, by an
  // insertion sort (n <= 64; stable, so that the cut best_cut measured is the one
  // fill_free_slots makes).
  static void sort_along(const PrimRef* refs, uint32_t n, int axis, LeafOrder& order) {
    std::array<float, kMaxLeafRefs> key;
    for (uint32_t k = 0; k < n; ++k) {
      key[k] = refs[k].box.lo[axis] + refs[k].box.hi[axis];
      uint32_t j = k;
      for (; j > 0 && key[order[j - 1]] > key[k]; --j) order[j] = order[j - 1];
      order[j] = static_cast<uint8_t>(k);
    }
  }

  float leaf_cost(int leaf) const {
    return binary(leaf).box.area() * static_cast<float>(blocks_for(binary(leaf).count));
  }

  // The cheapest cut of a leaf's references in two, by sorting their centroids along each axis
  // and sweeping every position (sah_sweep): its SAH cost, left area x blocks plus right area x
  // blocks.
  struct LeafCut {
    float cost = std::numeric_limits<float>::infinity();
    int axis = -1;
    uint32_t left_count = 0;
  };
  LeafCut best_cut(int leaf) const {
    LeafCut best;
    const uint32_t n = binary(leaf).count;
    if (n < 2 || n > kMaxLeafRefs) return best;
    const PrimRef* refs = leaf_refs(leaf);
    LeafOrder order;
    // Every position is a cut: the sweep's bins are the sorted references, one each.
    auto one = [](int) { return 1u; };
    for (int a = 0; a < 3; ++a) {
      sort_along(refs, n, a, order);
      Sweep s = sah_sweep(
          static_cast<int>(n), [&](int b) { return refs[order[b]].box; }, one, one);
      if (s.cost < best.cost) best = LeafCut{s.cost, a, static_cast<uint32_t>(s.split)};
    }
    return best;
  }

  // A new leaf of the references prims_[first, first + count); returns its index for binary().
  int add_cut_leaf(uint32_t first, uint32_t count) {
    BinaryNode part;
    part.first = first;
    part.count = count;
    for (uint32_t k = first; k < first + count; ++k) part.box.grow(prims_[k].box);
    cut_leaves_.push_back(part);
    return static_cast<int>(node_count_ + cut_leaves_.size() - 1);
  }

  // A wide node whose binary subtree has fewer than SWELL_BVH_WIDTH nodes to adopt leaves child
  // slots unused, while its box test costs the same for all slots. So a leaf child there is cut
  // in two where the SAH, with no node cost (no node is added), says the two halves cost less
  // than free_slot_cut times the leaf (BvhBuildOptions). The binary builder charges a node for
  // every split, and stops at a block of 8 triangles, where two smaller boxes would cull more
  // rays. Greedily, the cut with the largest saving first, until the slots are full. The
  // 36-triangle Cornell box's one node of 5 blocks, 90% full, becomes 8 blocks, 56% full.
  void fill_free_slots(std::vector<int>& children) {
    if (options_.free_slot_cut <= 0.0f || children.size() >= SWELL_BVH_WIDTH) return;
    std::vector<LeafCut> cuts(children.size());
    for (size_t i = 0; i < children.size(); ++i) {
      if (binary(children[i]).left < 0) cuts[i] = best_cut(children[i]);
    }
    while (children.size() < SWELL_BVH_WIDTH) {
      int best = -1;
      float best_saving = 0.0f;
      for (size_t i = 0; i < children.size(); ++i) {
        if (binary(children[i]).left >= 0 || cuts[i].axis < 0) continue;
        float before = leaf_cost(children[i]);
        if (cuts[i].cost >= options_.free_slot_cut * before) continue;
        if (before - cuts[i].cost > best_saving) {
          best_saving = before - cuts[i].cost;
          best = static_cast<int>(i);
        }
      }
      if (best < 0) break;
      const int leaf = children[best];
      const LeafCut cut = cuts[best];
      // The leaf's range of prims_, in the cut's order, becomes the two halves' ranges.
      const uint32_t first = binary(leaf).first, n = binary(leaf).count;
      LeafOrder order;
      sort_along(&prims_[first], n, cut.axis, order);
      std::array<PrimRef, kMaxLeafRefs> sorted;
      for (uint32_t k = 0; k < n; ++k) sorted[k] = prims_[first + order[k]];
      std::copy_n(sorted.begin(), n, prims_.begin() + first);
      const int left = add_cut_leaf(first, cut.left_count);
      const int right = add_cut_leaf(first + cut.left_count, n - cut.left_count);
      children[best] = left;
      children.push_back(right);
      cuts[best] = best_cut(left);
      cuts.push_back(best_cut(right));
    }
  }

  // Quantises the children's boxes onto a grid of 2^k steps over the node (device_types.h),
  // each bound moved out by slack_ and then rounded outwards to the grid.
  // The kernel computes a slab distance as q * (scale / d) + (origin / d - o / d), whose rounding
  // differs from that of the exact distance to the float bound by a few ulps of |o|, |origin| and
  // t |d|. The part relative to t is covered by the traversal's 2 gamma(3) (Ize, JCGT 2013); the
  // rest, for a ray that starts in the scene, is below 3 ulps of the scene's largest coordinate M,
  // under 2^-21 M, and slack_ = 2^-19 M is four times that, in every node however small.
  // A whole grid step of margin instead, up to 2/251 of the node's extent per side, makes the
  // boxes looser: every ray set traced 2-9% slower with it (traversal_bench, docs/design.md).
  void quantise(BvhNode& node, const std::vector<Box>& boxes) const {
    Box all;
    for (const Box& b : boxes) all.grow(b);
    for (int a = 0; a < 3; ++a) {
      // The grid covers the children's bounds moved out by the slack.
      double lo_all = static_cast<double>(all.lo[a]) - slack_;
      double hi_all = static_cast<double>(all.hi[a]) + slack_;
      // The smallest power of two with that extent <= 253 steps, so that it still fits in 0..255
      // with the origin rounded down to a step and the highest bound rounded up to one; and no
      // finer than 2^-20 of the coordinates, so a step stays many float ulps wide however small
      // the node is where it is.
      double magnitude = std::max(std::fabs(all.lo[a]), std::fabs(all.hi[a]));
      double finest = std::max((hi_all - lo_all) / 253.0, std::ldexp(magnitude, -20));
      int e = finest > 0.0 ? static_cast<int>(std::floor(std::log2(finest))) : -126;
      e = std::clamp(e, -126, 127);
      while (e < 127 && std::ldexp(1.0, e) < finest) ++e;  // log2 rounding
      double step = std::ldexp(1.0, e);
      // On the grid, at or below the lowest bound; rounded down to a float.
      double origin = std::floor(lo_all / step) * step;
      node.origin[a] = static_cast<float>(origin);
      if (node.origin[a] > origin) node.origin[a] = std::nextafter(node.origin[a], -INFINITY);
      node.scale[a] = static_cast<float>(step);
      for (size_t c = 0; c < boxes.size(); ++c) {
        double lo = (static_cast<double>(boxes[c].lo[a]) - slack_ - node.origin[a]) / step;
        double hi = (static_cast<double>(boxes[c].hi[a]) + slack_ - node.origin[a]) / step;
        set_q(node, 2 * a, static_cast<int>(c), std::clamp(std::floor(lo), 0.0, 255.0));
        set_q(node, 2 * a + 1, static_cast<int>(c), std::clamp(std::ceil(hi), 0.0, 255.0));
      }
    }
  }

#if SWELL_BVH_WIDTH == 8
  // For each octant of ray directions, the child slots sorted by how far along the octant's
  // diagonal their box centres lie, nearest first (BvhNode::octant_order): closest-hit
  // traversal visits the entered children in that order instead of sorting their distances,
  // and any-hit traversal of a ray towards the environment in the reverse order
  // (kernels/bvh_traverse.h says why and what each bought).
  static void set_octant_orders(BvhNode& node, const std::vector<Box>& boxes) {
    for (int octant = 0; octant < 8; ++octant) {
      float sign[3] = {octant & 1 ? -1.0f : 1.0f, octant & 2 ? -1.0f : 1.0f,
                       octant & 4 ? -1.0f : 1.0f};
      std::array<int, SWELL_BVH_WIDTH> slots;
      std::array<float, SWELL_BVH_WIDTH> key;
      for (int c = 0; c < SWELL_BVH_WIDTH; ++c) {
        slots[c] = c;
        key[c] = INFINITY;  // unused slots last (no ray enters them)
        if (c < static_cast<int>(boxes.size())) {
          key[c] = 0.0f;
          for (int a = 0; a < 3; ++a) key[c] += sign[a] * (boxes[c].lo[a] + boxes[c].hi[a]);
        }
      }
      std::stable_sort(slots.begin(), slots.end(), [&](int x, int y) { return key[x] < key[y]; });
      for (int i = 0; i < SWELL_BVH_WIDTH; ++i) {
        int bit = 24 * octant + 3 * i;
        // A slot's 3 bits may straddle two words.
        uint64_t v = static_cast<uint64_t>(slots[i]) << (bit % 32);
        node.octant_order[bit / 32] |= static_cast<uint32_t>(v);
        if ((v >> 32) != 0) node.octant_order[bit / 32 + 1] |= static_cast<uint32_t>(v >> 32);
      }
    }
  }
#endif

  void fill_node(size_t wide_index, const std::vector<int>& children, int depth) {
    max_depth_ = std::max(max_depth_, depth);
    BvhNode node{};  // child entries 0
    for (int c = 0; c < SWELL_BVH_WIDTH; ++c) {
      // An unused slot: lower 255 above upper 0 on every axis, never entered.
      for (int a = 0; a < 3; ++a) {
        set_q(node, 2 * a, c, 255);
        set_q(node, 2 * a + 1, c, 0);
      }
    }
    std::vector<Box> boxes;
    for (int child : children) boxes.push_back(binary(child).box);
    quantise(node, boxes);
#if SWELL_BVH_WIDTH == 8
    set_octant_orders(node, boxes);
#endif
    std::vector<std::pair<size_t, std::vector<int>>> inner_children;
    for (size_t c = 0; c < children.size(); ++c) {
      const BinaryNode& b = binary(children[c]);
      double rel_area = root_area_ > 0.0f ? b.box.area() / root_area_ : 0.0;
      if (b.left < 0) {
        int first_block = static_cast<int>(out_.blocks.size());
        int n_blocks = emit_leaf(leaf_refs(children[c]), b.count);
        node.child[c] = SWELL_LEAF_ENTRY(first_block, n_blocks);
        sah_cost_ += rel_area * n_blocks;
        ++out_.stats.leaves;
      } else {
        size_t child_index = out_.nodes.size();
        out_.nodes.push_back(BvhNode{});
        node.child[c] = static_cast<int>(child_index);
        sah_cost_ += rel_area;
        inner_children.emplace_back(child_index, collect_children(children[c]));
      }
    }
    out_.nodes[wide_index] = node;
    if (wide_index == 0) sah_cost_ += 1.0;  // the root is always visited
    for (auto& [index, grand_children] : inner_children)
      fill_node(index, grand_children, depth + 1);
  }

  int emit_leaf(const PrimRef* refs, uint32_t ref_count) {
    // The leaf's triangles, on the stack (a leaf holds at most SWELL_MAX_LEAF_BLOCKS blocks of
    // references). Pre-split pieces of one triangle that met in this leaf give it once; without
    // pre-splitting every reference is its own triangle and nothing is searched.
    std::array<uint32_t, kMaxLeafRefs> prims;
    if (ref_count > prims.size())
      throw Error("BVH leaf of " + std::to_string(ref_count) + " references exceeds the leaf size");
    const bool pieces = prims_.size() > triangles_.size();
    uint32_t count = 0;
    for (uint32_t k = 0; k < ref_count; ++k) {
      uint32_t prim = refs[k].index;
      if (!pieces || std::find(prims.begin(), prims.begin() + count, prim) == prims.begin() + count)
        prims[count++] = prim;
    }
    int n_blocks = blocks_for(count);
    for (int b = 0; b < n_blocks; ++b) {
      TriangleBlock block{};
      for (int lane = 0; lane < SWELL_BLOCK_SIZE; ++lane) {
        uint32_t k = static_cast<uint32_t>(b * SWELL_BLOCK_SIZE + lane);
        if (k < count) {
          uint32_t prim = prims[k];
          const Triangle& t = triangles_[prim];
          for (int v = 0; v < 3; ++v) {
            block.v[v][0][lane] = t.v[v].x;
            block.v[v][1][lane] = t.v[v].y;
            block.v[v][2][lane] = t.v[v].z;
          }
          block.prim[lane] = static_cast<int>(prim);
          ++used_lanes_;
        } else {
          block.prim[lane] = -1;  // degenerate: all vertices at the origin, never hit
        }
      }
      out_.blocks.push_back(block);
    }
    return n_blocks;
  }

 public:
  size_t used_lanes_ = 0;

 private:
  const BinaryNode* binary_;
  size_t node_count_;
  std::vector<PrimRef>& prims_;  // the builder's, in leaf order
  const std::vector<Triangle>& triangles_;
  const BvhBuildOptions& options_;
  Bvh& out_;
  // Leaves cut by fill_free_slots: binary(node_count_ + i) is cut_leaves_[i] (a deque, so that
  // references to them stay valid while more are cut), each a part of its leaf's range of prims_.
  std::deque<BinaryNode> cut_leaves_;
  float root_area_ = 0.0f;
  double slack_ = 0.0;  // quantise(): 2^-19 of the scene's largest coordinate
  int max_depth_ = 0;
  double sah_cost_ = 0.0;
};

}  // namespace

int node_q(const BvhNode& node, int row, int c) {
  return q_bytes(node, row)[c];
}

ChildBox child_box(const BvhNode& node, int c) {
  ChildBox box;
  for (int a = 0; a < 3; ++a) {
    // origin + q * scale in double is exact (scale is a power of two); the nearest float is then
    // nudged outwards if rounding moved it inwards.
    auto bound = [&](int row, float outwards) {
      double exact = static_cast<double>(node.origin[a]) +
                     node_q(node, row, c) * static_cast<double>(node.scale[a]);
      float f = static_cast<float>(exact);
      if ((outwards < 0 && f > exact) || (outwards > 0 && f < exact))
        f = std::nextafter(f, outwards);
      return f;
    };
    box.lo[a] = bound(2 * a, -INFINITY);
    box.hi[a] = bound(2 * a + 1, INFINITY);
  }
  return box;
}

Bvh build_bvh(const std::vector<Triangle>& triangles, const BvhBuildOptions& options) {
  if (triangles.empty()) throw Error("cannot build a BVH of an empty scene");
  if (triangles.size() > (size_t{1} << 28)) {
    throw Error("scene has " + std::to_string(triangles.size()) +
                " triangles; swell supports at most 2^28");
  }
  auto start = std::chrono::steady_clock::now();
  BvhBuildOptions opts = options;
  // An SAH tree can be arbitrarily deep; if it is deeper than the traversal stack allows, build
  // the lower levels (then all levels) by object median, whose depth is log2(n / 4) + 1.
  for (int attempt = 0;; ++attempt) {
    BinaryBuilder builder(triangles, opts);
    int root = builder.build();
    Bvh bvh;
    WideFlattener flattener(builder.nodes(), builder.node_count(), builder.prims(), triangles, opts,
                            bvh);
    flattener.flatten(root);
    const int max_depth = std::min(opts.max_depth, SWELL_MAX_TREE_DEPTH);
    if (flattener.max_depth() > max_depth && attempt < 2) {
      opts.median_split_depth = attempt == 0 ? max_depth / 2 : 0;
      continue;
    }
    if (flattener.max_depth() > max_depth) {
      throw Error("BVH of " + std::to_string(triangles.size()) + " triangles is " +
                  std::to_string(flattener.max_depth()) +
                  " levels deep even with median splits (at most " + std::to_string(max_depth) +
                  ")");
    }
    bvh.stats.triangles = triangles.size();
    bvh.stats.references = builder.prims().size();
    bvh.stats.nodes = bvh.nodes.size();
    bvh.stats.blocks = bvh.blocks.size();
    bvh.stats.depth = flattener.max_depth();
    bvh.stats.lane_fill = static_cast<double>(flattener.used_lanes_) /
                          static_cast<double>(bvh.blocks.size() * SWELL_BLOCK_SIZE);
    bvh.stats.sah_cost = flattener.sah_cost();
    bvh.stats.median_split_depth = attempt == 0 ? -1 : opts.median_split_depth;
    bvh.stats.build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return bvh;
  }
}

}  // namespace swell

#pragma once
// A static 3D kd-tree over float points (internal to tactex::solvers): exact nearest neighbour, nearest
// with a stability margin (for ICP's correspondence reuse) and k nearest within a radius.
//
// Layout: splits at the median of the widest extent (balanced, depth log2(n / leaf size)); leaves hold
// up to `leaf_size` points stored as blocks of four in structure-of-arrays form (x[4], y[4], z[4]), so
// a leaf is scanned four distances at a time (Eigen's packet math: SSE on x86, NEON on ARM) and is one
// contiguous run of memory. Padding lanes sit at +infinity. Queries descend near child first and keep
// the far children on a small stack with a lower bound of their distance (the farther of the parent's
// bound and the splitting plane). A query with a hint (a point likely near the answer, as ICP's last
// partner) starts instead at the hint's leaf and climbs: at each ancestor it searches the sibling
// subtree only if that subtree's bounding box is within the bound, and it stops as soon as the ball
// of the bound lies inside the current node's cell, since every point outside a cell is farther than
// the cell's walls. Near ICP's convergence the ball is a few millimetres and the climb ends one or
// two levels up. Deterministic: for a given standard library, the build and every query depend only
// on the input.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace tactex::solvers::detail {

class KdTree {
 public:
  struct Neighbor {
    float squared_distance;
    int index;  // into the input vector
  };

  /// Indexes the finite points of `points` (non-finite ones are left out).
  explicit KdTree(const std::vector<Eigen::Vector3f>& points, int leaf_size = 32);

  /// Input index of the point nearest to `query` with squared distance <= max_squared_distance, or
  /// -1; `squared_distance` receives its squared distance. `hint` (an input index, or -1) is a
  /// candidate: its distance becomes the starting bound (exact either way; faster when it is close).
  int nearest(const Eigen::Vector3f& query, float max_squared_distance, float& squared_distance,
              int hint = -1) const;

  /// nearest() that also says how far the query may move with the answer staying the nearest point:
  /// `stable` (m) = min(cap, (d2 - d1) / 2), d1 and d2 the distances of the nearest and second
  /// nearest points (d2 taken as the bound's distance when there is no second within it). Any query
  /// q' with |q' - query| < stable has the same nearest point (over the whole cloud). The search looks
  /// for a second point only up to d1 + 2 cap, so a small cap costs little over nearest().
  int nearestStable(const Eigen::Vector3f& query, float max_squared_distance, int hint, float cap,
                    float& squared_distance, float& stable) const;

  /// The (at most) k nearest points within squared distance max_squared_distance, nearest first.
  void nearestK(const Eigen::Vector3f& query, int k, float max_squared_distance,
                std::vector<Neighbor>& out) const;

  size_t size() const { return size_; }

 private:
  struct Node {
    float split = 0.0f;     // inner: the splitting coordinate
    std::int32_t axis = 0;  // 0, 1, 2 for inner nodes; kLeaf marks a leaf
    std::int32_t a = 0;     // inner: low child; leaf: first block
    std::int32_t b = 0;     // inner: high child; leaf: one past the last block
  };
  struct Bounds {  // per node, apart from the hot Node: only the climb reads them
    Eigen::Array4f box_lo, box_hi;    // tight box of the node's points (4th lane 0)
    Eigen::Array4f cell_lo, cell_hi;  // the node's cell: the region its ancestors' splits leave it
    std::int32_t parent = -1;
  };
  struct Block {
    Eigen::Array4f x, y, z;
  };
  static constexpr std::int32_t kLeaf = 3;
  static constexpr int kMaxDepth = 64;  // median splits: depth <= log2(n) + 1 < 33

  struct Item {  // a point being sorted into the tree, with its input index
    float c[3];
    int index;
  };
  std::int32_t build(std::vector<Item>& items, int begin, int end, int leaf_size, std::int32_t parent,
                     const Eigen::Array4f& cell_lo, const Eigen::Array4f& cell_hi);
  float slotDistance(std::int32_t slot, const Eigen::Vector3f& q) const;
  template <typename Leaf, typename Limit>
  void descend(std::int32_t start, const Eigen::Vector3f& q, Leaf&& leaf, Limit&& limit) const;
  template <typename Leaf, typename Limit>
  void search(std::int32_t hint_slot, const Eigen::Vector3f& q, Leaf&& leaf, Limit&& limit) const;

  size_t size_ = 0;
  std::vector<Node> nodes_;
  std::vector<Bounds, Eigen::aligned_allocator<Bounds>> bounds_;  // per node
  std::vector<Block, Eigen::aligned_allocator<Block>> blocks_;  // leaves' points, 4 per block
  std::vector<std::int32_t> block_leaf_;  // block -> its leaf node
  std::vector<int> index_;           // slot (4 block + lane) -> input index, -1 for padding
  std::vector<std::int32_t> slot_;   // input index -> slot, -1 when not indexed
};

}  // namespace tactex::solvers::detail

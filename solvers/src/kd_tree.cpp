#include "kd_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::solvers::detail {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Strictly below the next float up: a point exactly at the bound is found.
float strictBound(float max_squared_distance) { return std::nextafter(max_squared_distance, kInf); }

}  // namespace

KdTree::KdTree(const std::vector<Eigen::Vector3f>& points, int leaf_size) {
  if (leaf_size < 1) throw std::invalid_argument("KdTree: leaf_size must be at least 1");
  if (points.size() > static_cast<size_t>(std::numeric_limits<std::int32_t>::max() / 8))
    throw std::invalid_argument("KdTree: too many points");
  // The coordinates travel with the indices while sorting: no indirection in the selection.
  std::vector<Item> items;
  items.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) items.push_back({{points[i].x(), points[i].y(), points[i].z()}, static_cast<int>(i)});
  size_ = items.size();
  slot_.assign(points.size(), -1);
  if (items.empty()) return;
  nodes_.reserve(4 * items.size() / static_cast<size_t>(leaf_size) + 2);
  blocks_.reserve(items.size() / 4 + items.size() / static_cast<size_t>(leaf_size) + 2);
  index_.reserve(4 * blocks_.capacity());
  bounds_.reserve(nodes_.capacity());
  block_leaf_.reserve(blocks_.capacity());
  build(items, 0, static_cast<int>(items.size()), leaf_size, -1, Eigen::Array4f(-kInf, -kInf, -kInf, 0.0f),
        Eigen::Array4f(kInf, kInf, kInf, 0.0f));
}

std::int32_t KdTree::build(std::vector<Item>& items, int begin, int end, int leaf_size, std::int32_t parent,
                           const Eigen::Array4f& cell_lo, const Eigen::Array4f& cell_hi) {
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  bounds_.emplace_back();
  float lo[3] = {kInf, kInf, kInf};
  float hi[3] = {-kInf, -kInf, -kInf};
  for (int i = begin; i < end; ++i)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], items[i].c[a]);
      hi[a] = std::max(hi[a], items[i].c[a]);
    }
  {
    Bounds& bounds = bounds_.back();
    bounds.box_lo = Eigen::Array4f(lo[0], lo[1], lo[2], 0.0f);
    bounds.box_hi = Eigen::Array4f(hi[0], hi[1], hi[2], 0.0f);
    bounds.cell_lo = cell_lo;
    bounds.cell_hi = cell_hi;
    bounds.parent = parent;
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  if (end - begin <= leaf_size || !(hi[axis] - lo[axis] > 0.0f)) {  // small, or all points equal: a leaf
    nodes_[id].axis = kLeaf;
    nodes_[id].a = static_cast<std::int32_t>(blocks_.size());
    for (int i = begin; i < end; i += 4) {
      Block block;
      block.x.setConstant(kInf);
      block.y.setConstant(kInf);
      block.z.setConstant(kInf);
      for (int lane = 0; lane < 4; ++lane) {
        const auto slot = static_cast<std::int32_t>(4 * blocks_.size()) + lane;
        if (i + lane < end) {
          const Item& item = items[i + lane];
          block.x[lane] = item.c[0];
          block.y[lane] = item.c[1];
          block.z[lane] = item.c[2];
          index_.push_back(item.index);
          slot_[item.index] = slot;
        } else {
          index_.push_back(-1);
        }
      }
      blocks_.push_back(block);
      block_leaf_.push_back(id);
    }
    nodes_[id].b = static_cast<std::int32_t>(blocks_.size());
    return id;
  }
  const int mid = begin + (end - begin) / 2;
  // (Equal coordinates are not tie-broken: that costs 15% of the build, and only decides which of
  // equally distant points a query returns, the same way every time for a given standard library.)
  std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                   [axis](const Item& i, const Item& j) { return i.c[axis] < j.c[axis]; });
  const float split = items[mid].c[axis];
  // Points equal to the split may fall on either side: both cells are closed at the split.
  Eigen::Array4f low_hi = cell_hi;
  Eigen::Array4f high_lo = cell_lo;
  low_hi[axis] = split;
  high_lo[axis] = split;
  const std::int32_t low = build(items, begin, mid, leaf_size, id, cell_lo, low_hi);
  const std::int32_t high = build(items, mid, end, leaf_size, id, high_lo, cell_hi);
  nodes_[id].split = split;
  nodes_[id].axis = axis;
  nodes_[id].a = low;
  nodes_[id].b = high;
  return id;
}

// The same formula, term order included, as the block scans: ((dx^2 + dy^2) + dz^2).
float KdTree::slotDistance(std::int32_t slot, const Eigen::Vector3f& q) const {
  const Block& block = blocks_[static_cast<size_t>(slot / 4)];
  const int lane = slot % 4;
  const float dx = block.x[lane] - q.x();
  const float dy = block.y[lane] - q.y();
  const float dz = block.z[lane] - q.z();
  return dx * dx + dy * dy + dz * dz;
}

// Depth-first, near child first, without recursion: far children wait on a stack with a lower bound
// of their squared distance; a subtree is entered only while that bound is below limit(). leaf(a, b)
// scans blocks [a, b).
template <typename Leaf, typename Limit>
void KdTree::descend(std::int32_t start, const Eigen::Vector3f& q, Leaf&& leaf, Limit&& limit) const {
  struct Pending {
    std::int32_t node;
    float bound;
  };
  Pending stack[kMaxDepth];
  int top = 0;
  std::int32_t node = start;
  float bound = 0.0f;
  for (;;) {
    const Node* n = &nodes_[static_cast<size_t>(node)];
    while (n->axis != kLeaf) {
      const float diff = q[n->axis] - n->split;
      const float far_bound = std::max(bound, diff * diff);
      if (far_bound < limit()) stack[top++] = {diff < 0.0f ? n->b : n->a, far_bound};
      n = &nodes_[static_cast<size_t>(diff < 0.0f ? n->a : n->b)];
    }
    leaf(n->a, n->b);
    do {
      if (top == 0) return;
      --top;
    } while (!(stack[top].bound < limit()));
    node = stack[top].node;
    bound = stack[top].bound;
  }
}

namespace {

// Squared distance from q (4th lane 0) to a box, or to the nearest wall of a cell from inside it,
// summed / squared in the block scans' order and rounding: every point outside the box (a cell's
// walls: every point outside the cell) has a computed squared distance at least this, since rounding
// is monotone and no coordinate difference rounds below the gap it spans.
float boxDistance(const Eigen::Array4f& lo, const Eigen::Array4f& hi, const Eigen::Array4f& q) {
  const Eigen::Array4f gap = (lo - q).max(q - hi).max(Eigen::Array4f::Zero());
  const Eigen::Array4f g2 = gap.square();
  return (g2[0] + g2[1]) + g2[2];
}

float wallDistance(const Eigen::Array4f& lo, const Eigen::Array4f& hi, const Eigen::Array4f& q) {
  const Eigen::Array4f gap = (q - lo).min(hi - q);  // negative outside the cell
  const float g = std::min(std::min(gap[0], gap[1]), gap[2]);
  return g > 0.0f ? g * g : 0.0f;
}

}  // namespace

// From the hint's leaf upwards (see the header); without a hint, from the root down.
template <typename Leaf, typename Limit>
void KdTree::search(std::int32_t hint_slot, const Eigen::Vector3f& q, Leaf&& leaf, Limit&& limit) const {
  if (hint_slot < 0) {
    descend(0, q, leaf, limit);
    return;
  }
  const Eigen::Array4f q4(q.x(), q.y(), q.z(), 0.0f);
  std::int32_t node = block_leaf_[static_cast<size_t>(hint_slot / 4)];
  leaf(nodes_[static_cast<size_t>(node)].a, nodes_[static_cast<size_t>(node)].b);
  for (;;) {
    const Bounds& bounds = bounds_[static_cast<size_t>(node)];
    if (bounds.parent < 0 || wallDistance(bounds.cell_lo, bounds.cell_hi, q4) >= limit()) return;
    const Node& parent = nodes_[static_cast<size_t>(bounds.parent)];
    const std::int32_t sibling = parent.a == node ? parent.b : parent.a;
    const Bounds& other = bounds_[static_cast<size_t>(sibling)];
    if (boxDistance(other.box_lo, other.box_hi, q4) < limit()) descend(sibling, q, leaf, limit);
    node = bounds.parent;
  }
}

namespace {

struct Query4 {
  Eigen::Array4f x, y, z;
  explicit Query4(const Eigen::Vector3f& q)
      : x(Eigen::Array4f::Constant(q.x())), y(Eigen::Array4f::Constant(q.y())), z(Eigen::Array4f::Constant(q.z())) {}
};

}  // namespace

int KdTree::nearest(const Eigen::Vector3f& query, float max_squared_distance, float& squared_distance,
                    int hint) const {
  if (nodes_.empty() || !query.allFinite()) return -1;
  float best_sq = strictBound(max_squared_distance);
  std::int32_t best = -1;
  std::int32_t hint_slot = -1;
  if (hint >= 0 && static_cast<size_t>(hint) < slot_.size() && slot_[hint] >= 0) {
    hint_slot = slot_[hint];
    const float d = slotDistance(hint_slot, query);
    if (d < best_sq) {  // then only something strictly closer replaces it
      best_sq = d;
      best = slot_[hint];
    }
  }
  const Query4 q4(query);
  search(
      hint_slot, query,
      [&](std::int32_t b0, std::int32_t b1) {
        for (std::int32_t b = b0; b < b1; ++b) {
          const Block& k = blocks_[static_cast<size_t>(b)];
          const Eigen::Array4f d = (k.x - q4.x).square() + (k.y - q4.y).square() + (k.z - q4.z).square();
          if (!(d < best_sq).any()) continue;
          for (int lane = 0; lane < 4; ++lane)
            if (d[lane] < best_sq) {
              best_sq = d[lane];
              best = 4 * b + lane;
            }
        }
      },
      [&] { return best_sq; });
  if (best < 0) return -1;
  squared_distance = best_sq;
  return index_[static_cast<size_t>(best)];
}

int KdTree::nearestStable(const Eigen::Vector3f& query, float max_squared_distance, int hint, float cap,
                          float& squared_distance, float& stable) const {
  if (nodes_.empty() || !query.allFinite()) return -1;
  const float bound_sq = strictBound(max_squared_distance);
  float best_sq = bound_sq;    // nearest so far
  float second_sq = bound_sq;  // second nearest so far
  std::int32_t best = -1;
  std::int32_t hint_slot = -1;  // counted already when within the bound
  std::int32_t start_slot = -1;
  if (hint >= 0 && static_cast<size_t>(hint) < slot_.size() && slot_[hint] >= 0) {
    start_slot = slot_[hint];
    const float d = slotDistance(start_slot, query);
    if (d < best_sq) {
      best_sq = d;
      best = hint_slot = start_slot;
    }
  }
  // A second nearest point beyond d1 + 2 cap cannot lower `stable` below the cap, so second_sq is
  // kept clipped to (d1 + 2 cap)^2 (as if a point stood there): then it is also the search's limit,
  // subtrees beyond it hold neither a closer nearest point nor a second that matters, and the leaf
  // scans pass only the lanes inside it to the scalar update.
  const auto clipped = [cap](float best_value, float second_value) {
    const float reach = std::sqrt(best_value) + 2.0f * cap;
    return std::min(second_value, reach * reach);
  };
  if (best >= 0) second_sq = clipped(best_sq, second_sq);
  const Query4 q4(query);
  search(
      start_slot, query,
      [&](std::int32_t b0, std::int32_t b1) {
        for (std::int32_t b = b0; b < b1; ++b) {
          const Block& k = blocks_[static_cast<size_t>(b)];
          const Eigen::Array4f d = (k.x - q4.x).square() + (k.y - q4.y).square() + (k.z - q4.z).square();
          if (!(d < second_sq).any()) continue;
          for (int lane = 0; lane < 4; ++lane) {
            const std::int32_t slot = 4 * b + lane;
            if (!(d[lane] < second_sq) || slot == hint_slot) continue;  // the hint is counted already
            if (d[lane] < best_sq) {
              second_sq = best_sq;
              best_sq = d[lane];
              best = slot;
            } else {
              second_sq = d[lane];
            }
            second_sq = clipped(best_sq, second_sq);
          }
        }
      },
      [&] { return second_sq; });
  if (best < 0) return -1;
  squared_distance = best_sq;
  const float d2 = std::sqrt(std::min(second_sq, max_squared_distance));
  stable = std::max(0.0f, std::min(cap, 0.5f * (d2 - std::sqrt(best_sq))));
  return index_[static_cast<size_t>(best)];
}

void KdTree::nearestK(const Eigen::Vector3f& query, int k, float max_squared_distance,
                      std::vector<Neighbor>& out) const {
  out.clear();
  if (nodes_.empty() || k <= 0 || !query.allFinite()) return;
  const auto count = static_cast<size_t>(k);
  out.reserve(count);
  const float bound = strictBound(max_squared_distance);
  // out: the k best so far, sorted ascending (insertion: k is small, ~30), slots until the end.
  const auto worst = [&] { return out.size() < count ? bound : out.back().squared_distance; };
  const Query4 q4(query);
  descend(
      0, query,
      [&](std::int32_t b0, std::int32_t b1) {
        for (std::int32_t b = b0; b < b1; ++b) {
          const Block& blk = blocks_[static_cast<size_t>(b)];
          const Eigen::Array4f d =
              (blk.x - q4.x).square() + (blk.y - q4.y).square() + (blk.z - q4.z).square();
          for (int lane = 0; lane < 4; ++lane) {
            if (!(d[lane] < worst())) continue;
            if (out.size() == count) out.pop_back();
            size_t i = out.size();
            out.push_back({d[lane], 4 * b + lane});
            while (i > 0 && out[i - 1].squared_distance > d[lane]) {
              out[i] = out[i - 1];
              --i;
            }
            out[i] = {d[lane], 4 * b + lane};
          }
        }
      },
      worst);
  for (Neighbor& n : out) n.index = index_[static_cast<size_t>(n.index)];
}

}  // namespace tactex::solvers::detail

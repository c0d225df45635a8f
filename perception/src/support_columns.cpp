#include <tactex/perception/support_columns.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace tactex::perception {

namespace {

struct Cell {
  float height = std::numeric_limits<float>::infinity();  // of the lowest point, above the plane
  Eigen::Vector3f lowest = Eigen::Vector3f::Zero();
  std::int64_t i = 0, j = 0;  // grid index
};

std::int64_t key(std::int64_t i, std::int64_t j) { return (i << 32) ^ (j & 0xffffffffLL); }

/// Whether the side x side square of a W x H 0/1 image with its top-left corner at (u, v) is all
/// set (a square reaching past the image is not): one window of an erosion.
bool squareSet(const std::vector<std::uint8_t>& image, int W, int H, int u, int v, int side) {
  if (u < 0 || v < 0 || u + side > W || v + side > H) return false;
  for (int b = v; b < v + side; ++b)
    for (int a = u; a < u + side; ++a)
      if (!image[static_cast<size_t>(b) * static_cast<size_t>(W) + static_cast<size_t>(a)]) return false;
  return true;
}

}  // namespace

Plane planeInFrame(const Plane& plane_a, const Eigen::Isometry3d& T_a_b) {
  // n . (R p_b + t) + d = (R^T n) . p_b + (n . t + d)
  Plane b;
  b.normal = T_a_b.linear().transpose() * plane_a.normal;
  b.d = plane_a.normal.dot(T_a_b.translation()) + plane_a.d;
  return b;
}

std::vector<Eigen::Vector3f> supportColumns(const std::vector<Eigen::Vector3f>& points_obj, const Plane& plane_obj,
                                            double step) {
  if (!(std::isfinite(step) && step > 0.0)) throw std::invalid_argument("supportColumns: step must be positive");
  if (!(std::abs(plane_obj.normal.norm() - 1.0) < 1e-6))
    throw std::invalid_argument("supportColumns: the plane's normal must be a unit vector");
  const Eigen::Vector3d n = plane_obj.normal;
  // Two in-plane axes: the footprint's grid.
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::unordered_map<std::int64_t, Cell> cells;
  cells.reserve(points_obj.size());
  for (const Eigen::Vector3f& p : points_obj) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d q = p.cast<double>();
    const double h = n.dot(q) + plane_obj.d;
    if (!(h > 0.0)) continue;
    const auto i = static_cast<std::int64_t>(std::floor(e1.dot(q) / step));
    const auto j = static_cast<std::int64_t>(std::floor(e2.dot(q) / step));
    Cell& c = cells[key(i, j)];
    if (h < c.height) c.height = static_cast<float>(h), c.lowest = p, c.i = i, c.j = j;
  }
  // The rim is found on cells twice as wide: at equal spacing, samples and cells alias, and cells of
  // one step leave rows of holes inside the footprint.
  const auto coarse = [](std::int64_t i) { return i >= 0 ? i / 2 : -((1 - i) / 2); };  // floor(i / 2)
  std::unordered_map<std::int64_t, float> wide;  // the lowest height in each wide cell
  for (const auto& [k, c] : cells) {
    const auto [it, added] = wide.emplace(key(coarse(c.i), coarse(c.j)), c.height);
    if (!added) it->second = std::min(it->second, c.height);
  }
  const auto occupied = [&](std::int64_t i, std::int64_t j) { return wide.count(key(i, j)) > 0; };
  // Outside the footprint: an empty wide cell with fewer than 5 of its 8 neighbours occupied (a hole
  // among sparse points is not).
  const auto outside = [&](std::int64_t i, std::int64_t j) {
    if (occupied(i, j)) return false;
    int around = 0;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj) around += (di || dj) && occupied(i + di, j + dj);
    return around < 5;
  };
  const auto onRim = [&](std::int64_t i, std::int64_t j) {
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        if ((di || dj) && outside(i + di, j + dj)) return true;
    return false;
  };
  std::vector<Eigen::Vector3f> out;
  const Eigen::Vector3f down = -n.cast<float>();
  for (const auto& [k, c] : cells) {
    // From the lowest point of the wide cell: what lies above it, within a wide cell, the model holds.
    const float from = wide.at(key(coarse(c.i), coarse(c.j)));
    if (!(from > step) || !onRim(coarse(c.i), coarse(c.j))) continue;
    const Eigen::Vector3f top = c.lowest + down * (c.height - from);
    // Down to the plane: the last point within one step of it.
    const int n_steps = static_cast<int>(std::floor(from / step));
    for (int s = 1; s <= n_steps; ++s) out.push_back(top + down * static_cast<float>(s * step));
  }
  return out;
}

std::string SupportFillSettings::validate() const {
  if (!(support_margin >= 0.0)) return "support_margin must be >= 0";
  if (!(depth_tolerance >= 0.0)) return "depth_tolerance must be >= 0";
  if (min_dark_width < 1) return "min_dark_width must be at least 1";
  if (!(foot_object_band > 0.0)) return "foot_object_band must be positive";
  if (foot_support_ring < 1 || foot_min_pixels < 1) return "foot_support_ring and foot_min_pixels must be at least 1";
  return {};
}

void fillToSupport(ProjectedMask& out, const ProjectedMask& below, const Observation& view, const Plane& plane,
                   const SupportFillSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("SupportFillSettings: " + problem);
  const int W = out.mask.width, H = out.mask.height;
  if (!below.mask.sameSize(W, H) || !below.depth.sameSize(W, H) || !out.depth.sameSize(W, H) || view.width() != W ||
      view.height() != H || view.cloud.points.size() != out.mask.size())
    throw std::invalid_argument("fillToSupport: the mask, the columns' projection and the view differ in size");
  const float tolerance = static_cast<float>(settings.depth_tolerance);
  const Eigen::Vector3f normal = plane.normal.cast<float>();
  const float d = static_cast<float>(plane.d), margin = static_cast<float>(settings.support_margin);
  std::vector<std::uint8_t> dark(out.mask.size(), 0);  // column pixels the view did not measure
  std::vector<size_t> foot;  // column pixels colour decides: at the support's height, at the column's depth (then unmeasured ones)
  int u0 = W, u1 = -1, v0 = H, v1 = -1;   // of the dark pixels
  int bu0 = W, bu1 = -1, bv0 = H, bv1 = -1;  // of the columns' pixels
  // The columns' silhouette less a pixel: it overhangs the object's by its noise.
  const auto inner = [&](int u, int v) { return squareSet(below.mask.data, W, H, u - 1, v - 1, 3); };
  const auto take = [&](size_t i) {
    out.mask.data[i] = 1;
    ++out.pixels;
    if (out.depth.data[i] == 0.0f) out.depth.data[i] = below.depth.data[i];
  };
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
      if (!below.mask.data[i]) continue;
      bu0 = std::min(bu0, u), bu1 = std::max(bu1, u), bv0 = std::min(bv0, v), bv1 = std::max(bv1, v);
      if (out.mask.data[i]) continue;
      if (view.unmeasured(i)) {
        if (!inner(u, v)) continue;
        dark[i] = 1;
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      } else if (view.reliable(i)) {
        const Eigen::Vector3f& p = view.cloud.points[i];
        if (!p.allFinite() || std::abs(view.frame.depth.data[i] - below.depth.data[i]) > tolerance) continue;
        if (normal.dot(p) + d > margin) take(i);
        else if (settings.by_color && inner(u, v)) foot.push_back(i);
      }
    }
  // Opening of the dark pixels by a square of min_dark_width: those within a full square of them.
  const int side = settings.min_dark_width;
  std::vector<std::uint8_t> opened(dark.size(), 0);
  for (int v = v0; v + side - 1 <= v1; ++v)  // (u, v): the square's top-left corner
    for (int u = u0; u + side - 1 <= u1; ++u) {
      if (!squareSet(dark, W, H, u, v, side)) continue;
      for (int dv = 0; dv < side; ++dv)
        for (int du = 0; du < side; ++du) opened[static_cast<size_t>(v + dv) * static_cast<size_t>(W) + static_cast<size_t>(u + du)] = 1;
    }
  for (size_t i = 0; i < opened.size(); ++i)
    if (opened[i] && !out.mask.data[i]) take(i);
  if (settings.by_color)  // the unmeasured column pixels the width rule left: by colour too
    for (int v = std::max(0, bv0); v <= bv1; ++v)
      for (int u = std::max(0, bu0); u <= bu1; ++u) {
        const size_t i = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
        if (below.mask.data[i] && !out.mask.data[i] && view.unmeasured(i)) foot.push_back(i);
      }
  if (foot.empty() || !view.frame.color.sameSize(W, H)) return;  // no colour: no decision
  // By colour (see the header).
  const auto height = [&](size_t i) { return normal.dot(view.cloud.points[i]) + d; };
  Eigen::Vector3d object_sum = Eigen::Vector3d::Zero(), support_sum = Eigen::Vector3d::Zero();
  int object_n = 0, support_n = 0;
  const auto rgb = [&](size_t i) {
    const Rgb8& c = view.frame.color.data[i];
    return Eigen::Vector3d(c.r, c.g, c.b);
  };
  const int grow = settings.foot_support_ring;
  const float band = static_cast<float>(settings.foot_object_band);
  for (int v = std::max(0, bv0 - grow); v <= std::min(H - 1, bv1 + grow); ++v)
    for (int u = std::max(0, bu0 - grow); u <= std::min(W - 1, bu1 + grow); ++u) {
      const size_t i = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
      if (!view.reliable(i) || !view.cloud.points[i].allFinite()) continue;
      const float h = height(i);  // (foot holds unmeasured pixels too: only measured ones are averaged)
      if (out.mask.data[i] && h > margin && h <= margin + band) object_sum += rgb(i), ++object_n;
      else if (!out.mask.data[i] && !below.mask.data[i] && std::abs(h) <= margin) support_sum += rgb(i), ++support_n;
    }
  if (object_n < settings.foot_min_pixels || support_n < settings.foot_min_pixels) return;
  const Eigen::Vector3d object_color = object_sum / object_n, support_color = support_sum / support_n;
  for (const size_t i : foot)
    if ((rgb(i) - object_color).squaredNorm() < (rgb(i) - support_color).squaredNorm()) take(i);
}

}  // namespace tactex::perception

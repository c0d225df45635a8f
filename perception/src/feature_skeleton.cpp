// rock paper Sec. 2 (end) and Sec. 4: each feature region as the 3-D polygonal approximation of its
// skeleton (notebooks_docs/rocks.md, "Features", item 4).

#include <tactex/perception/feature_skeleton.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

namespace {

// The 8 neighbours clockwise from north: Zhang & Suen's P2 (N), P3 (NE), P4 (E), ..., P9 (NW).
constexpr std::array<int, 8> kRingDx = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr std::array<int, 8> kRingDy = {-1, -1, 0, 1, 1, 1, 0, -1};

/// A region's binary mask in its bounding box, with an empty one-pixel border (so every foreground
/// pixel has all 8 neighbours inside the mask).
struct Mask {
  int w = 0, h = 0;
  std::vector<std::uint8_t> m;
  std::array<int, 8> ring{};     // index offsets of the ring neighbours
  std::array<int, 8> scan{};     // index offsets of the neighbours in raster order (deterministic tracing)

  Mask(int width, int height) : w(width), h(height), m(static_cast<size_t>(width) * static_cast<size_t>(height), 0) {
    for (size_t k = 0; k < 8; ++k) ring[k] = kRingDy[k] * w + kRingDx[k];
    size_t k = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dx != 0 || dy != 0) scan[k++] = dy * w + dx;
  }
  bool on(int i) const { return m[static_cast<size_t>(i)] != 0; }
  /// Ring neighbours of pixel i as bits: bit k set when neighbour k (kRingDx/Dy order) is foreground.
  unsigned ringBits(int i) const {
    unsigned bits = 0;
    for (size_t k = 0; k < 8; ++k)
      if (on(i + ring[k])) bits |= 1u << k;
    return bits;
  }
  int degree(int i) const {
    int n = 0;
    for (const int o : scan) n += on(i + o) ? 1 : 0;
    return n;
  }
};

bool bit(unsigned bits, size_t k) { return ((bits >> (k % 8)) & 1u) != 0; }

int bitCount(unsigned bits) {
  int n = 0;
  for (; bits != 0; bits &= bits - 1) ++n;
  return n;
}

/// Zhang & Suen's A(P1): the number of 0 -> 1 transitions around the ring P2, P3, ..., P9, P2.
int transitions(unsigned bits) {
  int a = 0;
  for (size_t k = 0; k < 8; ++k) a += (!bit(bits, k) && bit(bits, k + 1)) ? 1 : 0;
  return a;
}

/// Yokoi's 8-connectivity number: 1 when deleting the pixel changes no topology (a simple pixel:
/// 8-connected foreground, 4-connected background).
int connectivity8(unsigned bits) {
  int n = 0;
  for (size_t k = 0; k < 8; k += 2) {
    const int a = bit(bits, k) ? 0 : 1, b = bit(bits, k + 1) ? 0 : 1, c = bit(bits, k + 2) ? 0 : 1;
    n += a - a * b * c;
  }
  return n;
}

/// Zhang & Suen's parallel thinning (CACM 27(3), 1984). The two sub-iterations flag pixels in
/// parallel, as published; the flagged pixels are then deleted in raster order, each only if it still
/// has >= 2 neighbours and one 0 -> 1 transition at that moment. This guard keeps the parallel
/// algorithm's well-known loss of 2 x 2 squares and 2-pixel-thick diagonals from erasing a region.
void zhangSuen(Mask& mask) {
  std::vector<int> flagged;
  for (bool changed = true; changed;) {
    changed = false;
    for (int step = 0; step < 2; ++step) {
      flagged.clear();
      for (int i = 0; i < static_cast<int>(mask.m.size()); ++i) {
        if (!mask.on(i)) continue;
        const unsigned p = mask.ringBits(i);
        const int b = bitCount(p);
        if (b < 2 || b > 6 || transitions(p) != 1) continue;
        // P2 = bit 0 (N), P4 = bit 2 (E), P6 = bit 4 (S), P8 = bit 6 (W).
        const bool p2 = bit(p, 0), p4 = bit(p, 2), p6 = bit(p, 4), p8 = bit(p, 6);
        const bool remove = step == 0 ? !(p2 && p4 && p6) && !(p4 && p6 && p8) : !(p2 && p4 && p8) && !(p2 && p6 && p8);
        if (remove) flagged.push_back(i);
      }
      for (const int i : flagged) {
        const unsigned p = mask.ringBits(i);
        if (bitCount(p) < 2 || transitions(p) != 1) continue;
        mask.m[static_cast<size_t>(i)] = 0;
        changed = true;
      }
    }
  }
}

/// Makes the skeleton 8-minimal: deletes, in raster order until nothing changes, every pixel that is
/// simple and not an end point. Zhang-Suen leaves 4-connected staircases whose corner pixels would
/// read as false junctions; this turns them into diagonal steps. Lines and junctions stay.
void cleanUp(Mask& mask) {
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < static_cast<int>(mask.m.size()); ++i) {
      if (!mask.on(i)) continue;
      if (mask.degree(i) < 2 || connectivity8(mask.ringBits(i)) != 1) continue;
      mask.m[static_cast<size_t>(i)] = 0;
      changed = true;
    }
  }
}

/// A pixel chain of the skeleton: from a node (end point or junction) to a node, or a closed loop.
struct Chain {
  std::vector<int> pixels;  // mask indices; a closed loop repeats its first pixel at the end
};

struct Graph {
  std::vector<int> degree;   // per mask pixel, 8-neighbours on the skeleton (-1 off it)
  std::vector<int> cluster;  // junction cluster id per mask pixel, -1 elsewhere
  int clusters = 0;
  std::vector<Chain> chains;
};

/// Traces the skeleton into chains between end points and junctions (8-connected clusters of
/// pixels with >= 3 neighbours), then the remaining loops. Raster order throughout.
Graph trace(const Mask& mask) {
  Graph g;
  const int n = static_cast<int>(mask.m.size());
  g.degree.assign(static_cast<size_t>(n), -1);
  g.cluster.assign(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i)
    if (mask.on(i)) g.degree[static_cast<size_t>(i)] = mask.degree(i);
  const auto deg = [&](int i) { return g.degree[static_cast<size_t>(i)]; };
  std::vector<int> stack;
  for (int i = 0; i < n; ++i) {
    if (deg(i) < 3 || g.cluster[static_cast<size_t>(i)] >= 0) continue;
    const int id = g.clusters++;
    g.cluster[static_cast<size_t>(i)] = id;
    stack.assign(1, i);
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      for (const int o : mask.scan) {
        const int j = c + o;
        if (deg(j) >= 3 && g.cluster[static_cast<size_t>(j)] < 0) {
          g.cluster[static_cast<size_t>(j)] = id;
          stack.push_back(j);
        }
      }
    }
  }
  std::vector<std::uint8_t> visited(static_cast<size_t>(n), 0);
  const auto nextAlong = [&](int cur, int prev) {
    for (const int o : mask.scan) {
      const int j = cur + o;
      if (j != prev && mask.on(j)) return j;
    }
    return -1;
  };
  for (int i = 0; i < n; ++i) {
    if (deg(i) < 0 || deg(i) == 2 || deg(i) == 0) continue;  // nodes: end points and junction pixels
    for (const int o : mask.scan) {
      const int j = i + o;
      if (!mask.on(j)) continue;
      if (deg(j) == 2) {
        if (visited[static_cast<size_t>(j)]) continue;
        Chain chain;
        chain.pixels = {i, j};
        visited[static_cast<size_t>(j)] = 1;
        int prev = i, cur = j;
        for (;;) {
          const int next = nextAlong(cur, prev);
          if (next < 0) break;
          chain.pixels.push_back(next);
          if (deg(next) != 2 || visited[static_cast<size_t>(next)]) break;
          visited[static_cast<size_t>(next)] = 1;
          prev = cur, cur = next;
        }
        g.chains.push_back(std::move(chain));
      } else if (j > i && !(deg(i) >= 3 && deg(j) >= 3)) {  // adjacent nodes (not one junction cluster): once
        g.chains.push_back(Chain{{i, j}});
      }
    }
  }
  for (int i = 0; i < n; ++i) {  // loops: components of 2-neighbour pixels only
    if (deg(i) != 2 || visited[static_cast<size_t>(i)]) continue;
    Chain chain;
    chain.pixels = {i};
    visited[static_cast<size_t>(i)] = 1;
    int prev = -1, cur = i;
    for (;;) {
      const int next = nextAlong(cur, prev);
      if (next < 0) break;
      chain.pixels.push_back(next);
      if (next == i || visited[static_cast<size_t>(next)]) break;
      visited[static_cast<size_t>(next)] = 1;
      prev = cur, cur = next;
    }
    g.chains.push_back(std::move(chain));
  }
  return g;
}

/// Drops the spurs: chains from an end point to a junction with fewer than min_pixels pixels besides
/// the junction's. A junction keeps at least two branches (its longest spurs if need be), so pruning
/// never eats a short isolated piece. Returns whether any pixel was removed.
bool pruneSpurs(Mask& mask, const Graph& g, int min_pixels) {
  const auto deg = [&](int i) { return g.degree[static_cast<size_t>(i)]; };
  std::vector<int> ends(static_cast<size_t>(g.clusters), 0);
  std::vector<std::vector<size_t>> spurs(static_cast<size_t>(g.clusters));
  for (size_t c = 0; c < g.chains.size(); ++c) {
    const std::vector<int>& p = g.chains[c].pixels;
    const int a = p.front(), b = p.back();
    if (deg(a) >= 3) ++ends[static_cast<size_t>(g.cluster[static_cast<size_t>(a)])];
    if (deg(b) >= 3) ++ends[static_cast<size_t>(g.cluster[static_cast<size_t>(b)])];
    const bool spur = (deg(a) >= 3 && deg(b) == 1) || (deg(a) == 1 && deg(b) >= 3);
    if (spur && static_cast<int>(p.size()) - 1 < min_pixels)
      spurs[static_cast<size_t>(g.cluster[static_cast<size_t>(deg(a) >= 3 ? a : b)])].push_back(c);
  }
  bool removed = false;
  for (size_t k = 0; k < spurs.size(); ++k) {
    std::vector<size_t>& s = spurs[k];
    const int others = ends[k] - static_cast<int>(s.size());
    if (others < 2) {  // keep the longest spurs so that the junction keeps two branches
      std::stable_sort(s.begin(), s.end(), [&](size_t x, size_t y) { return g.chains[x].pixels.size() > g.chains[y].pixels.size(); });
      s.erase(s.begin(), s.begin() + std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(s.size()), 2 - others));
    }
    for (const size_t c : s)
      for (const int i : g.chains[c].pixels)
        if (deg(i) < 3) {
          mask.m[static_cast<size_t>(i)] = 0;
          removed = true;
        }
  }
  return removed;
}

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d* closest = nullptr) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d q = a + t * ab;
  if (closest) *closest = q;
  return (p - q).norm();
}

/// Douglas-Peucker in 3-D (iterative; the first farthest point splits). A closed run (last == first)
/// splits first at the point farthest from its start, since its first "segment" is a point.
std::vector<Eigen::Vector3d> douglasPeucker(const std::vector<Eigen::Vector3d>& pts, double tolerance) {
  const size_t n = pts.size();
  if (n <= 2) return pts;
  std::vector<std::uint8_t> keep(n, 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<size_t, size_t>> stack = {{0, n - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1.0;
    size_t at = a;
    for (size_t i = a + 1; i < b; ++i) {
      const double d = segmentDistance(pts[i], pts[a], pts[b]);
      if (d > worst) worst = d, at = i;
    }
    if (at == a || !(worst > tolerance)) continue;
    keep[at] = 1;
    stack.push_back({at, b});
    stack.push_back({a, at});
  }
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(pts[i]);
  return out;
}

}  // namespace

std::string SkeletonSettings::validate() const {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) return "tolerance must be finite and >= 0";
  if (min_pixels < 0) return "min_pixels must be >= 0";
  return "";
}

FeatureSkeleton skeletonizeFeatures(const RangeImage& image, const RockFeatures& features, const SkeletonSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("SkeletonSettings: " + problem);
  if (const std::string problem = image.validate(); !problem.empty())
    throw std::invalid_argument("skeletonizeFeatures: " + problem);
  const int W = image.width(), H = image.height();
  const bool have_kinds = !features.kinds.empty();
  if (have_kinds && !features.kinds.sameSize(W, H))
    throw std::invalid_argument("skeletonizeFeatures: the features' kinds image differs in size from the range image");
  const auto t0 = std::chrono::steady_clock::now();

  const Image<Eigen::Vector3f> points = image.points();
  // Offsets within the search radius, nearest first (ties: raster order), for pixels without range.
  std::vector<std::pair<int, int>> offsets;
  const int R = kSkeletonRangeSearchRadius;
  for (int dv = -R; dv <= R; ++dv)
    for (int du = -R; du <= R; ++du)
      if (du * du + dv * dv <= R * R) offsets.emplace_back(du, dv);
  std::stable_sort(offsets.begin(), offsets.end(), [](const auto& a, const auto& b) {
    return a.first * a.first + a.second * a.second < b.first * b.first + b.second * b.second;
  });
  /// The measured pixel standing for pixel (u, v): itself when measured, else the nearest measured one.
  const auto source = [&](int u, int v) {
    for (const auto& [du, dv] : offsets) {
      const int uu = u + du, vv = v + dv;
      if (points.contains(uu, vv) && points(uu, vv).allFinite()) return vv * W + uu;
    }
    return -1;
  };

  FeatureSkeleton out;
  out.skeleton = Image<std::uint8_t>(W, H, 0);
  for (size_t r = 0; r < features.regions.size(); ++r) {
    const FeatureRegion& region = features.regions[r];
    if (region.pixels.empty()) continue;
    int u0 = W, v0 = H, u1 = -1, v1 = -1;
    for (const int i : region.pixels) {
      if (i < 0 || i >= W * H) throw std::invalid_argument("skeletonizeFeatures: region pixel outside the image");
      u0 = std::min(u0, i % W), u1 = std::max(u1, i % W), v0 = std::min(v0, i / W), v1 = std::max(v1, i / W);
    }
    Mask mask(u1 - u0 + 3, v1 - v0 + 3);
    const auto local = [&](int i) { return (i / W - v0 + 1) * mask.w + (i % W - u0 + 1); };
    const auto global = [&](int j, int& u, int& v) { u = j % mask.w + u0 - 1, v = j / mask.w + v0 - 1; };
    for (const int i : region.pixels) mask.m[static_cast<size_t>(local(i))] = 1;

    zhangSuen(mask);
    cleanUp(mask);
    Graph g = trace(mask);
    for (int pass = 0; pass < 64 && settings.min_pixels > 0 && pruneSpurs(mask, g, settings.min_pixels); ++pass) {
      cleanUp(mask);
      g = trace(mask);
    }
    for (int j = 0; j < static_cast<int>(mask.m.size()); ++j)
      if (mask.on(j)) {
        int u, v;
        global(j, u, v);
        out.skeleton(u, v) = 1;
      }

    for (const Chain& chain : g.chains) {
      const std::vector<int>& pix = chain.pixels;
      const bool closed = pix.size() > 2 && pix.front() == pix.back();
      const size_t m = closed ? pix.size() - 1 : pix.size();
      std::vector<int> src(m), where(m);
      for (size_t k = 0; k < m; ++k) {
        int u, v;
        global(pix[k], u, v);
        where[k] = v * W + u;
        src[k] = source(u, v);
      }
      // Runs of consecutive pixels with a point; a pixel without one splits the chain. A closed loop
      // with such a pixel is opened there.
      size_t start = 0;
      bool loop = closed;
      if (closed)
        for (size_t k = 0; k < m; ++k)
          if (src[k] < 0) {
            start = k, loop = false;
            break;
          }
      const size_t count = closed ? m + (loop ? 1 : 0) : m;
      std::vector<int> run_src, run_pix;
      const auto flush = [&] {
        std::vector<Eigen::Vector3d> pts;
        std::uint8_t kinds = 0;
        for (size_t k = 0; k < run_src.size(); ++k) {
          if (pts.empty() || run_src[k] != run_src[k - 1])
            pts.push_back(points.data[static_cast<size_t>(run_src[k])].cast<double>());
          kinds |= have_kinds ? features.kinds.data[static_cast<size_t>(run_pix[k])] : region.kinds;
        }
        run_src.clear(), run_pix.clear();
        size_t distinct = 0;
        for (size_t k = 0; k < pts.size() && distinct < 2; ++k)
          if (k == 0 || pts[k] != pts[0]) ++distinct;
        if (distinct < 2) return;
        FeaturePolyline line;
        line.region = static_cast<int>(r);
        line.kinds = kinds;
        line.points = douglasPeucker(pts, settings.tolerance);
        out.polylines.push_back(std::move(line));
      };
      for (size_t s = 0; s < count; ++s) {
        const size_t k = (start + s) % m;
        if (src[k] < 0) {
          flush();
          continue;
        }
        run_src.push_back(src[k]);
        run_pix.push_back(where[k]);
      }
      flush();
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

PolylineProjection projectOnPolylines(const std::vector<FeaturePolyline>& polylines, const Eigen::Vector3d& p) {
  PolylineProjection best{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()),
                          std::numeric_limits<double>::infinity(), -1};
  for (size_t l = 0; l < polylines.size(); ++l) {
    const std::vector<Eigen::Vector3d>& pts = polylines[l].points;
    for (size_t k = 0; k < pts.size(); ++k) {
      if (k + 1 == pts.size() && k > 0) break;
      Eigen::Vector3d q;
      const double d = segmentDistance(p, pts[k], pts[std::min(k + 1, pts.size() - 1)], &q);
      if (d < best.distance) best = {q, d, static_cast<int>(l)};
    }
  }
  return best;
}

}  // namespace tactex::perception

// rock paper Sec. 4, Eq. (7)-(16): deformable surfaces (notebooks_docs/rocks.md, "Deformable surfaces").

#include <tactex/perception/deformable_surface.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace tactex::perception {

namespace {

using Vec3 = Eigen::Vector3d;
using Points = std::vector<Vec3>;

/// A static 3-D tree for closest-point queries (median splits on the widest axis of each node).
class KdTree {
 public:
  explicit KdTree(const Points& points) : points_(points), index_(points.size()) {
    std::iota(index_.begin(), index_.end(), size_t{0});
    nodes_.reserve(2 * points.size() / kLeaf + 2);
    if (!points.empty()) build(0, points.size());
  }

  /// Index of the closest point within `max_distance`, or -1.
  long nearest(const Vec3& q, double max_distance, double* distance) const {
    long best = -1;
    double best2 = max_distance * max_distance;
    if (!nodes_.empty()) search(0, q, best, best2);
    *distance = best >= 0 ? std::sqrt(best2) : std::numeric_limits<double>::infinity();
    return best;
  }

 private:
  static constexpr size_t kLeaf = 8;
  struct Node {
    size_t begin = 0, end = 0;  // index_ range
    int axis = -1;              // -1: leaf
    double split = 0.0;
    size_t left = 0, right = 0;
    Vec3 lo, hi;                // bounding box
  };

  size_t build(size_t begin, size_t end) {
    const size_t id = nodes_.size();
    nodes_.emplace_back();
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (size_t k = begin; k < end; ++k) {
      lo = lo.cwiseMin(points_[index_[k]]);
      hi = hi.cwiseMax(points_[index_[k]]);
    }
    nodes_[id].begin = begin, nodes_[id].end = end, nodes_[id].lo = lo, nodes_[id].hi = hi;
    if (end - begin <= kLeaf) return id;
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const size_t mid = begin + (end - begin) / 2;
    std::nth_element(index_.begin() + static_cast<std::ptrdiff_t>(begin), index_.begin() + static_cast<std::ptrdiff_t>(mid),
                     index_.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](size_t a, size_t b) { return points_[a][axis] < points_[b][axis]; });
    const size_t left = build(begin, mid);
    const size_t right = build(mid, end);
    nodes_[id].axis = axis;
    nodes_[id].split = points_[index_[mid]][axis];
    nodes_[id].left = left, nodes_[id].right = right;
    return id;
  }

  static double boxDistance2(const Node& n, const Vec3& q) {
    return (q.cwiseMax(n.lo).cwiseMin(n.hi) - q).squaredNorm();
  }

  void search(size_t id, const Vec3& q, long& best, double& best2) const {
    const Node& n = nodes_[id];
    if (boxDistance2(n, q) >= best2) return;
    if (n.axis < 0) {
      for (size_t k = n.begin; k < n.end; ++k) {
        const double d2 = (points_[index_[k]] - q).squaredNorm();
        if (d2 < best2) best2 = d2, best = static_cast<long>(index_[k]);
      }
      return;
    }
    const bool left_first = q[n.axis] < n.split;
    search(left_first ? n.left : n.right, q, best, best2);
    search(left_first ? n.right : n.left, q, best, best2);
  }

  const Points& points_;
  std::vector<size_t> index_;
  std::vector<Node> nodes_;
};

/// Each vertex's neighbours (sorted) from the triangles.
std::vector<std::vector<int>> vertexNeighbours(const TriangleMesh& mesh) {
  std::vector<std::vector<int>> nb(mesh.vertices.size());
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      nb[static_cast<size_t>(t[k])].push_back(t[(k + 1) % 3]);
      nb[static_cast<size_t>(t[k])].push_back(t[(k + 2) % 3]);
    }
  for (std::vector<int>& n : nb) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return nb;
}

/// The umbrella operator: the discrete Laplacian on the triangulated sphere (mean of the neighbours
/// minus the vertex). It stands for r_ee + r_xx of rock paper Eq. (14), the parameter space being the
/// icosphere's (almost uniform) vertex lattice with unit spacing.
void umbrella(const std::vector<std::vector<int>>& nb, const Points& x, Points& out) {
  out.resize(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    Vec3 s = Vec3::Zero();
    for (const int j : nb[i]) s += x[static_cast<size_t>(j)];
    out[i] = s / static_cast<double>(nb[i].size()) - x[i];
  }
}

/// Area-weighted unit vertex normals.
void vertexNormals(const Points& r, const std::vector<Eigen::Vector3i>& triangles, Points& out) {
  out.assign(r.size(), Vec3::Zero());
  for (const Eigen::Vector3i& t : triangles) {
    const Vec3& a = r[static_cast<size_t>(t[0])];
    const Vec3 nt = (r[static_cast<size_t>(t[1])] - a).cross(r[static_cast<size_t>(t[2])] - a);
    for (int k = 0; k < 3; ++k) out[static_cast<size_t>(t[k])] += nt;
  }
  for (Vec3& v : out) {
    const double len = v.norm();
    v = len > 0 ? Vec3(v / len) : Vec3::Zero();
  }
}

TriangleMesh toMesh(const Points& r, const std::vector<Eigen::Vector3i>& triangles) {
  TriangleMesh m;
  m.vertices.reserve(r.size());
  for (const Vec3& p : r) m.vertices.push_back(p.cast<float>());
  m.triangles = triangles;
  return m;
}

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

TriangleMesh icosphere(int subdivisions) {
  if (subdivisions < 0 || subdivisions > 7) throw std::invalid_argument("icosphere: subdivisions must be in 0..7");
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  Points v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
              {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (Vec3& p : v) p.normalize();
  std::vector<Eigen::Vector3i> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto mid = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      v.push_back((v[static_cast<size_t>(a)] + v[static_cast<size_t>(b)]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      midpoints.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(4 * t.size());
    for (const Eigen::Vector3i& f : t) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.emplace_back(f[0], ab, ca);
      next.emplace_back(f[1], bc, ab);
      next.emplace_back(f[2], ca, bc);
      next.emplace_back(ab, bc, ca);
    }
    t = std::move(next);
  }
  return toMesh(v, t);
}

std::string DeformableSurfaceSettings::validate() const {
  if (subdivisions < 0 || subdivisions > 6) return "subdivisions must be in 0..6";
  if (!(initial_radius > 0)) return "initial_radius must be > 0";
  if (!(w1 >= 0 && w1 < 2)) return "w1 must be in [0, 2)";
  if (!(w2 >= 0 && w2 < 1)) return "w2 must be in [0, 1)";
  if (!(K >= 0 && K < 1)) return "K must be in [0, 1)";
  if (!(r0 > 0)) return "r0 must be > 0";
  if (t0 < 1) return "t0 must be >= 1";
  if (!(sigmoid_width > 0)) return "sigmoid_width must be > 0";
  if (!(terrain_gain >= 0) || !std::isfinite(terrain_gain)) return "terrain_gain must be >= 0";
  if (!(D > 0)) return "D must be > 0";
  if (!(reach > D)) return "reach must be > D";
  if (!(tangential_terrain >= 0 && tangential_terrain <= 1)) return "tangential_terrain must be in [0, 1]";
  if (!(back_reach >= 0)) return "back_reach must be >= 0";
  if (!(point_pull >= 0 && point_pull <= 1)) return "point_pull must be in [0, 1]";
  if (!(damping >= 0 && damping <= 1)) return "damping must be in [0, 1]";
  if (!(max_step > 0)) return "max_step must be > 0";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(tolerance > 0)) return "tolerance must be > 0";
  return {};
}

double featureAttenuation(double t, double distance, const DeformableSurfaceSettings& s) {
  // rock paper Eq. (11): S = sigma(1 - t / t0 - |r - r(F)|^2 / r0^2); our sigma is a logistic centred
  // on 1/2 so that S is ~1 at t = 0 on the feature and ~0 at t = t0 or at the cutoff r0.
  const double x = 1.0 - t / s.t0 - distance * distance / (s.r0 * s.r0);
  return 1.0 / (1.0 + std::exp(-(x - 0.5) / s.sigmoid_width));
}

DeformableSurfaceResult fitDeformableSurface(const std::vector<Eigen::Vector3d>& terrain_points,
                                             const std::vector<FeaturePolyline>& features,
                                             const Eigen::Vector3d& start, const DeformableSurfaceSettings& s) {
  const auto t_begin = std::chrono::steady_clock::now();
  if (const std::string e = s.validate(); !e.empty()) throw std::invalid_argument("fitDeformableSurface: " + e);
  if (!start.allFinite()) throw std::invalid_argument("fitDeformableSurface: non-finite start");
  for (const Vec3& p : terrain_points)
    if (!p.allFinite()) throw std::invalid_argument("fitDeformableSurface: non-finite terrain point");

  // Each feature F of Eq. (10) is one region's set of segments (polylines with the same region).
  std::map<int, std::vector<FeaturePolyline>> by_region;
  for (const FeaturePolyline& f : features)
    if (!f.points.empty()) by_region[f.region].push_back(f);
  std::vector<std::vector<FeaturePolyline>> feature_sets;
  for (auto& [region, set] : by_region) feature_sets.push_back(std::move(set));

  // The initial surface r_i = C + R u_i on the icosahedron tessellation (rock paper Sec. 4, step 1).
  const TriangleMesh unit = icosphere(s.subdivisions);
  const std::vector<std::vector<int>> nb = vertexNeighbours(unit);
  const size_t n = unit.vertices.size();
  Points r(n);
  for (size_t i = 0; i < n; ++i) r[i] = start + s.initial_radius * unit.vertices[i].cast<double>().normalized();
  Points r_prev = r, lap, lap2, force(n), pull(n), normal(n);
  std::vector<int> pulls(n, 0);

  DeformableSurfaceResult result;
  auto snapshot = [&](int t) {
    if (!s.keep_snapshots) return;
    result.snapshots.push_back(toMesh(r, unit.triangles));
    result.snapshot_iterations.push_back(t);
  };
  snapshot(0);

  const bool no_data = terrain_points.empty() && feature_sets.empty();
  const KdTree tree(terrain_points);
  int t = 0;
  double last_step = 0.0, last_mean = 0.0;
  bool converged = false;
  while (!no_data && t < s.max_iterations) {
    // Smoothness, rock paper Eq. (9) -> (14): w1 (r_ee + r_xx) - w2 (r_eeee + 2 r_eexx + r_xxxx), the
    // Laplacian and the bi-Laplacian by the umbrella operator.
    umbrella(nb, r, lap);
    umbrella(nb, lap, lap2);
    for (size_t i = 0; i < n; ++i) force[i] = s.w1 * lap[i] - s.w2 * lap2[i];
    // Features, rock paper Eq. (10)-(11) -> (14): the spring K S (r(F) - r), for t < t0 only (S < 0.7 %
    // afterwards with the default sigmoid).
    if (t < s.t0 && s.K > 0)
      for (size_t i = 0; i < n; ++i)
        for (const std::vector<FeaturePolyline>& set : feature_sets) {
          const PolylineProjection pr = projectOnPolylines(set, r[i]);
          if (!(pr.distance < s.r0)) continue;
          const double S = featureAttenuation(t, pr.distance, s);
          double k = S;
          if (s.attenuation_gradient) {
            // The S1 term: -d(S)/d|r - r(F)|^2 |r - r(F)|^2 (pushes away near the cutoff).
            const double dsigma = S * (1.0 - S) / s.sigmoid_width;
            k -= dsigma * pr.distance * pr.distance / (s.r0 * s.r0);
          }
          force[i] += s.K * k * (pr.point - r[i]);
        }
    // Terrain, rock paper Eq. (12)-(13) -> (14): the gravity G (r(T) - r) / |r - r(T)|^3 towards the
    // closest measured point, none beyond `reach`. Within the cutoff D the potential stops growing
    // like 1 / d: ours continues as a quadratic well, the pull falling linearly to 0 at the point
    // (G / D^3 (r(T) - r); rocks.md: a flat potential leaves the vertices chattering on the D sphere).
    if (!terrain_points.empty() && s.terrain_gain > 0) {
      vertexNormals(r, unit.triangles, normal);
      const double D3 = s.D * s.D * s.D;
      for (size_t i = 0; i < n; ++i) {
        double d = 0.0;
        const long k = tree.nearest(r[i], s.reach, &d);
        if (k < 0) continue;
        // Ours: a point behind the vertex (against its outward normal) pulls only from within
        // back_reach (an overshoot to undo); from farther it is the far side of the object (the
        // seen top, for a vertex of the unseen underside), and pulling would flatten the surface onto it.
        if (d > s.back_reach && (terrain_points[static_cast<size_t>(k)] - r[i]).dot(normal[i]) < 0) continue;
        const Vec3 f = s.terrain_gain / std::max(d * d * d, D3) * (terrain_points[static_cast<size_t>(k)] - r[i]);
        const Vec3 fn = f.dot(normal[i]) * normal[i];
        force[i] += fn + s.tangential_terrain * (f - fn);
      }
      // Ours: the reverse pairing too, each point pulling its closest vertex by the same law (the mean
      // over the points that chose it). The paper keeps only the vertex's closest point ("strictly
      // speaking we should take into account the contributions from all the data points"), and with
      // that alone the surface stops on the data nearest to C: an ellipsoid's ends stay unreached.
      if (s.point_pull > 0) {
        const KdTree vertex_tree(r);
        std::fill(pull.begin(), pull.end(), Vec3::Zero());
        std::fill(pulls.begin(), pulls.end(), 0);
        for (const Vec3& p : terrain_points) {
          double d = 0.0;
          const long k = vertex_tree.nearest(p, s.reach, &d);
          if (k < 0) continue;
          const size_t i = static_cast<size_t>(k);
          pull[i] += s.terrain_gain / std::max(d * d * d, D3) * (p - r[i]);
          ++pulls[i];
        }
        for (size_t i = 0; i < n; ++i)
          if (pulls[i] > 0) {
            const Vec3 f = s.point_pull * pull[i] / pulls[i];
            const Vec3 fn = f.dot(normal[i]) * normal[i];
            force[i] += fn + s.tangential_terrain * (f - fn);
          }
      }
    }
    // rock paper Eq. (16), damped: r(t+1) = r(t) + (1 - damping)(r(t) - r(t-1)) + F, the displacement
    // capped at max_step.
    last_step = 0.0;
    double mean_step = 0.0;
    for (size_t i = 0; i < n; ++i) {
      Vec3 step = (1.0 - s.damping) * (r[i] - r_prev[i]) + force[i];
      const double len = step.norm();
      if (len > s.max_step) step *= s.max_step / len;
      last_step = std::max(last_step, std::min(len, s.max_step));
      mean_step += std::min(len, s.max_step);
      r_prev[i] = r[i];
      r[i] += step;
    }
    ++t;
    if (t == s.t0 / 2 || t == s.t0) snapshot(t);
    mean_step /= static_cast<double>(n);
    last_mean = mean_step;
    if (t >= s.t0 && mean_step < s.tolerance) {
      converged = true;
      break;
    }
  }
  if (s.keep_snapshots && (result.snapshot_iterations.empty() || result.snapshot_iterations.back() != t)) snapshot(t);

  result.status = no_data ? DeformableSurfaceStatus::kNoData
                          : (converged ? DeformableSurfaceStatus::kOk : DeformableSurfaceStatus::kNotConverged);
  result.mesh = toMesh(r, unit.triangles);
  result.iterations = t;
  result.last_step = last_step;
  result.last_mean_step = last_mean;
  result.volume = signedVolume(result.mesh);
  // The clam-shell grasp's frame (rock paper Sec. 6): the centre of mass and the main axis of the
  // enclosed solid, the axis of least inertia.
  const MassProperties mp = massProperties(result.mesh, 1.0);
  result.center_of_mass = mp.center;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia);
  Vec3 axis = eig.eigenvectors().col(0);  // eigenvalues ascending: the smallest moment
  Eigen::Index big = 0;
  axis.cwiseAbs().maxCoeff(&big);
  if (axis[big] < 0) axis = -axis;
  result.main_axis = axis.normalized();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return result;
}

double meanVertexDistanceToMesh(const TriangleMesh& surface, const TriangleMesh& truth, double min_z) {
  double sum = 0.0;
  int count = 0;
  for (const Eigen::Vector3f& vf : surface.vertices) {
    if (!(vf.z() > min_z)) continue;
    const Vec3 p = vf.cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3i& tri : truth.triangles) {
      const Vec3 a = truth.vertices[static_cast<size_t>(tri[0])].cast<double>();
      const Vec3 b = truth.vertices[static_cast<size_t>(tri[1])].cast<double>();
      const Vec3 c = truth.vertices[static_cast<size_t>(tri[2])].cast<double>();
      best = std::min(best, (closestOnTriangle(p, a, b, c) - p).squaredNorm());
    }
    sum += std::sqrt(best);
    ++count;
  }
  return count ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace tactex::perception

#include <tactex/models/mesh.hpp>

#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

namespace tactex {

std::string TriangleMesh::validate() const {
  if (triangles.empty()) return "mesh has no triangles";
  for (size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite()) return "vertex " + std::to_string(i) + " is not finite";
  const int n = static_cast<int>(vertices.size());
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (triangles[t][k] < 0 || triangles[t][k] >= n)
        return "triangle " + std::to_string(t) + " indexes a missing vertex";
  return "";
}

Aabb bounds(const TriangleMesh& mesh) {
  Aabb box;
  for (const auto& v : mesh.vertices) {
    box.min = box.min.cwiseMin(v.cast<double>());
    box.max = box.max.cwiseMax(v.cast<double>());
  }
  return box;
}

namespace {
template <typename F>
void forEachTriangle(const TriangleMesh& mesh, F&& f) {
  for (const auto& t : mesh.triangles)
    f(mesh.vertices[t[0]].cast<double>(), mesh.vertices[t[1]].cast<double>(), mesh.vertices[t[2]].cast<double>());
}
}  // namespace

double signedVolume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  forEachTriangle(mesh, [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    six_v += a.dot(b.cross(c));
  });
  return six_v / 6.0;
}

double surfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  forEachTriangle(mesh, [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    area += 0.5 * (b - a).cross(c - a).norm();
  });
  return area;
}

Eigen::Vector3d centroid(const TriangleMesh& mesh) {
  // Volume centroid: sum over tetrahedra (origin, a, b, c) of volume-weighted tetra centroids.
  double six_v = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double area = 0.0;
  Eigen::Vector3d area_moment = Eigen::Vector3d::Zero();
  forEachTriangle(mesh, [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const double d = a.dot(b.cross(c));
    six_v += d;
    moment += d * (a + b + c) / 4.0;
    const double A = 0.5 * (b - a).cross(c - a).norm();
    area += A;
    area_moment += A * (a + b + c) / 3.0;
  });
  const Aabb box = bounds(mesh);
  const double box_volume = std::max(box.extent().prod(), 1e-30);
  if (std::abs(six_v / 6.0) > 1e-6 * box_volume) return moment / six_v;
  if (area > 0.0) return area_moment / area;
  return 0.5 * (box.min + box.max);
}

MassProperties massProperties(const TriangleMesh& mesh, double mass) {
  MassProperties p;
  p.mass = mass;
  // Second moments of the solid: integrate x x^T over signed tetrahedra (origin, a, b, c). For a
  // tetrahedron with volume V and vertices 0, a, b, c: int x x^T = V / 20 (sum_i v_i v_i^T + s s^T),
  // s = a + b + c.
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  forEachTriangle(mesh, [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const double v = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    volume += v;
    first += v * s / 4.0;
    second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  });
  const Aabb box = bounds(mesh);
  if (volume > 1e-3 * std::max(box.extent().prod(), 1e-30)) {
    p.center = first / volume;
    const Eigen::Matrix3d covariance = mass / volume * second - mass * p.center * p.center.transpose();
    p.inertia = covariance.trace() * Eigen::Matrix3d::Identity() - covariance;  // I = tr(C) 1 - C
  } else {
    const Eigen::Vector3d e = box.extent();
    p.center = 0.5 * (box.min + box.max);
    p.inertia = (mass / 12.0 * Eigen::Vector3d(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                                                e.x() * e.x() + e.y() * e.y()))
                    .asDiagonal();
  }
  return p;
}

bool isClosedManifold(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto twin = directed.find({edge.second, edge.first});
    if (twin == directed.end() || twin->second != 1) return false;
  }
  return !mesh.triangles.empty();
}

double horizontalWidth(const TriangleMesh& mesh, const Eigen::Matrix3d& R) {
  if (mesh.vertices.empty()) return 0.0;
  double best = 0.0;
  for (int k = 0; k < 36; ++k) {
    const double angle = k * 3.14159265358979323846 / 36.0;
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3f& v : mesh.vertices) {
      const double s = (R * v.cast<double>()).head<2>().dot(u);
      lo = std::min(lo, s), hi = std::max(hi, s);
    }
    best = std::max(best, hi - lo);
  }
  return best;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T) {
  TriangleMesh out = mesh;
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (auto& v : out.vertices) v = Tf * v;
  return out;
}

void append(TriangleMesh& into, const TriangleMesh& mesh) {
  const int offset = static_cast<int>(into.vertices.size());
  into.vertices.insert(into.vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
  for (const auto& t : mesh.triangles) into.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

namespace {

Eigen::Vector3f f3(double x, double y, double z) {
  return {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
}

/// Closed prism over a convex polygon (counter-clockwise seen from +z) from z0 to z1.
TriangleMesh prism(const std::vector<Eigen::Vector2d>& polygon, double z0, double z1) {
  TriangleMesh m;
  const int n = static_cast<int>(polygon.size());
  for (const auto& p : polygon) m.vertices.push_back(f3(p.x(), p.y(), z0));
  for (const auto& p : polygon) m.vertices.push_back(f3(p.x(), p.y(), z1));
  for (int i = 1; i + 1 < n; ++i) {
    m.triangles.emplace_back(0, i + 1, i);              // bottom, facing -z
    m.triangles.emplace_back(n, n + i, n + i + 1);      // top, facing +z
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(i, j, n + j);
    m.triangles.emplace_back(i, n + j, n + i);
  }
  return m;
}

std::vector<Eigen::Vector2d> regularPolygon(double radius, int segments) {
  std::vector<Eigen::Vector2d> poly;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    poly.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return poly;
}

/// sign(x) |x|^e, the signed power of the superquadric parametrisation.
double spow(double x, double e) { return std::copysign(std::pow(std::abs(x), e), x); }

}  // namespace

TriangleMesh makeBox(const Eigen::Vector3d& size) {
  const Eigen::Vector3d h = size / 2.0;
  return prism({{-h.x(), -h.y()}, {h.x(), -h.y()}, {h.x(), h.y()}, {-h.x(), h.y()}}, -h.z(), h.z());
}

TriangleMesh makeCylinder(double radius, double height, int segments) {
  return prism(regularPolygon(radius, segments), -height / 2.0, height / 2.0);
}

TriangleMesh makeSuperquadric(const Eigen::Vector3d& a, const Eigen::Vector2d& e, int rings, int segments) {
  // rock paper Sec. 3.2, the parametric form of Eq. (5): x = a1 C(eta)^e1 C(omega)^e2, y = a2 C(eta)^e1 S(omega)^e2, z = a3 S(eta)^e1,
  // with eta in [-pi/2, pi/2] (latitude) and omega in [-pi, pi) (longitude).
  TriangleMesh m;
  m.vertices.push_back(f3(0, 0, -a.z()));  // south pole
  for (int r = 1; r < rings; ++r) {
    const double eta = -M_PI / 2 + M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double omega = -M_PI + 2.0 * M_PI * s / segments;
      const double ce = spow(std::cos(eta), e[0]);
      m.vertices.push_back(f3(a.x() * ce * spow(std::cos(omega), e[1]), a.y() * ce * spow(std::sin(omega), e[1]),
                              a.z() * spow(std::sin(eta), e[0])));
    }
  }
  const int north = static_cast<int>(m.vertices.size());
  m.vertices.push_back(f3(0, 0, a.z()));
  auto idx = [&](int ring, int s) { return 1 + (ring - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) m.triangles.emplace_back(0, idx(1, s + 1), idx(1, s));
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      m.triangles.emplace_back(idx(r, s), idx(r, s + 1), idx(r + 1, s + 1));
      m.triangles.emplace_back(idx(r, s), idx(r + 1, s + 1), idx(r + 1, s));
    }
  for (int s = 0; s < segments; ++s) m.triangles.emplace_back(north, idx(rings - 1, s), idx(rings - 1, s + 1));
  return m;
}

namespace {

/// Closed tube along a polyline of centres with circular cross-sections of radius r, each cross
/// section perpendicular to the local tangent; `normal` is a vector perpendicular to every tangent.
TriangleMesh tube(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& normal, double r, int sides) {
  TriangleMesh m;
  const int n = static_cast<int>(centres.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d tangent =
        (centres[std::min(i + 1, n - 1)] - centres[std::max(i - 1, 0)]).normalized();
    const Eigen::Vector3d u = normal.normalized();
    const Eigen::Vector3d w = tangent.cross(u);
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * M_PI * k / sides;
      const Eigen::Vector3d p = centres[i] + r * (std::cos(a) * u + std::sin(a) * w);
      m.vertices.push_back(p.cast<float>());
    }
  }
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k < sides; ++k) {
      const int a = i * sides + k, b = i * sides + (k + 1) % sides;
      const int c = (i + 1) * sides + (k + 1) % sides, d = (i + 1) * sides + k;
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(a, c, d);
    }
  // End caps (fans), oriented outwards.
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.push_back(centres.front().cast<float>());
  const int c1 = c0 + 1;
  m.vertices.push_back(centres.back().cast<float>());
  for (int k = 0; k < sides; ++k) {
    m.triangles.emplace_back(c0, (k + 1) % sides, k);
    m.triangles.emplace_back(c1, (n - 1) * sides + k, (n - 1) * sides + (k + 1) % sides);
  }
  return m;
}

}  // namespace

MugGeometry makeMug(double radius, double height, double wall, bool handle, int segments) {
  // Frame: centred on the cup's axis, z from -height/2 (bottom) to +height/2 (rim).
  MugGeometry mug;
  const double z0 = -height / 2.0, z1 = height / 2.0;
  const double r_in = radius - wall;
  const auto outer = regularPolygon(radius, segments);
  const auto inner = regularPolygon(r_in, segments);

  // Visual mesh of the cup: outer wall, rim, inner wall, inner floor, outer bottom, as one closed surface.
  TriangleMesh& m = mug.mesh;
  auto add = [&](const Eigen::Vector2d& p, double z) {
    m.vertices.push_back(f3(p.x(), p.y(), z));
    return static_cast<int>(m.vertices.size()) - 1;
  };
  std::vector<int> ob(segments), ot(segments), it(segments), ib(segments);
  for (int i = 0; i < segments; ++i) {
    ob[i] = add(outer[i], z0);
    ot[i] = add(outer[i], z1);
    it[i] = add(inner[i], z1);
    ib[i] = add(inner[i], z0 + wall);
  }
  const int bottom_centre = add({0, 0}, z0), floor_centre = add({0, 0}, z0 + wall);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    m.triangles.emplace_back(ob[i], ob[j], ot[j]);  // outer wall, facing outwards
    m.triangles.emplace_back(ob[i], ot[j], ot[i]);
    m.triangles.emplace_back(ot[i], ot[j], it[j]);  // rim, facing up
    m.triangles.emplace_back(ot[i], it[j], it[i]);
    m.triangles.emplace_back(it[i], it[j], ib[j]);  // inner wall, facing the axis
    m.triangles.emplace_back(it[i], ib[j], ib[i]);
    m.triangles.emplace_back(ib[i], ib[j], floor_centre);  // inner floor, facing up
    m.triangles.emplace_back(bottom_centre, ob[j], ob[i]);  // outer bottom, facing down
  }

  // Convex pieces: the bottom disc and one trapezoidal prism per wall segment.
  mug.convex_pieces.push_back(prism(outer, z0, z0 + wall));
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    mug.convex_pieces.push_back(prism({inner[i], outer[i], outer[j], inner[j]}, z0 + wall, z1));
  }

  if (handle) {
    // Half ring in the xz plane on the +x side, its ends sunk into the wall.
    const double ring = 0.3 * height;                     // m, radius of the handle's centre line
    const double thickness = std::max(wall, 0.12 * ring);  // m, tube radius
    const int steps = 12;
    std::vector<Eigen::Vector3d> centres;
    for (int k = 0; k <= steps; ++k) {
      const double phi = -M_PI / 2 + M_PI * k / steps;
      centres.emplace_back(radius - wall / 2 + ring * std::cos(phi), 0.0, ring * std::sin(phi));
    }
    append(m, tube(centres, Eigen::Vector3d::UnitY(), thickness, 12));
    for (int k = 0; k < steps; ++k)
      mug.convex_pieces.push_back(tube({centres[k], centres[k + 1]}, Eigen::Vector3d::UnitY(), thickness, 12));
  }
  return mug;
}

std::vector<Eigen::Vector3d> sampleSurface(
    const TriangleMesh& mesh, const Eigen::Isometry3d& T, double spacing, std::mt19937_64& rng,
    const std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d&)>& keep) {
  if (!(spacing > 0.0)) throw std::invalid_argument("sampleSurface: spacing must be positive");
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = T * mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = T * mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = T * mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area = 0.5 * n.norm();
    if (!(area > 0.0) || (keep && !keep(a, b, c, n))) continue;
    const double expected = area / (spacing * spacing);
    int count = static_cast<int>(expected);
    if (u(rng) < expected - count) ++count;
    for (int k = 0; k < count; ++k) {
      double s = u(rng), r = u(rng);
      if (s + r > 1.0) s = 1.0 - s, r = 1.0 - r;
      out.push_back(a + s * (b - a) + r * (c - a));
    }
  }
  return out;
}

}  // namespace tactex

#include "rocks_pictures.hpp"

#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>

#include <algorithm>
#include <cmath>

namespace tactex {

Image<Rgb8> grey(const RangeImage& image) {
  Image<Rgb8> out(image.width(), image.height());
  for (size_t i = 0; i < out.data.size(); ++i) out.data[i] = {image.intensity.data[i], image.intensity.data[i], image.intensity.data[i]};
  return out;
}

/// Fig. 6: features over the intensity image (shadows blue, discontinuities red, normals yellow).
Image<Rgb8> featurePicture(const RangeImage& image, const perception::RockFeatures& f) {
  Image<Rgb8> out = grey(image);
  for (size_t i = 0; i < out.data.size(); ++i) {
    const std::uint8_t k = f.kinds.data[i];
    if (k & perception::kDiscontinuityFeature) out.data[i] = {230, 40, 40};
    else if (k & perception::kNormalFeature) out.data[i] = {240, 210, 40};
    else if (k & perception::kShadowFeature) out.data[i] = {40, 90, 230};
  }
  drawText(out, "features", 4, 12);
  return out;
}

/// Fig. 12 in the image: kept shadows, A, B and the starting points S.
Image<Rgb8> selectionPicture(const RangeImage& image, const RangeSensorGeometry& sensor, const perception::ObjectSelection& s) {
  Image<Rgb8> out = grey(image);
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  const auto pixel = [&](const Vec3& p) { return sensor.camera.project(T_camera_world * p); };
  for (const perception::ShadowRegion& r : s.shadows) {
    const Rgb8 c = r.verdict == perception::ShadowVerdict::kKept ? Rgb8{40, 90, 230} : Rgb8{120, 120, 160};
    for (const int i : r.pixels) out.data[static_cast<size_t>(i)] = c;
    if (r.verdict != perception::ShadowVerdict::kKept && r.verdict != perception::ShadowVerdict::kMerged) continue;
    drawLine(out, pixel(r.A), pixel(r.B), {250, 250, 250}, 1);
  }
  for (const perception::StartPoint& p : s.starts) {
    const Eigen::Vector2d c(p.u, p.v);
    drawLine(out, c - Eigen::Vector2d(3, 0), c + Eigen::Vector2d(3, 0), {40, 230, 40}, 1);
    drawLine(out, c - Eigen::Vector2d(0, 3), c + Eigen::Vector2d(0, 3), {40, 230, 40}, 1);
  }
  drawText(out, "selection", 4, 12);
  return out;
}

/// Fig. 8: each contour over the intensity image, its region tinted, its start marked.
Image<Rgb8> contourPicture(const RangeImage& image, const experiments::RockPerceptionResult& r) {
  Image<Rgb8> out = grey(image);
  for (size_t k = 0; k < r.detections.size(); ++k) {
    const Rgb8 c = instanceColor(static_cast<std::uint16_t>(k + 1));
    tintMask(out, r.detections[k].region, c, 0.35);
    for (const Eigen::Vector2i& p : r.detections[k].contour.contour) out(p.x(), p.y()) = c;
    const Eigen::Vector2d s(r.detections[k].start.u, r.detections[k].start.v);
    drawLine(out, s - Eigen::Vector2d(2, 0), s + Eigen::Vector2d(2, 0), {255, 255, 255}, 1);
    drawLine(out, s - Eigen::Vector2d(0, 2), s + Eigen::Vector2d(0, 2), {255, 255, 255}, 1);
  }
  drawText(out, "contours", 4, 12);
  return out;
}

/// Fig. 9: the fitted superquadrics as wireframes over the intensity image.
Image<Rgb8> superquadricPicture(const RangeImage& image, const RangeSensorGeometry& sensor,
                                const experiments::RockPerceptionResult& r) {
  Image<Rgb8> out = grey(image);
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  for (size_t k = 0; k < r.detections.size(); ++k) {
    const solvers::SuperquadricFit& fit = r.detections[k].fit;
    if (fit.status == solvers::SuperquadricFitStatus::kTooFewPoints || fit.status == solvers::SuperquadricFitStatus::kFailed) continue;
    // Parallels and meridians of the parametric surface (rock paper Sec. 3.2, makeSuperquadric's).
    const solvers::Superquadric& q = fit.superquadric;
    const Rgb8 c = instanceColor(static_cast<std::uint16_t>(k + 1));
    const auto spow = [](double x, double e) { return std::copysign(std::pow(std::abs(x), e), x); };
    const auto pixel = [&](double eta, double omega) {
      const double ce = spow(std::cos(eta), q.e[0]);
      const Vec3 p(q.a.x() * ce * spow(std::cos(omega), q.e[1]), q.a.y() * ce * spow(std::sin(omega), q.e[1]),
                   q.a.z() * spow(std::sin(eta), q.e[0]));
      return sensor.camera.project(T_camera_world * (q.T_world_sq * p));
    };
    constexpr double kPi = 3.14159265358979323846;
    constexpr int kSamples = 32;
    for (int i = 1; i < 6; ++i) {  // parallels
      const double eta = -kPi / 2 + kPi * i / 6;
      for (int j = 0; j < kSamples; ++j)
        drawLine(out, pixel(eta, 2 * kPi * j / kSamples), pixel(eta, 2 * kPi * (j + 1) / kSamples), c, 1);
    }
    for (int i = 0; i < 8; ++i) {  // meridians
      const double omega = 2 * kPi * i / 8;
      for (int j = 0; j < kSamples; ++j)
        drawLine(out, pixel(-kPi / 2 + kPi * j / kSamples, omega), pixel(-kPi / 2 + kPi * (j + 1) / kSamples, omega), c, 1);
    }
  }
  drawText(out, "superquadrics", 4, 12);
  return out;
}

/// Fig. 11: each deformable surface's snapshots (initial, t0 / 2, t0, final) as wireframes, left to right.
Image<Rgb8> surfacePicture(const RangeImage& image, const RangeSensorGeometry& sensor, const experiments::RockPerceptionResult& r) {
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  std::vector<Image<Rgb8>> panels;
  size_t stages = 0;
  for (const experiments::RockDetection& d : r.detections) stages = std::max(stages, d.surface.snapshots.size());
  for (size_t k = 0; k < std::max<size_t>(1, stages); ++k) {
    Image<Rgb8> out = grey(image);
    for (size_t i = 0; i < r.detections.size(); ++i) {
      const auto& snapshots = r.detections[i].surface.snapshots;
      const TriangleMesh* mesh = k < snapshots.size() ? &snapshots[k] : nullptr;
      if (!mesh && k + 1 == stages && r.detections[i].surface.status != perception::DeformableSurfaceStatus::kNoData)
        mesh = &r.detections[i].surface.mesh;
      if (!mesh) continue;
      const Rgb8 c = instanceColor(static_cast<std::uint16_t>(i + 1));
      const auto pixel = [&](int v) { return sensor.camera.project(T_camera_world * mesh->vertices[static_cast<size_t>(v)].cast<double>()); };
      for (const Eigen::Vector3i& t : mesh->triangles)
        for (int e = 0; e < 3; ++e)
          if (t[e] < t[(e + 1) % 3]) drawLine(out, pixel(t[e]), pixel(t[(e + 1) % 3]), c, 1);
    }
    drawText(out, "surfaces " + std::to_string(k), 4, 12);
    panels.push_back(std::move(out));
  }
  return sideBySide(panels);
}


Image<Rgb8> graspTile(const experiments::RockCycleStep& step, int candidate, const RangeSensorGeometry& sensor,
                      const planning::ClamshellGraspSettings& grasp, const std::string& label, Rgb8 label_color) {
  constexpr int kHalf = 40, kScale = 2;  // an 80 x 80 pixel window shown at 160 x 160
  const experiments::GraspCandidate& c = step.candidates[static_cast<size_t>(candidate)];
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  const auto pixel = [&](const Vec3& p) { return sensor.camera.project(T_camera_world * p); };
  const Eigen::Vector2d centre = pixel(c.target.center_of_mass);
  const int u0 = static_cast<int>(std::lround(centre.x())) - kHalf, v0 = static_cast<int>(std::lround(centre.y())) - kHalf;
  const Image<Rgb8> full = grey(step.image);
  Image<Rgb8> tile(2 * kHalf * kScale, 2 * kHalf * kScale, Rgb8{0, 0, 0});
  for (int y = 0; y < tile.height; ++y)
    for (int x = 0; x < tile.width; ++x) {
      const int u = u0 + x / kScale, v = v0 + y / kScale;
      if (u >= 0 && v >= 0 && u < full.width && v < full.height) tile(x, y) = full(u, v);
    }
  const auto local = [&](const Vec3& p) {
    return Eigen::Vector2d((pixel(p).x() - u0) * kScale, (pixel(p).y() - v0) * kScale);
  };
  // The detection's region, tinted.
  const experiments::RockDetection& d = step.perception.detections[static_cast<size_t>(c.detection)];
  for (int y = 0; y < tile.height; ++y)
    for (int x = 0; x < tile.width; ++x) {
      const int u = u0 + x / kScale, v = v0 + y / kScale;
      if (u >= 0 && v >= 0 && u < d.region.width && v < d.region.height && d.region(u, v)) {
        Rgb8& p = tile(x, y);
        p = {static_cast<std::uint8_t>(0.6 * p.r + 0.4 * 60), static_cast<std::uint8_t>(0.6 * p.g + 0.4 * 200),
             static_cast<std::uint8_t>(0.6 * p.b + 0.4 * 60)};
      }
    }
  // The open jaws' rims: the circle of radius r in the gripper's x-z plane (the closed jaws' common
  // rim) turned about the hinge (x) by +- half the opening (clamshell_grasp.hpp), and the hinge axis.
  if (c.has_model) {
    const Isometry3& T = c.plan.T_world_gripper;
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Matrix3d open = Eigen::AngleAxisd(sign * 0.5 * grasp.open_angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
      constexpr int kSegments = 48;
      const auto rim = [&](int k) {
        const double t = 2.0 * 3.14159265358979323846 * k / kSegments;
        return local(T * (open * Vec3(grasp.jaw_radius * std::cos(t), 0.0, grasp.jaw_radius * std::sin(t))));
      };
      for (int k = 0; k < kSegments; ++k) drawLine(tile, rim(k), rim(k + 1), {250, 160, 40}, 1);
    }
    const Vec3 o = T.translation(), x = T.linear().col(0);
    drawLine(tile, local(o - grasp.jaw_radius * x), local(o + grasp.jaw_radius * x), {255, 255, 255}, 1);
  }
  drawText(tile, label, 3, 11, label_color);
  return tile;
}

}  // namespace tactex

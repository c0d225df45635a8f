#pragma once
// Where ICP finds, for a transformed source point, its target point: nearest neighbours in 3D over
// an unorganized cloud, or projective association over an organized one (a static camera's depth
// image: the pixel a point projects to, and a small window around it).

#include <tactex/models/camera.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace tactex::solvers {

struct TargetPoint {
  Eigen::Vector3f point;
  Eigen::Vector3f normal;  // unit; NaN when the target has no normals
  float squared_distance = 0.0f;  // m^2, from the query
  std::int32_t index = -1;  // the point's index in the target (input order, or pixel), for hints
  float stable_distance = 0.0f;  // m (findNear): for any query closer than this to the one asked, this
                                 // point is still the target's answer when within that query's
                                 // max_distance, and nothing is otherwise; 0 when unknown
};

/// Interface of a target for ICP. Implementations are immutable after construction and safe to
/// query from several threads.
class CorrespondenceSearch {
 public:
  virtual ~CorrespondenceSearch() = default;
  /// The target point paired with `query` (target frame) within `max_distance` (m), if any.
  virtual bool find(const Eigen::Vector3f& query, float max_distance, TargetPoint& out) const = 0;
  /// find() for ICP's inner loop: `hint` is the TargetPoint::index of a point likely to be the answer
  /// or near it (the last iteration's partner), or -1; a target may use it to search faster. With
  /// `stable_cap` > 0 a target may also fill out.stable_distance (<= stable_cap, see TargetPoint),
  /// which lets ICP skip the search while a point moves less than that. Same answer as find() up to
  /// ties between equally distant points. The default ignores both and leaves stable_distance 0.
  virtual bool findNear(const Eigen::Vector3f& query, float max_distance, std::int32_t hint, float stable_cap,
                        TargetPoint& out) const {
    (void)hint;
    (void)stable_cap;
    const bool found = find(query, max_distance, out);
    out.stable_distance = 0.0f;
    return found;
  }
  virtual bool hasNormals() const = 0;
  virtual size_t size() const = 0;  // target points
};

/// Exact nearest neighbour within a radius over an unorganized cloud (non-finite points skipped).
/// `normals` empty or one per point. Queries farther than `max_radius` (m) from every point find
/// nothing; max_radius bounds what find() may be asked (larger requests throw std::invalid_argument).
class NearestNeighborTarget final : public CorrespondenceSearch {
 public:
  NearestNeighborTarget(std::vector<Eigen::Vector3f> points, std::vector<Eigen::Vector3f> normals,
                        float max_radius);
  ~NearestNeighborTarget() override;
  NearestNeighborTarget(const NearestNeighborTarget&) = delete;
  NearestNeighborTarget& operator=(const NearestNeighborTarget&) = delete;

  bool find(const Eigen::Vector3f& query, float max_distance, TargetPoint& out) const override;
  /// Starts the search with the hint's distance as the bound (exact; with a good hint, as near ICP's
  /// convergence, it prunes most of the tree). With stable_cap > 0 it also looks for the second
  /// nearest point, up to the nearest's distance + 2 stable_cap: stable_distance = min(stable_cap,
  /// (d2 - d1) / 2), since a query moved by less than that is still closer to the nearest point than
  /// to any other (d2 is max_distance when there is no second within it).
  bool findNear(const Eigen::Vector3f& query, float max_distance, std::int32_t hint, float stable_cap,
                TargetPoint& out) const override;
  bool hasNormals() const override;
  size_t size() const override;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

/// Projective association over an organized target in its camera's frame (KinectFusion style): the
/// query is projected with `intrinsics`, and the closest finite target point in the
/// (2 window + 1)^2 pixels around it is taken. `points` and `normals` (empty, or one per pixel) are
/// row-major width x height; `use` (empty, or one per pixel) excludes pixels where it is 0. The target
/// keeps pointers to the three vectors (no copy: it is rebuilt per frame): they must outlive it
/// (empty `normals` / `use` are not kept, so temporaries such as the default `{}` are fine).
/// Throws std::invalid_argument on sizes that do not match the intrinsics or a negative window.
class ProjectiveTarget final : public CorrespondenceSearch {
 public:
  ProjectiveTarget(const Intrinsics& intrinsics, const std::vector<Eigen::Vector3f>& points,
                   const std::vector<Eigen::Vector3f>& normals, const std::vector<std::uint8_t>& use = {},
                   int window = 2);

  bool find(const Eigen::Vector3f& query, float max_distance, TargetPoint& out) const override;
  bool hasNormals() const override { return has_normals_; }
  size_t size() const override;  // finite (and used) pixels, counted on each call

 private:
  Intrinsics K_;
  const std::vector<Eigen::Vector3f>* points_;
  const std::vector<Eigen::Vector3f>* normals_;
  const std::vector<std::uint8_t>* use_;
  int window_;
  bool has_normals_;
};

}  // namespace tactex::solvers

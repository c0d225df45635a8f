#pragma once
// Embree 3 ray casting of a scene's table and objects for one camera: the primary ray per pixel and,
// for a structured-light sensor, the ray from the hit point towards the projector. Every mesh is
// built into its own BVH once and instanced, so moving objects costs only a top-level rebuild.
// Embree stays inside ray_caster.cpp.

#include <tactex/models/camera.hpp>
#include <tactex/models/image.hpp>
#include <tactex/models/scene.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tactex::sim {

/// What one pixel's ray hit; one struct per pixel keeps the tracer's writes to one stream.
struct RayHit {
  Eigen::Vector3f normal{0, 0, 0};  // world frame, unit, facing the camera; zero where nothing hit
  float z = 0.0f;                   // m, z-depth of the hit; 0 where nothing was hit
  float cos_incidence = 0.0f;       // cosine of the angle between the ray and the surface normal
  std::uint16_t surface = 0;        // 0 = nothing, 1 = table, 2 + i = scene.objects[i]
  std::uint8_t shadowed = 0;        // 1 where the projector cannot see the hit point
};

using RayHits = Image<RayHit>;

struct RayCasterSettings {
  int build_threads = 1;  // Embree device threads (BVH builds); tracing itself runs on the caller's thread
};

class RayCaster {
 public:
  /// Builds one BVH per mesh (table slab and each object); objects start at their scene poses.
  explicit RayCaster(const Scene& scene, const RayCasterSettings& settings = {});
  /// Any ground (surface 1: a table, a terrain) and bodies (surface 2 + i) at their poses; `name`
  /// prefixes mesh errors.
  RayCaster(const TriangleMesh& ground, const Isometry3& T_world_ground, const std::vector<const TriangleMesh*>& bodies,
            const std::vector<Isometry3>& T_world_bodies, const std::string& name, const RayCasterSettings& settings = {});
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  size_t objectCount() const;
  /// Moves the objects (one pose per scene object, in scene order) and rebuilds the top level.
  void setObjectPoses(const std::vector<Isometry3>& T_world_objects);

  /// Traces all pixels in 4 x 4 packets of 16 rays. With `projector_offset` (m, along the camera's
  /// x axis) not zero, also casts the occlusion ray from each hit towards the projector.
  void trace(const PinholeCamera& camera, double projector_offset, RayHits& hits) const;
  /// The same with the projector anywhere (world frame), or no shadow rays when null.
  void trace(const PinholeCamera& camera, const Vec3* projector_world, RayHits& hits) const;

 private:
  struct Impl;
  void start(const RayCasterSettings& settings);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactex::sim

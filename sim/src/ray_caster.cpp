#include <tactex/models/error.hpp>
#include <tactex/sim/ray_caster.hpp>

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tactex::sim {

namespace {

constexpr unsigned kAllRays = 0xFFFFFFFFu;  // Debian's Embree is built with ray masks: mask 0 hits nothing
constexpr int kTile = 4;                    // 4 x 4 pixels = one packet of 16 rays

void throwOnDeviceError(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree error ") + std::to_string(e) + " in " + what);
}

struct Mesh {
  RTCScene bvh = nullptr;
  std::vector<Eigen::Vector3f> face_normals;  // object frame, unit
};

}  // namespace

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<Mesh> meshes;        // 0 = table, 1 + i = object i
  std::vector<RTCGeometry> instances;
  std::vector<Eigen::Matrix3f> R_world_mesh;  // rotation of every instance, for normals

  ~Impl() {
    for (RTCGeometry g : instances) rtcReleaseGeometry(g);
    if (top) rtcReleaseScene(top);
    for (Mesh& m : meshes)
      if (m.bvh) rtcReleaseScene(m.bvh);
    if (device) rtcReleaseDevice(device);
  }

  void addMesh(const TriangleMesh& mesh, const std::string& name) {
    if (const std::string problem = mesh.validate(); !problem.empty()) throw InputError(name, problem);
    Mesh m;
    m.bvh = rtcNewScene(device);
    rtcSetSceneBuildQuality(m.bvh, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.vertices.size()));
    for (size_t i = 0; i < mesh.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = mesh.vertices[i][k];
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.triangles.size()));
    m.face_normals.reserve(mesh.triangles.size());
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
      const Eigen::Vector3i& tri = mesh.triangles[i];
      for (int k = 0; k < 3; ++k) t[3 * i + k] = static_cast<unsigned>(tri[k]);
      const Eigen::Vector3f n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                    .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
      const float len = n.norm();
      m.face_normals.push_back(len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ());
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(m.bvh, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(m.bvh);
    throwOnDeviceError(device, "building a mesh BVH");

    RTCGeometry inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, m.bvh);
    rtcSetGeometryTimeStepCount(inst, 1);
    const unsigned id = rtcAttachGeometry(top, inst);
    if (id != instances.size()) throw std::logic_error("RayCaster: unexpected instance id");
    instances.push_back(inst);
    R_world_mesh.push_back(Eigen::Matrix3f::Identity());
    meshes.push_back(std::move(m));
  }

  void setTransform(size_t i, const Isometry3& T) {
    const Eigen::Matrix<float, 3, 4> M = T.matrix().topRows<3>().cast<float>();
    rtcSetGeometryTransform(instances[i], 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, M.data());
    rtcCommitGeometry(instances[i]);
    R_world_mesh[i] = M.leftCols<3>();
  }
};

RayCaster::RayCaster(const Scene& scene, const RayCasterSettings& settings) : impl_(std::make_unique<Impl>()) {
  start(settings);
  // The table: a slab whose top is z = 0.
  const TableSpec& table = scene.table;
  impl_->addMesh(makeBox(Eigen::Vector3d(table.size.x(), table.size.y(), table.thickness)), "table");
  Isometry3 T_world_table = Isometry3::Identity();
  T_world_table.translation().z() = -table.thickness / 2.0;
  impl_->setTransform(0, T_world_table);

  std::vector<Isometry3> poses;
  for (const SceneObject& object : scene.objects) {
    impl_->addMesh(object.mesh, scene.source.empty() ? "object '" + object.id + "'"
                                                     : scene.source + ": object '" + object.id + "'");
    poses.push_back(object.T_world_object);
  }
  setObjectPoses(poses);
}

RayCaster::RayCaster(const TriangleMesh& ground, const Isometry3& T_world_ground,
                     const std::vector<const TriangleMesh*>& bodies, const std::vector<Isometry3>& T_world_bodies,
                     const std::string& name, const RayCasterSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  if (bodies.size() != T_world_bodies.size()) throw std::invalid_argument("RayCaster: one pose per body");
  start(settings);
  impl_->addMesh(ground, name + ": ground");
  impl_->setTransform(0, T_world_ground);
  for (size_t i = 0; i < bodies.size(); ++i) impl_->addMesh(*bodies[i], name + ": body " + std::to_string(i));
  setObjectPoses(T_world_bodies);
}

void RayCaster::start(const RayCasterSettings& settings) {
  if (settings.build_threads < 0) throw std::invalid_argument("RayCaster: build_threads must be >= 0");
  const std::string config = settings.build_threads > 0 ? "threads=" + std::to_string(settings.build_threads) : "";
  impl_->device = rtcNewDevice(config.c_str());
  if (!impl_->device) throw std::runtime_error("Embree: cannot create a device");
  impl_->top = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->top, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(impl_->top, RTC_BUILD_QUALITY_LOW);
}

RayCaster::~RayCaster() = default;

size_t RayCaster::objectCount() const { return impl_->meshes.size() - 1; }

void RayCaster::setObjectPoses(const std::vector<Isometry3>& T_world_objects) {
  if (T_world_objects.size() != objectCount())
    throw std::invalid_argument("RayCaster::setObjectPoses: expected " + std::to_string(objectCount()) +
                                " poses, got " + std::to_string(T_world_objects.size()));
  for (size_t i = 0; i < T_world_objects.size(); ++i) impl_->setTransform(i + 1, T_world_objects[i]);
  rtcCommitScene(impl_->top);
  throwOnDeviceError(impl_->device, "committing the scene");
}

void RayCaster::trace(const PinholeCamera& camera, double projector_offset, RayHits& hits) const {
  const Vec3 projector = camera.T_world_camera * Vec3(projector_offset, 0.0, 0.0);
  trace(camera, projector_offset != 0.0 ? &projector : nullptr, hits);
}

void RayCaster::trace(const PinholeCamera& camera, const Vec3* projector_world, RayHits& hits) const {
  const Intrinsics& K = camera.K;
  const int W = K.width, H = K.height;
  if (!hits.sameSize(W, H)) hits = RayHits(W, H);
  const Eigen::Matrix3f R = camera.T_world_camera.linear().cast<float>();
  const Eigen::Vector3f origin = camera.T_world_camera.translation().cast<float>();
  const bool shadows = projector_world != nullptr;
  const Eigen::Vector3f projector = shadows ? Eigen::Vector3f(projector_world->cast<float>()) : Eigen::Vector3f::Zero();
  const float inf = std::numeric_limits<float>::infinity();

  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(64) RTCRayHit16 packet;
  alignas(64) RTCRay16 shadow;
  alignas(64) int valid[16];
  alignas(64) int shadow_valid[16];
  // Fields that stay the same for every packet (Embree writes only tfar and the hit).
  for (int k = 0; k < 16; ++k) {
    packet.ray.org_x[k] = origin.x();
    packet.ray.org_y[k] = origin.y();
    packet.ray.org_z[k] = origin.z();
    packet.ray.tnear[k] = 0.0f;
    packet.ray.time[k] = 0.0f;
    packet.ray.mask[k] = kAllRays;
    packet.ray.id[k] = static_cast<unsigned>(k);
    packet.ray.flags[k] = 0;
    shadow.tnear[k] = 0.0f;
    shadow.time[k] = 0.0f;
    shadow.mask[k] = kAllRays;
    shadow.id[k] = static_cast<unsigned>(k);
    shadow.flags[k] = 0;
  }
  // The camera-frame direction of pixel (u, v) is (a_u, b_v, 1) with a_u = (u - cx) / fx and
  // b_v = (v - cy) / fy; with unit z, the hit distance tfar is the z-depth itself.
  std::vector<float> a(static_cast<size_t>(W)), b(static_cast<size_t>(H));
  for (int u = 0; u < W; ++u) a[u] = static_cast<float>((u - K.cx) / K.fx);
  for (int v = 0; v < H; ++v) b[v] = static_cast<float>((v - K.cy) / K.fy);
  const Eigen::Vector3f Rx = R.col(0), Ry = R.col(1), Rz = R.col(2);

  for (int v0 = 0; v0 < H; v0 += kTile) {
    for (int u0 = 0; u0 < W; u0 += kTile) {
      for (int k = 0; k < 16; ++k) {
        const int u = std::min(u0 + k % kTile, W - 1), v = std::min(v0 + k / kTile, H - 1);
        valid[k] = (u0 + k % kTile < W && v0 + k / kTile < H) ? -1 : 0;
        const Eigen::Vector3f d = a[u] * Rx + b[v] * Ry + Rz;  // world frame
        packet.ray.dir_x[k] = d.x();
        packet.ray.dir_y[k] = d.y();
        packet.ray.dir_z[k] = d.z();
        packet.ray.tfar[k] = inf;
        packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, impl_->top, &context, &packet);

      for (int k = 0; k < 16; ++k) {
        shadow_valid[k] = 0;
        if (!valid[k]) continue;
        const int u = u0 + k % kTile, v = v0 + k / kTile;
        RayHit& hit = hits(u, v);
        const unsigned inst = packet.hit.instID[0][k];
        if (inst == RTC_INVALID_GEOMETRY_ID) {
          hit = RayHit{};
          continue;
        }
        const float t = packet.ray.tfar[k];
        const Eigen::Vector3f d(packet.ray.dir_x[k], packet.ray.dir_y[k], packet.ray.dir_z[k]);
        Eigen::Vector3f n = impl_->R_world_mesh[inst] * impl_->meshes[inst].face_normals[packet.hit.primID[k]];
        float c = n.dot(d) / std::sqrt(a[u] * a[u] + b[v] * b[v] + 1.0f);  // |d| = |d_camera|
        if (c > 0.0f) {  // back face: seen from inside an open shape (the mug's inner wall)
          n = -n;
          c = -c;
        }
        hit.normal = n;
        hit.z = t;
        hit.cos_incidence = -c;
        hit.surface = static_cast<std::uint16_t>(inst + 1);
        hit.shadowed = 0;
        if (shadows) {
          // Towards the projector from just above the surface; unnormalised direction, tfar = 1.
          const Eigen::Vector3f p = origin + t * d + (1e-4f * (1.0f + t)) * n;
          const Eigen::Vector3f to_projector = projector - p;
          shadow.org_x[k] = p.x();
          shadow.org_y[k] = p.y();
          shadow.org_z[k] = p.z();
          shadow.dir_x[k] = to_projector.x();
          shadow.dir_y[k] = to_projector.y();
          shadow.dir_z[k] = to_projector.z();
          shadow.tfar[k] = 1.0f;
          shadow_valid[k] = -1;
        }
      }
      if (!shadows) continue;
      rtcOccluded16(shadow_valid, impl_->top, &context, &shadow);
      for (int k = 0; k < 16; ++k) {
        // Occluded rays come back with tfar = -inf.
        if (shadow_valid[k] && shadow.tfar[k] < 0.0f) hits(u0 + k % kTile, v0 + k / kTile).shadowed = 1;
      }
    }
  }
}

}  // namespace tactex::sim

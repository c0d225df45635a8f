// notebooks_docs/rocks.md, "World and sensor": Lambertian intensity under the projector's light,
// Gaussian range noise along the camera ray, 16-bit coding of X, Y, Z in the working volume.

#include <tactex/sim/counter_rng.hpp>
#include <tactex/sim/range_sensor.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tactex::sim {

namespace {

constexpr double kAmbient = 0.08;  // share of the intensity without the projector's light

double luminance(const Rgb8& c) { return (0.299 * c.r + 0.587 * c.g + 0.114 * c.b) / 255.0; }

}  // namespace

RangeSensor::RangeSensor(const TerrainScene& scene)
    : spec_(scene.sensor), geometry_(sensorGeometry(scene.sensor)), seed_(scene.seed) {
  if (const std::string problem = geometry_.camera.K.validate(); !problem.empty())
    throw std::invalid_argument("RangeSensor: " + problem);
  std::vector<const TriangleMesh*> bodies;
  std::vector<Isometry3> poses;
  colors_.push_back(scene.terrain.color);
  for (const Rock& rock : scene.rocks) {
    bodies.push_back(&rock.mesh);
    poses.push_back(rock.T_world_rock);
    colors_.push_back(rock.color);
    mask_values_.push_back(rock.mask_value);
  }
  const TriangleMesh sand = scene.heightfield.mesh();
  caster_ = std::make_unique<RayCaster>(sand, Isometry3::Identity(), bodies, poses,
                                        scene.source.empty() ? std::string("terrain") : scene.source);
}

RangeSensor::~RangeSensor() = default;

void RangeSensor::setRockPoses(const std::vector<Isometry3>& T_world_rocks) { caster_->setObjectPoses(T_world_rocks); }

RangeCapture RangeSensor::capture(std::uint64_t frame) const {
  const PinholeCamera& camera = geometry_.camera;
  const int W = camera.K.width, H = camera.K.height;
  RayHits hits;
  caster_->trace(camera, &geometry_.projector, hits);
  RangeCapture out;
  RangeImage& im = out.image;
  im.volume_origin = spec_.volume_origin;
  im.code_step = spec_.code_step;
  im.intensity = Image<std::uint8_t>(W, H, 0);
  im.x = Image<std::uint16_t>(W, H, RangeImage::kNoCode);
  im.y = im.x;
  im.z = im.x;
  im.status = Image<std::uint8_t>(W, H, static_cast<std::uint8_t>(RangeStatus::kNoReturn));
  out.rock_ids = Image<std::uint16_t>(W, H, 0);
  const Vec3 C = camera.T_world_camera.translation();
  const std::uint64_t key = frameKey(seed_, Stream::kTemporalNoise, frame);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const RayHit& hit = hits(u, v);
      if (hit.surface == 0) continue;
      if (hit.surface >= 2) out.rock_ids(u, v) = mask_values_[static_cast<size_t>(hit.surface - 2)];
      const Vec3 X = camera.T_world_camera * camera.backProject(u, v, hit.z);
      // Intensity: the projector's light on a Lambertian surface (none in a shadow), plus ambient.
      const Vec3 to_projector = (geometry_.projector - X).normalized();
      const double lit = hit.shadowed ? 0.0 : std::max(0.0, hit.normal.cast<double>().dot(to_projector));
      const double albedo = luminance(colors_[std::min<size_t>(hit.surface - 1, colors_.size() - 1)]);
      im.intensity(u, v) = static_cast<std::uint8_t>(std::clamp(255.0 * albedo * (kAmbient + (1.0 - kAmbient) * lit), 0.0, 255.0));
      if (hit.shadowed) {
        im.status(u, v) = static_cast<std::uint8_t>(RangeStatus::kShadow);
        continue;
      }
      // Range noise along the ray through C.
      const double n = spec_.noise > 0.0 ? spec_.noise * toStandardNormal(pixelHash(key, static_cast<std::uint64_t>(v) * W + u)) : 0.0;
      const Vec3 ray = (X - C).normalized();
      const Vec3 measured = X + n * ray;
      try {
        const std::uint16_t cx = encodeCoordinate(measured.x(), im.volume_origin.x(), im.code_step);
        const std::uint16_t cy = encodeCoordinate(measured.y(), im.volume_origin.y(), im.code_step);
        const std::uint16_t cz = encodeCoordinate(measured.z(), im.volume_origin.z(), im.code_step);
        im.x(u, v) = cx, im.y(u, v) = cy, im.z(u, v) = cz;
        im.status(u, v) = static_cast<std::uint8_t>(RangeStatus::kValid);
      } catch (const std::out_of_range&) {
        // outside the working volume: no return
      }
    }
  return out;
}

}  // namespace tactex::sim

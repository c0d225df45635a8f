#include <tactex/experiments/capture_refinement.hpp>

#include <tactex/models/action_io.hpp>
#include <tactex/models/error.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

namespace tactex::experiments {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

ExploreResult refineCapture(const Capture& capture, const ExploreSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty()) throw std::invalid_argument("ExploreSettings: " + problem);
  const auto t0 = Clock::now();
  const int states = capture.stateCount();
  if (states < 1) throw InputError(capture.root, "the capture has no frames");
  const PinholeCamera camera = capture.camera();
  auto tracker = std::make_shared<perception::SceneTracker>(camera, settings.trackerSettings());
  ExploreResult result;
  result.tracker = tracker;
  result.T_world_camera = camera.T_world_camera;

  const std::vector<std::optional<Vec3>> pushed = pushPointsCamera(capture);
  std::map<int, PushAction> actions;  // after state -> the recorded push
  for (const CaptureAction& a : capture.actions) actions[a.after_state] = fromCaptureAction(a);

  auto t = Clock::now();
  const perception::PlaneFitResult& plane = tracker->start(perception::observeCaptureState(capture, 0, settings.filter));
  if (plane.status == perception::PlaneFitStatus::kOk) result.T_world_plane = supportFrame(plane.plane, camera.T_world_camera);
  else result.status = ExploreStatus::kNoPlane;
  std::vector<perception::StepReport> reports;
  for (int s = 1; s < states; ++s)
    reports.push_back(tracker->step(perception::observeCaptureState(capture, s, settings.filter), pushed[static_cast<size_t>(s - 1)]));
  result.seconds.perception = since(t);

  // One object per model; the steps that moved or pushed it.
  std::map<std::string, int> object_of;
  for (const perception::ObjectModel& m : tracker->models()) {
    ExploredObject o;
    o.id = m.id();
    // Offline every recorded push counts as aimed at the object it lands by; one that moved nothing
    // (blocked, fingers beside it) does not make an object that moved before not movable.
    o.movable = m.movable || !m.transitions().empty();
    o.first_state = m.transitions().empty() ? 0 : m.transitions().front().from_state + 1;
    o.stop_reason = o.movable ? StopReason::kCaptureEnd : StopReason::kNotMovable;
    o.model_sizes.push_back(m.size());
    object_of[m.id()] = static_cast<int>(result.objects.size());
    result.objects.push_back(std::move(o));
  }
  for (perception::StepReport& r : reports) {
    if (r.model.empty() || !object_of.count(r.model)) continue;  // nothing moved, nothing pushed
    ExploreStep step;
    step.object = object_of[r.model];
    step.from_state = r.from_state;
    if (const auto a = actions.find(r.from_state); a != actions.end()) {
      step.action = a->second;
      step.has_action = true;
      step.kind = toString(a->second.type);
    } else {
      step.kind = "unknown";
    }
    step.has_plan = false;  // the capture records the push, not what a planner meant by it
    step.executed = true;
    step.status = "recorded";
    step.moved_model = r.outcome == perception::StepOutcome::kMoved ? r.model : "";
    step.tracked = !step.moved_model.empty() && r.tracking.status == perception::TrackingStatus::kOk;
    ExploredObject& o = result.objects[static_cast<size_t>(step.object)];
    ++o.pushes;
    if (step.tracked) {
      // The perceived motion at the model's centroid where it stood before the push.
      const perception::ObjectModel& m = tracker->models()[static_cast<size_t>(step.object)];
      Vec3 c = Vec3::Zero();
      const std::vector<Eigen::Vector3f>& points = m.pointsAt(r.from_state);
      for (const Eigen::Vector3f& p : points) c += p.cast<double>();
      if (!points.empty()) c = camera.T_world_camera * (m.T_camera_obj(r.from_state) * (c / static_cast<double>(points.size())));
      step.footprint_centre = c.head<2>();
      step.perceived = planarMotion(r.tracking.T_motion, camera.T_world_camera, c);
      o.rotation_deg += std::abs(step.perceived.dtheta) * 180.0 / M_PI;
    }
    step.report = std::move(r);
    o.steps.push_back(static_cast<int>(result.steps.size()));
    result.steps.push_back(std::move(step));
  }

  if (settings.refine.enabled)
    for (ExploredObject& o : result.objects) {
      if (!o.movable || tracker->models()[static_cast<size_t>(object_of[o.id])].transitions().empty()) continue;
      refineExploredObject(*tracker, o, settings.refine);
      result.seconds.refinement += o.refinement.seconds;
    }
  for (ExploredObject& o : result.objects) o.model_sizes.back() = tracker->models()[static_cast<size_t>(object_of[o.id])].size();
  result.wall_seconds = since(t0);
  return result;
}

}  // namespace tactex::experiments

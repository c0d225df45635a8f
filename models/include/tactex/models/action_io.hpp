#pragma once
// Actions files (YAML, format "tactex-actions/1") and push actions in captures (thesis Sec. 4.3).
// Format: notebooks_docs/actions-format.md; schema: schemas/tactex-actions-1.schema.json.
//
// A file is a bare list of actions or a map {format: tactex-actions/1, actions: [...]}:
//   - {type: translate, contact: [x, y], direction: [dx, dy], distance: 0.10, height: 0.02}
//   - {type: rotate, center: [x, y], contact: [x, y], angle_deg: 30}
//   - {type: waypoints, waypoints: [[x, y, yaw], ...]}          # yaw in radians
// each optionally with `target: ID` and `executed: {status: ok, gripper_path: [[x, y, yaw], ...]}`.

#include <tactex/models/capture.hpp>
#include <tactex/models/push_action.hpp>
#include <tactex/models/scene.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tactex {

inline constexpr const char* kActionsFormat = "tactex-actions/1";

/// Reads an actions document strictly (unknown keys, wrong types, missing required keys); `name`
/// names it in messages. Throws InputError "NAME:LINE: actions[2].direction: problem".
std::vector<PushAction> parseActions(const std::string& text, const std::string& name);

/// parseActions on the file's text; InputError "PATH: file not found" when there is none.
std::vector<PushAction> loadActions(const std::string& path);

/// loadActions, then checkActions against `scene`: every action is checked before any runs.
std::vector<PushAction> loadActions(const std::string& path, const Scene& scene);

/// Throws InputError "NAME: actions[i]: problem" for the first action checkAction rejects.
void checkActions(const std::vector<PushAction>& actions, const Scene& scene, const std::string& name);

/// The action as a capture action after state `after_state`. type: "translate" | "rotate" |
/// "waypoints"; numbers: contact, direction, distance (translate), center, contact, angle_deg
/// (rotate, degrees), waypoints (x, y, yaw per waypoint, flattened), height, and after execution
/// gripper_path (flattened like waypoints); text: target (when set), status (when executed),
/// landed ("true", when the fingers met something coming down).
CaptureAction toCaptureAction(const PushAction& action, int after_state);

/// The inverse of toCaptureAction. Throws InputError "action after state N: problem" on an
/// unknown type, an unknown or missing key, or a wrong number count.
PushAction fromCaptureAction(const CaptureAction& action);

/// Per state s of the capture: where the push after s touched (its contact at its height, camera
/// frame, m): what the robot knew of its own push, not ground truth. None for the last state, for
/// waypoint actions and when the capture has no T_world_camera.
std::vector<std::optional<Vec3>> pushPointsCamera(const Capture& capture);

}  // namespace tactex

#pragma once
// Reading scene files. Every problem is an InputError "FILE:LINE: KEY: problem" (one line).

#include <tactex/models/scene.hpp>

#include <string>

namespace tactex {

/// Reads, builds meshes for and checks a scene file: unknown keys, wrong types, out-of-range values,
/// missing mesh files, overlapping objects and objects off the table are InputErrors.
Scene loadScene(const std::string& path);

/// The same from YAML text; `name` stands for the file in messages and `base_dir` resolves mesh paths.
Scene parseScene(const std::string& yaml_text, const std::string& name, const std::string& base_dir);

/// Checks a built scene (also one assembled in code): ids unique, objects on the table and apart.
/// Returns "" when fine, else the first problem found.
std::string checkScene(const Scene& scene);

}  // namespace tactex

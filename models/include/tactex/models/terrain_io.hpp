#pragma once
// Terrain scene files (YAML, format "tactex-scene/2": `terrain` in place of the table-top's `table`;
// notebooks_docs/scene-format.md). Every problem is an InputError "FILE:LINE: KEY: problem".

#include <tactex/models/terrain.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace tactex {

/// Reads a terrain scene and builds it: the sand from the terrain section and the seed, the rocks
/// from their list or from `rocks: {generate: ...}`. `seed` (e.g. the command line's) replaces the
/// file's. Rocks overlapping or off the patch are InputErrors.
TerrainScene loadTerrainScene(const std::string& path, std::optional<std::uint64_t> seed = std::nullopt);

/// The same from YAML text; `name` stands for the file in messages.
TerrainScene parseTerrainScene(const std::string& yaml_text, const std::string& name,
                               std::optional<std::uint64_t> seed = std::nullopt);

/// True when the YAML text declares format tactex-scene/2 (a quick look, for commands that take both).
bool isTerrainSceneText(const std::string& yaml_text);

}  // namespace tactex

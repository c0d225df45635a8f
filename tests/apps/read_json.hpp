#pragma once
// Reading the JSON files the commands write (summary.json, track.json), for the app tests.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace tactex::test {

inline nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace tactex::test

#include "mjcf_text.hpp"
#include "box_box_guard.hpp"

#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>

namespace tactex::sim::mjcf {

mjModel* loadMjcfText(const std::string& xml, const char* name, std::string& error) {
  installBoxBoxGuard();  // before MuJoCo ever collides two of our boxes
  auto vfs = std::make_unique<mjVFS>();  // about 2 MB of file names: not for the stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(vfs.get());
    throw std::runtime_error("MuJoCo: cannot allocate the in-memory model file");
  }
  const int file = mj_findFileVFS(vfs.get(), name);
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[file]));
  std::array<char, 1000> message{};
  mjModel* model = mj_loadXML(name, vfs.get(), message.data(), static_cast<int>(message.size()));
  mj_deleteVFS(vfs.get());
  error = model ? std::string() : std::string(message.data());
  return model;
}

}  // namespace tactex::sim::mjcf

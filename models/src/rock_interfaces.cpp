#include <tactex/models/rock_interfaces.hpp>

namespace tactex {

const char* toString(GraspReport::Status status) {
  switch (status) {
    case GraspReport::kHolding: return "holding";
    case GraspReport::kEmpty: return "empty";
    case GraspReport::kFailed: return "failed";
  }
  return "?";
}

}  // namespace tactex

#include <tactex/planning/turn_response.hpp>

#include <tactex/models/statistics.hpp>

#include <algorithm>
#include <cmath>

namespace tactex::planning {

std::string TurnResponseSettings::validate() const {
  if (!(min_arc_deg > 0.0)) return "min_arc_deg must be positive";
  if (!(min_gain > 0.0 && max_gain >= min_gain && max_gain <= 10.0))
    return "need 0 < min_gain <= max_gain <= 10";
  if (min_samples < 1) return "min_samples must be at least 1";
  return "";
}

bool TurnResponse::add(double arc, double turned, const TurnResponseSettings& settings) {
  if (!std::isfinite(arc) || !std::isfinite(turned)) return false;
  if (!(std::abs(arc) * 180.0 / M_PI >= settings.min_arc_deg)) return false;
  const double ratio = turned / arc;  // negative when the object turned against the arc
  if (!(ratio >= settings.min_gain && ratio <= settings.max_gain)) return false;
  ratios_.push_back(ratio);
  return true;
}

double TurnResponse::gain(const TurnResponseSettings& settings) const {
  if (!settings.enabled || ratios_.size() < static_cast<size_t>(std::max(1, settings.min_samples))) return 1.0;
  return median(ratios_);
}

}  // namespace tactex::planning

// Stopping risk and safe speed from the work–energy chance constraint (paper §VI):
// K_req (19), the stopping event (20), Gaussian work (21), risk P(W_f < K_req) from
// (24)-(25) and the largest admissible initial speed (26).
#include "gp/stopping_risk.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "gp/normal.h"

namespace fasp::gp {
namespace {

void CheckWork(const WorkStats& work) {
  if (!std::isfinite(work.mean_J_per_kg) || !std::isfinite(work.std_J_per_kg) || work.std_J_per_kg < 0.0) {
    std::ostringstream m;
    m << "work: mean_J_per_kg = " << work.mean_J_per_kg << " and std_J_per_kg = " << work.std_J_per_kg
      << " must be finite, std >= 0";
    throw std::invalid_argument(m.str());
  }
}

void CheckSpeed(const char* name, double v) {
  if (!std::isfinite(v) || v < 0.0) {
    std::ostringstream m;
    m << name << " = " << v << " must be finite and >= 0";
    throw std::invalid_argument(m.str());
  }
}

}  // namespace

double StoppingRisk(const WorkStats& work, double speed_mps, double target_speed_mps) {
  CheckWork(work);
  CheckSpeed("speed_mps", speed_mps);
  CheckSpeed("target_speed_mps", target_speed_mps);
  if (speed_mps <= target_speed_mps) return 0.0;
  const double required = 0.5 * (speed_mps * speed_mps - target_speed_mps * target_speed_mps);
  if (work.std_J_per_kg == 0.0) return required > work.mean_J_per_kg ? 1.0 : 0.0;
  return NormalCdf((required - work.mean_J_per_kg) / work.std_J_per_kg);
}

std::optional<double> MaxSafeSpeed(const WorkStats& work, double target_speed_mps, double risk) {
  CheckWork(work);
  CheckSpeed("target_speed_mps", target_speed_mps);
  if (!(risk > 0.0 && risk < 1.0)) {
    std::ostringstream m;
    m << "risk = " << risk << " must lie in the open interval (0, 1)";
    throw std::invalid_argument(m.str());
  }
  const double margin = work.mean_J_per_kg - NormalQuantile(1.0 - risk) * work.std_J_per_kg;
  if (!(margin > 0.0)) return std::nullopt;  // right side of (26) <= V_f²
  return std::sqrt(target_speed_mps * target_speed_mps + 2.0 * margin);
}

}  // namespace fasp::gp

// The names of results/batch_kinds.h.
#include "results/batch_kinds.h"

namespace fasp::results {

const char* ToString(Mode mode) {
  return mode == Mode::kAeb ? "aeb" : "acc";
}

std::optional<Mode> ParseMode(std::string_view text) {
  for (Mode m : kModes) {
    if (text == ToString(m)) return m;
  }
  return std::nullopt;
}

const char* ToString(ControllerKind kind) {
  return kind == ControllerKind::kMpc ? "mpc" : "rss_baseline";
}

std::optional<ControllerKind> ParseControllerKind(std::string_view text) {
  for (ControllerKind k : kControllerKinds) {
    if (text == ToString(k)) return k;
  }
  return std::nullopt;
}

}  // namespace fasp::results

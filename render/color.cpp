// Palette and colour maps (see color.h).
#include "render/color.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fasp::render {

namespace {
std::uint8_t Mix(std::uint8_t a, std::uint8_t b, double t) {
  return static_cast<std::uint8_t>(std::lround(a + (static_cast<double>(b) - a) * t));
}
}  // namespace

Color Color::Lighten(double t) const {
  t = std::clamp(t, 0.0, 1.0);
  return Color{Mix(r, 255, t), Mix(g, 255, t), Mix(b, 255, t), a};
}

Color palette::Series(int i) {
  static constexpr Color kCycle[] = {kBlue, kRed, kGreen, kYellow, kCyan, kPurple, kGrey};
  constexpr int n = static_cast<int>(sizeof(kCycle) / sizeof(kCycle[0]));
  return kCycle[((i % n) + n) % n];
}

Colormap::Colormap(std::vector<Color> anchors) : anchors_(std::move(anchors)) {
  if (anchors_.size() < 2) {
    throw std::invalid_argument("Colormap: anchors has " + std::to_string(anchors_.size()) +
                                " colours; need at least 2");
  }
}

Colormap Colormap::Viridis() {
  return Colormap({Color::Hex(0x440154), Color::Hex(0x482475), Color::Hex(0x414487), Color::Hex(0x355F8D),
                   Color::Hex(0x2A788E), Color::Hex(0x21918C), Color::Hex(0x22A884), Color::Hex(0x44BF70),
                   Color::Hex(0x7AD151), Color::Hex(0xBDDF26), Color::Hex(0xFDE725)});
}

Colormap Colormap::Friction() {
  // Ice (pale cyan-white) → snow/wet (steel blue) → asphalt (dark grey). Lightness falls
  // monotonically from ~93 % to ~30 %.
  return Colormap({Color::Hex(0xE4F1FA), Color::Hex(0xB5D3EA), Color::Hex(0x86A9C8), Color::Hex(0x66809C),
                   Color::Hex(0x545D68), Color::Hex(0x3E4147)});
}

Color Colormap::At(double t) const {
  if (!(t > 0.0)) return anchors_.front();  // also NaN
  if (t >= 1.0) return anchors_.back();
  const double x = t * static_cast<double>(anchors_.size() - 1);
  const auto i = static_cast<std::size_t>(x);
  const double f = x - static_cast<double>(i);
  const Color& a = anchors_[i];
  const Color& b = anchors_[std::min(i + 1, anchors_.size() - 1)];
  return Color{Mix(a.r, b.r, f), Mix(a.g, b.g, f), Mix(a.b, b.b, f), Mix(a.a, b.a, f)};
}

Color Colormap::Map(double v, double lo, double hi) const {
  if (!(lo < hi)) {
    throw std::invalid_argument("Colormap::Map: range [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                "] must have lo < hi");
  }
  return At((v - lo) / (hi - lo));
}

Color FrictionColor(double mu) {
  static const Colormap kMap = Colormap::Friction();
  return kMap.Map(mu, kFrictionColorMin, kFrictionColorMax);
}

}  // namespace fasp::render

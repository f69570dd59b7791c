// Colours for figures and frames: an 8-bit RGBA colour, a fixed colour-blind-friendly
// palette (Paul Tol's "bright" qualitative scheme plus neutrals) and sequential colour
// maps (viridis, and a friction map from icy pale blue to dry-asphalt grey) used to
// colour the road by friction μ(s) (paper §V, Fig. 4). No paper equations.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace fasp::render {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;

  /// From 0xRRGGBB and an alpha in [0, 1].
  static constexpr Color Hex(std::uint32_t rgb, double alpha = 1.0) {
    return Color{static_cast<std::uint8_t>((rgb >> 16) & 0xFF), static_cast<std::uint8_t>((rgb >> 8) & 0xFF),
                 static_cast<std::uint8_t>(rgb & 0xFF),
                 static_cast<std::uint8_t>(alpha <= 0.0   ? 0
                                           : alpha >= 1.0 ? 255
                                                          : alpha * 255.0 + 0.5)};
  }
  /// The same colour with alpha replaced, alpha in [0, 1].
  constexpr Color WithAlpha(double alpha) const {
    Color c = *this;
    c.a = static_cast<std::uint8_t>(alpha <= 0.0 ? 0 : alpha >= 1.0 ? 255 : alpha * 255.0 + 0.5);
    return c;
  }
  /// Linear blend towards white by t in [0, 1] (for lighter fills without transparency).
  Color Lighten(double t) const;
  friend constexpr bool operator==(const Color&, const Color&) = default;
};

/// The fixed palette. Series colours are Paul Tol's "bright" scheme, distinguishable
/// under the common colour-vision deficiencies; neutrals are for axes, grid and text.
namespace palette {
inline constexpr Color kBlue = Color::Hex(0x4477AA);
inline constexpr Color kRed = Color::Hex(0xEE6677);
inline constexpr Color kGreen = Color::Hex(0x228833);
inline constexpr Color kYellow = Color::Hex(0xCCBB44);
inline constexpr Color kCyan = Color::Hex(0x66CCEE);
inline constexpr Color kPurple = Color::Hex(0xAA3377);
inline constexpr Color kGrey = Color::Hex(0xBBBBBB);
/// Darker companions for emphasis (Tol "high contrast" / "dark" members).
inline constexpr Color kDarkBlue = Color::Hex(0x004488);
inline constexpr Color kDarkRed = Color::Hex(0x994455);
inline constexpr Color kOrange = Color::Hex(0xEE7733);
inline constexpr Color kBlack = Color::Hex(0x000000);
inline constexpr Color kWhite = Color::Hex(0xFFFFFF);
/// Figure furniture.
inline constexpr Color kText = Color::Hex(0x1A1A1A);
inline constexpr Color kAxis = Color::Hex(0x262626);
inline constexpr Color kGrid = Color::Hex(0xE3E3E3);
inline constexpr Color kLegendFrame = Color::Hex(0xC8C8C8);

/// Series colour i (cycles through blue, red, green, yellow, cyan, purple, grey).
Color Series(int i);
}  // namespace palette

/// A sequential colour map: piecewise-linear interpolation between evenly spaced anchors.
class Colormap {
 public:
  /// Anchors evenly spaced on [0, 1]; at least 2. Throws std::invalid_argument otherwise.
  explicit Colormap(std::vector<Color> anchors);
  /// matplotlib's viridis (perceptually uniform, colour-blind safe), 11 anchors.
  static Colormap Viridis();
  /// Friction: t = 0 (ice) pale blue → t = 1 (dry asphalt) dark grey, monotone in
  /// lightness so it survives greyscale printing and colour-vision deficiencies.
  static Colormap Friction();
  /// Colour at t, clamped to [0, 1]; NaN gives the first anchor.
  Color At(double t) const;
  /// Colour of value v on the range [lo, hi] (lo < hi, else std::invalid_argument).
  Color Map(double v, double lo, double hi) const;
  std::span<const Color> anchors() const { return anchors_; }

 private:
  std::vector<Color> anchors_;
};

/// Friction μ → colour on the fixed range [0.1, 1.2] with Colormap::Friction()
/// (assumption: covers ice ≈ 0.1 to dry asphalt ≈ 1.2, the paper's §X scenarios).
Color FrictionColor(double mu);
inline constexpr double kFrictionColorMin = 0.1;
inline constexpr double kFrictionColorMax = 1.2;

}  // namespace fasp::render

// The shared DejaVu Sans atlas (see fonts_internal.h).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "render/fonts_internal.h"
#include "render/render_error.h"

namespace fasp::render::internal {

namespace {

// Baked sizes [px]. Regular covers tick labels to titles at 1× and 2× supersampling
// (assumption: 11-48 px is the range the figure themes use; larger sizes are scaled).
constexpr std::array<float, 19> kRegularSizes = {11, 12, 13, 14, 15, 16, 17, 18, 20, 22,
                                                 24, 26, 28, 30, 32, 36, 40, 44, 48};
constexpr std::array<float, 14> kBoldSizes = {12, 13, 14, 16, 18, 20, 22, 24, 28, 32, 36, 40, 44, 48};

// Basic Latin, Latin-1, Greek, dashes/quotes, super/subscripts, arrows, math symbols.
const ImWchar kGlyphRanges[] = {0x0020, 0x007E, 0x00A0, 0x00FF, 0x0391, 0x03A9, 0x03B1, 0x03C9, 0x2013,
                                0x2014, 0x2018, 0x201D, 0x2022, 0x2022, 0x2026, 0x2026, 0x2070, 0x2071,
                                0x2074, 0x208E, 0x2190, 0x2193, 0x2202, 0x2202, 0x2206, 0x2206, 0x2211,
                                0x2212, 0x221A, 0x221A, 0x221E, 0x221E, 0x2248, 0x2248, 0x2260, 0x2260,
                                0x2264, 0x2265, 0x22C5, 0x22C5, 0};

std::filesystem::path FontDir() {
  if (const char* env = std::getenv("FASP_FONT_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return "/usr/share/fonts/truetype/dejavu";
}

std::vector<unsigned char> LoadTtf(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw RenderError("font not found: " + path.string() +
                      " (install the Debian package fonts-dejavu-core, or set FASP_FONT_DIR to "
                      "a folder holding DejaVuSans.ttf and DejaVuSans-Bold.ttf)");
  }
  return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Font index layout in atlas_.Fonts: regular sizes first, then bold sizes.
struct Faces {
  std::vector<unsigned char> regular, bold;
};

}  // namespace

FontAtlas::FontAtlas() {
  static Faces faces;  // TTF bytes must outlive the atlas (FontDataOwnedByAtlas = false)
  const std::filesystem::path dir = FontDir();
  faces.regular = LoadTtf(dir / "DejaVuSans.ttf");
  faces.bold = LoadTtf(dir / "DejaVuSans-Bold.ttf");
  atlas_.TexDesiredWidth = 2048;
  atlas_.TexGlyphPadding = 1;
  atlas_.Flags |= ImFontAtlasFlags_NoMouseCursors;
  auto add = [&](std::vector<unsigned char>& ttf, float size) {
    ImFontConfig cfg;
    cfg.FontDataOwnedByAtlas = false;
    cfg.OversampleH = 1;
    cfg.OversampleV = 1;
    cfg.PixelSnapH = true;
    cfg.GlyphRanges = kGlyphRanges;
    if (atlas_.AddFontFromMemoryTTF(ttf.data(), static_cast<int>(ttf.size()), size, &cfg, kGlyphRanges) ==
        nullptr) {
      throw RenderError("cannot load DejaVu Sans at " + std::to_string(size) + " px");
    }
  };
  for (float s : kRegularSizes) add(faces.regular, s);
  for (float s : kBoldSizes) add(faces.bold, s);
  if (!atlas_.Build()) throw RenderError("cannot build the font atlas");
  int bpp = 0;
  atlas_.GetTexDataAsAlpha8(&pixels_, &tex_width_, &tex_height_, &bpp);
  if (pixels_ == nullptr || bpp != 1) throw RenderError("font atlas has no alpha-8 texture");
  atlas_.TexID = reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(kFontTextureName));
}

const FontAtlas& FontAtlas::Get() {
  static const FontAtlas instance;  // C++11 magic statics: built once, thread-safe
  return instance;
}

FontChoice FontAtlas::Choose(float size_px, FontFace face) const {
  const bool bold = face == FontFace::kBold;
  const int offset = bold ? static_cast<int>(kRegularSizes.size()) : 0;
  const float* sizes = bold ? kBoldSizes.data() : kRegularSizes.data();
  const int n = bold ? static_cast<int>(kBoldSizes.size()) : static_cast<int>(kRegularSizes.size());
  int best = 0;
  float best_err = 1e30f;
  for (int i = 0; i < n; ++i) {
    const float err = std::fabs(std::log(sizes[i] / size_px));
    if (err < best_err) {
      best_err = err;
      best = i;
    }
  }
  FontChoice c;
  c.font = atlas_.Fonts[offset + best];
  c.size_px = best_err < 0.06f ? sizes[best] : size_px;
  return c;
}

ImVec2 FontAtlas::Measure(std::string_view text, float size_px, FontFace face) const {
  const FontChoice c = Choose(size_px, face);
  return c.font->CalcTextSizeA(c.size_px, 1e30f, 0.0f, text.data(), text.data() + text.size());
}

}  // namespace fasp::render::internal

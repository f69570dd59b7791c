// PNG encode/decode and atomic writes (see image.h). The encoder is ours (the PNG container
// is three chunks); deflate, Adler-32 and CRC-32 are libdeflate's. The only translation
// unit that compiles the stb_image implementation (decoding), `static` so it cannot clash
// with the copy inside Debian's libstb.
#include "render/image.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include <libdeflate.h>
#include <unistd.h>

#include "render/allocator_internal.h"
#include "render/run_length_deflate_internal.h"
#include "results/atomic_file.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#endif
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#include <stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace fasp::render {

namespace {

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

/// One compressor per thread and level (a libdeflate compressor must not be shared between
/// threads; allocating one costs more than compressing a small figure).
libdeflate_compressor* ThreadCompressor(int level) {
  thread_local std::array<std::unique_ptr<libdeflate_compressor, CompressorDeleter>, 13> compressors;
  auto& c = compressors[static_cast<std::size_t>(level)];
  if (!c) {
    c.reset(libdeflate_alloc_compressor(level));
    if (!c) throw std::runtime_error("EncodePng: libdeflate_alloc_compressor failed (out of memory?)");
  }
  return c.get();
}

int Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

/// Row `row` (bytes) filtered with PNG filter `type` into out (prior = previous row or null).
void FilterRow(int type, const std::uint8_t* row, const std::uint8_t* prior, std::size_t n,
               std::uint8_t* out) {
  constexpr std::size_t bpp = 3;
  switch (type) {
    case 0:
      std::memcpy(out, row, n);
      break;
    case 1:
      for (std::size_t i = 0; i < n; ++i)
        out[i] = static_cast<std::uint8_t>(row[i] - (i >= bpp ? row[i - bpp] : 0));
      break;
    case 2:
      if (!prior) {
        std::memcpy(out, row, n);
      } else {
        for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - prior[i]);
      }
      break;
    case 3:
      for (std::size_t i = 0; i < n; ++i) {
        const int a = i >= bpp ? row[i - bpp] : 0, b = prior ? prior[i] : 0;
        out[i] = static_cast<std::uint8_t>(row[i] - ((a + b) >> 1));
      }
      break;
    default:
      for (std::size_t i = 0; i < n; ++i) {
        const int a = i >= bpp ? row[i - bpp] : 0, b = prior ? prior[i] : 0;
        const int c = (i >= bpp && prior) ? prior[i - bpp] : 0;
        out[i] = static_cast<std::uint8_t>(row[i] - Paeth(a, b, c));
      }
      break;
  }
}

void PutU32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  v.push_back(static_cast<std::uint8_t>(x >> 24));
  v.push_back(static_cast<std::uint8_t>(x >> 16));
  v.push_back(static_cast<std::uint8_t>(x >> 8));
  v.push_back(static_cast<std::uint8_t>(x));
}

/// Appends a chunk: length, type, data, CRC-32 over type and data.
void PutChunk(std::vector<std::uint8_t>& png, const char type[4], const std::uint8_t* data, std::size_t n) {
  PutU32(png, static_cast<std::uint32_t>(n));
  const std::size_t type_at = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data, data + n);
  const std::uint32_t crc = libdeflate_crc32(0, png.data() + type_at, n + 4);
  PutU32(png, crc);
}

}  // namespace

std::vector<std::uint8_t> EncodePng(const Image& image, const PngOptions& options) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw std::invalid_argument("EncodePng: image is " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " with " + std::to_string(image.rgb.size()) +
                                " bytes; need width, height > 0 and width*height*3 bytes");
  }
  if (options.deflate_level < 0 || options.deflate_level > 12) {
    throw std::invalid_argument("PngOptions.deflate_level = " + std::to_string(options.deflate_level) +
                                "; allowed 0..12");
  }
  if (options.filter < -1 || options.filter > 4) {
    throw std::invalid_argument("PngOptions.filter = " + std::to_string(options.filter) + "; allowed -1..4");
  }
  internal::KeepLargeAllocationsInHeap();
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  const std::size_t h = static_cast<std::size_t>(image.height);
  // The filtered scanlines: one filter-type byte, then the row.
  thread_local std::vector<std::uint8_t> filtered, trial;
  filtered.resize(h * (stride + 1));
  trial.resize(stride);
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint8_t* row = image.rgb.data() + y * stride;
    const std::uint8_t* prior = y ? row - stride : nullptr;
    std::uint8_t* out = filtered.data() + y * (stride + 1);
    int type = options.filter;
    if (type < 0) {
      // Minimum sum of absolute differences (the PNG specification's heuristic).
      long best = -1;
      for (int t = 0; t <= 4; ++t) {
        FilterRow(t, row, prior, stride, trial.data());
        long sum = 0;
        for (std::size_t i = 0; i < stride; ++i)
          sum += std::abs(static_cast<int>(static_cast<std::int8_t>(trial[i])));
        if (best < 0 || sum < best) {
          best = sum;
          type = t;
        }
      }
    }
    out[0] = static_cast<std::uint8_t>(type);
    FilterRow(type, row, prior, stride, out + 1);
  }
  // The zlib stream, in a per-thread buffer (no zero-filled allocation per frame).
  thread_local std::vector<std::uint8_t> z;
  std::size_t zn = 0;
  if (options.run_length) {
    z.clear();
    z.reserve(filtered.size() / 8 + 1024);
    internal::AppendRunLengthZlib(filtered.data(), filtered.size(), z);
    zn = z.size();
  } else {
    libdeflate_compressor* c = ThreadCompressor(options.deflate_level);
    const std::size_t bound = libdeflate_zlib_compress_bound(c, filtered.size());
    if (z.size() < bound) z.resize(bound);
    zn = libdeflate_zlib_compress(c, filtered.data(), filtered.size(), z.data(), z.size());
    if (zn == 0) throw std::runtime_error("EncodePng: libdeflate_zlib_compress failed (bound too small)");
  }

  std::vector<std::uint8_t> png;
  png.reserve(8 + 25 + 12 + zn + 12);
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  png.insert(png.end(), kSignature, kSignature + 8);
  std::vector<std::uint8_t> ihdr;
  PutU32(ihdr, static_cast<std::uint32_t>(image.width));
  PutU32(ihdr, static_cast<std::uint32_t>(image.height));
  ihdr.insert(ihdr.end(),
              {8, 2, 0, 0, 0});  // 8-bit, truecolour RGB, deflate, adaptive filtering, no interlace
  PutChunk(png, "IHDR", ihdr.data(), ihdr.size());
  PutChunk(png, "IDAT", z.data(), zn);
  PutChunk(png, "IEND", nullptr, 0);
  return png;
}

void WriteFileAtomic(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  results::WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void WritePng(const std::filesystem::path& path, const Image& image, const PngOptions& options) {
  WriteFileAtomic(path, EncodePng(image, options));
}

Image DecodePng(const std::vector<std::uint8_t>& bytes) {
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &n, 3);
  if (px == nullptr) {
    throw std::runtime_error(std::string("DecodePng: ") + stbi_failure_reason());
  }
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.assign(px, px + static_cast<std::size_t>(w) * h * 3);
  stbi_image_free(px);
  return img;
}

Image ReadPng(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return DecodePng(bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

}  // namespace fasp::render

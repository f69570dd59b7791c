// Run-length zlib stream with fixed Huffman codes (see run_length_deflate_internal.h).
#include "render/run_length_deflate_internal.h"

#include <libdeflate.h>

#include <array>
#include <cstring>

namespace fasp::render::internal {

namespace {

constexpr std::size_t kDistance = 3;  // one RGB pixel
constexpr std::size_t kMinMatch = 3, kMaxMatch = 258;

/// The reversed (LSB-first) bits of a Huffman code of `len` bits.
std::uint32_t Reverse(std::uint32_t code, int len) {
  std::uint32_t r = 0;
  for (int i = 0; i < len; ++i) r |= ((code >> i) & 1u) << (len - 1 - i);
  return r;
}

struct Code {
  std::uint32_t bits = 0;  // LSB-first, ready to OR into the stream
  int len = 0;
};

/// Fixed literal/length code of symbol 0..287 (RFC 1951 §3.2.6).
Code FixedLitLen(int sym) {
  if (sym < 144) return {Reverse(0x30u + sym, 8), 8};
  if (sym < 256) return {Reverse(0x190u + (sym - 144), 9), 9};
  if (sym < 280) return {Reverse(static_cast<std::uint32_t>(sym - 256), 7), 7};
  return {Reverse(0xC0u + (sym - 280), 8), 8};
}

struct Tables {
  std::array<Code, 256> literal;
  /// Length 3..258 followed by distance 3: length code, its extra bits, distance code 2
  /// (5 bits, no extra bits) in one bit string.
  std::array<Code, kMaxMatch + 1> match;
  Code end_of_block;
  Tables() {
    for (int b = 0; b < 256; ++b) literal[b] = FixedLitLen(b);
    end_of_block = FixedLitLen(256);
    // Length codes 257..285: base lengths and extra bits (RFC 1951 §3.2.5).
    static const int kBase[29] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31,
                                  35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const int kExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2,
                                   3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    const Code dist{Reverse(kDistance - 1, 5), 5};  // distance code 2 = distance 3
    for (int L = static_cast<int>(kMinMatch); L <= static_cast<int>(kMaxMatch); ++L) {
      int i = 28;
      while (kBase[i] > L) --i;
      const Code c = FixedLitLen(257 + i);
      Code m;
      m.bits = c.bits | (static_cast<std::uint32_t>(L - kBase[i]) << c.len);
      m.len = c.len + kExtra[i];
      m.bits |= dist.bits << m.len;
      m.len += dist.len;
      match[L] = m;
    }
  }
};

const Tables& FixedTables() {
  static const Tables t;
  return t;
}

/// LSB-first bit writer into a byte vector.
class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void Put(std::uint32_t bits, int len) {
    acc_ |= static_cast<std::uint64_t>(bits) << count_;
    count_ += len;
    if (count_ >= 32) {
      const std::size_t at = out_.size();
      out_.resize(at + 4);
      const std::uint32_t w = static_cast<std::uint32_t>(acc_);
      out_[at] = static_cast<std::uint8_t>(w);
      out_[at + 1] = static_cast<std::uint8_t>(w >> 8);
      out_[at + 2] = static_cast<std::uint8_t>(w >> 16);
      out_[at + 3] = static_cast<std::uint8_t>(w >> 24);
      acc_ >>= 32;
      count_ -= 32;
    }
  }
  void Flush() {
    while (count_ > 0) {
      out_.push_back(static_cast<std::uint8_t>(acc_));
      acc_ >>= 8;
      count_ -= 8;
    }
    count_ = 0;
  }

 private:
  std::vector<std::uint8_t>& out_;
  std::uint64_t acc_ = 0;
  int count_ = 0;
};

/// Length of the match of data[i..] with data[i-3..], at most max.
std::size_t MatchLength(const std::uint8_t* data, std::size_t i, std::size_t max) {
  std::size_t L = 0;
  while (L + 8 <= max) {
    std::uint64_t a, b;
    std::memcpy(&a, data + i + L, 8);
    std::memcpy(&b, data + i + L - kDistance, 8);
    if (a != b) {
      return L + static_cast<std::size_t>(__builtin_ctzll(a ^ b) / 8);  // little-endian
    }
    L += 8;
  }
  while (L < max && data[i + L] == data[i + L - kDistance]) ++L;
  return L;
}

}  // namespace

void AppendRunLengthZlib(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "MatchLength assumes little-endian words");
  const Tables& t = FixedTables();
  out.push_back(0x78);  // CMF: deflate, 32 K window
  out.push_back(0x01);  // FLG: fastest, no dictionary; (0x78 << 8 | 0x01) % 31 == 0
  BitWriter w(out);
  w.Put(0x1u | (0x1u << 1), 3);  // BFINAL = 1, BTYPE = 01 (fixed Huffman)
  std::size_t i = 0;
  for (; i < n && i < kDistance; ++i) w.Put(t.literal[data[i]].bits, t.literal[data[i]].len);
  while (i < n) {
    const std::size_t L = MatchLength(data, i, std::min(kMaxMatch, n - i));
    if (L >= kMinMatch) {
      w.Put(t.match[L].bits, t.match[L].len);
      i += L;
    } else {
      w.Put(t.literal[data[i]].bits, t.literal[data[i]].len);
      ++i;
    }
  }
  w.Put(t.end_of_block.bits, t.end_of_block.len);
  w.Flush();
  const std::uint32_t adler = libdeflate_adler32(1, data, n);
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(adler >> s));
}

}  // namespace fasp::render::internal

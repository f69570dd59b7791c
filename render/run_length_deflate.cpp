// Run-length zlib stream with dynamic Huffman codes (see run_length_deflate_internal.h).
// Two passes over the data: the first finds the matches (the bytes repeat those one pixel
// back) and counts the symbols, the second writes one dynamic-Huffman deflate block
// (RFC 1951 §3.2.7) with length-limited canonical codes built from those counts.
#include <algorithm>
#include <array>
#include <cstring>

#include <libdeflate.h>

#include "render/run_length_deflate_internal.h"

namespace fasp::render::internal {

namespace {

constexpr std::size_t kDistance = 3;  // one RGB pixel
constexpr std::size_t kMinMatch = 3, kMaxMatch = 258;
constexpr int kLitLenSymbols = 286, kCodeLengthSymbols = 19;

// Length codes 257..285: base lengths and extra bits (RFC 1951 §3.2.5).
constexpr int kLengthBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr int kLengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
// The order in which the code-length code's lengths are sent (RFC 1951 §3.2.7).
constexpr int kCodeLengthOrder[kCodeLengthSymbols] = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                                      11, 4,  12, 3, 13, 2, 14, 1, 15};

/// Length code index 0..28 of each match length 3..258.
const std::array<std::uint8_t, kMaxMatch + 1>& LengthIndex() {
  static const auto table = [] {
    std::array<std::uint8_t, kMaxMatch + 1> t{};
    for (int L = static_cast<int>(kMinMatch); L <= static_cast<int>(kMaxMatch); ++L) {
      int i = 28;
      while (kLengthBase[i] > L) --i;
      t[static_cast<std::size_t>(L)] = static_cast<std::uint8_t>(i);
    }
    return t;
  }();
  return table;
}

/// Code lengths (<= max_len) of a Huffman code for the counts; 0 for unused symbols. At
/// least two symbols get a length (a one-symbol code is padded with a second), so every
/// code is complete. Deterministic: ties are broken by symbol number.
void HuffmanLengths(const std::uint32_t* freq, int n, int max_len, std::uint8_t* len) {
  std::fill(len, len + n, std::uint8_t{0});
  std::vector<std::uint32_t> f(freq, freq + n);
  int used = 0;
  for (int s = 0; s < n; ++s) used += f[s] > 0;
  if (used == 0) return;
  if (used == 1) {
    for (int s = 0; s < n; ++s) {
      if (f[s] > 0) {
        len[s] = 1;
        len[s == 0 ? 1 : 0] = 1;
        return;
      }
    }
  }
  for (;;) {
    // Leaves sorted by (count, symbol); two-queue construction (leaves, then internal
    // nodes in creation order, whose weights never decrease).
    std::vector<int> leaves;
    for (int s = 0; s < n; ++s) {
      if (f[s] > 0) leaves.push_back(s);
    }
    std::stable_sort(leaves.begin(), leaves.end(), [&](int a, int b) { return f[a] < f[b]; });
    const int m = static_cast<int>(leaves.size());
    std::vector<std::uint64_t> weight(static_cast<std::size_t>(2 * m));
    std::vector<int> parent(static_cast<std::size_t>(2 * m), -1);
    for (int i = 0; i < m; ++i) weight[i] = f[leaves[i]];
    int next_leaf = 0, next_node = m, created = m;
    auto take = [&]() {
      if (next_leaf < m && (next_node >= created || weight[next_leaf] <= weight[next_node]))
        return next_leaf++;
      return next_node++;
    };
    while (created < 2 * m - 1) {
      const int a = take(), b = take();
      weight[created] = weight[a] + weight[b];
      parent[a] = parent[b] = created;
      ++created;
    }
    std::vector<int> depth(static_cast<std::size_t>(2 * m - 1), 0);
    int deepest = 0;
    for (int node = 2 * m - 3; node >= 0; --node) {
      depth[node] = depth[parent[node]] + 1;
      if (node < m) deepest = std::max(deepest, depth[node]);
    }
    if (deepest <= max_len) {
      for (int i = 0; i < m; ++i) len[leaves[i]] = static_cast<std::uint8_t>(depth[i]);
      return;
    }
    for (auto& c : f) c = c > 0 ? (c + 1) / 2 : 0;  // flatten the counts and try again
  }
}

struct Code {
  std::uint32_t bits = 0;  // LSB-first, ready to OR into the stream
  int len = 0;
};

/// Canonical codes (RFC 1951 §3.2.2) of the lengths, bit-reversed for the LSB-first stream.
void CanonicalCodes(const std::uint8_t* len, int n, Code* code) {
  int count[16] = {0};
  for (int s = 0; s < n; ++s) ++count[len[s]];
  count[0] = 0;
  std::uint32_t next[16] = {0};
  std::uint32_t c = 0;
  for (int b = 1; b < 16; ++b) {
    c = (c + static_cast<std::uint32_t>(count[b - 1])) << 1;
    next[b] = c;
  }
  for (int s = 0; s < n; ++s) {
    code[s] = {};
    if (len[s] == 0) continue;
    const std::uint32_t v = next[len[s]]++;
    std::uint32_t r = 0;
    for (int i = 0; i < len[s]; ++i) r |= ((v >> i) & 1u) << (len[s] - 1 - i);
    code[s] = {r, len[s]};
  }
}

/// LSB-first bit writer into a buffer the caller has sized (no bounds checks: see the bound
/// in AppendRunLengthZlib).
class BitWriter {
 public:
  explicit BitWriter(std::uint8_t* p) : p_(p) {}
  /// Up to 32 bits.
  void Put(std::uint32_t bits, int len) {
    acc_ |= static_cast<std::uint64_t>(bits) << count_;
    count_ += len;
    if (count_ >= 32) {
      const std::uint32_t w = static_cast<std::uint32_t>(acc_);  // little-endian store
      std::memcpy(p_, &w, 4);
      p_ += 4;
      acc_ >>= 32;
      count_ -= 32;
    }
  }
  void Put(const Code& c) { Put(c.bits, c.len); }
  /// Writes the last partial byte; returns the end of the data.
  std::uint8_t* Flush() {
    while (count_ > 0) {
      *p_++ = static_cast<std::uint8_t>(acc_);
      acc_ >>= 8;
      count_ -= 8;
    }
    count_ = 0;
    return p_;
  }

 private:
  std::uint8_t* p_;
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

/// One code-length symbol (0..18) and its repeat count's extra bits.
struct ClToken {
  std::uint8_t symbol, extra_bits, extra;
};

/// Run-length coding of the code lengths (RFC 1951 §3.2.7: 16 repeats the previous
/// length 3-6 times, 17 and 18 give 3-10 and 11-138 zeros).
std::vector<ClToken> RunLengthCodeLengths(const std::vector<std::uint8_t>& lengths) {
  std::vector<ClToken> out;
  for (std::size_t i = 0; i < lengths.size();) {
    const std::uint8_t v = lengths[i];
    std::size_t r = 1;
    while (i + r < lengths.size() && lengths[i + r] == v) ++r;
    i += r;
    if (v == 0) {
      while (r >= 11) {
        const std::size_t k = std::min<std::size_t>(r, 138);
        out.push_back({18, 7, static_cast<std::uint8_t>(k - 11)});
        r -= k;
      }
      if (r >= 3) {
        out.push_back({17, 3, static_cast<std::uint8_t>(r - 3)});
        r = 0;
      }
    } else {
      out.push_back({v, 0, 0});
      --r;
      while (r >= 3) {
        const std::size_t k = std::min<std::size_t>(r, 6);
        out.push_back({16, 2, static_cast<std::uint8_t>(k - 3)});
        r -= k;
      }
    }
    for (; r > 0; --r) out.push_back({v, 0, 0});
  }
  return out;
}

}  // namespace

void AppendRunLengthZlib(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "MatchLength assumes little-endian words");
  const auto& length_index = LengthIndex();
  // Pass 1: tokens (a byte < 256 is a literal, 256 + L a match of length L at distance 3)
  // and the literal/length counts.
  thread_local std::vector<std::uint16_t> tokens;
  tokens.clear();
  std::array<std::uint32_t, kLitLenSymbols> freq{};
  std::size_t i = 0;
  for (; i < n && i < kDistance; ++i) {
    tokens.push_back(data[i]);
    ++freq[data[i]];
  }
  while (i < n) {
    const std::size_t L = MatchLength(data, i, std::min(kMaxMatch, n - i));
    if (L >= kMinMatch) {
      tokens.push_back(static_cast<std::uint16_t>(256 + L));
      ++freq[257 + length_index[L]];
      i += L;
    } else {
      tokens.push_back(data[i]);
      ++freq[data[i]];
      ++i;
    }
  }
  freq[256] = 1;  // end of block

  // Codes: literal/length (15 bits at most), distance (only code 2 = distance 3 is used; code
  // 0 is given a length too so the distance code is complete), code lengths (7 bits).
  std::array<std::uint8_t, kLitLenSymbols> litlen_len{};
  HuffmanLengths(freq.data(), kLitLenSymbols, 15, litlen_len.data());
  std::array<Code, kLitLenSymbols> litlen{};
  CanonicalCodes(litlen_len.data(), kLitLenSymbols, litlen.data());
  const std::uint8_t dist_len[3] = {1, 0, 1};
  Code dist[3];
  CanonicalCodes(dist_len, 3, dist);
  int hlit = kLitLenSymbols;
  while (hlit > 257 && litlen_len[hlit - 1] == 0) --hlit;
  std::vector<std::uint8_t> all(litlen_len.begin(), litlen_len.begin() + hlit);
  all.insert(all.end(), dist_len, dist_len + 3);
  const std::vector<ClToken> cl = RunLengthCodeLengths(all);
  std::array<std::uint32_t, kCodeLengthSymbols> cl_freq{};
  for (const ClToken& t : cl) ++cl_freq[t.symbol];
  std::array<std::uint8_t, kCodeLengthSymbols> cl_len{};
  HuffmanLengths(cl_freq.data(), kCodeLengthSymbols, 7, cl_len.data());
  std::array<Code, kCodeLengthSymbols> cl_code{};
  CanonicalCodes(cl_len.data(), kCodeLengthSymbols, cl_code.data());
  int hclen = kCodeLengthSymbols;
  while (hclen > 4 && cl_len[kCodeLengthOrder[hclen - 1]] == 0) --hclen;

  // Each match as one code: its length code, the length's extra bits and the distance code
  // (at most 15 + 5 + 1 bits), the bits the three would put one after the other.
  std::array<Code, kMaxMatch + 1> match{};
  for (std::size_t L = kMinMatch; L <= kMaxMatch; ++L) {
    const int k = length_index[L];
    const Code& lc = litlen[static_cast<std::size_t>(257 + k)];
    const std::uint32_t extra = static_cast<std::uint32_t>(static_cast<int>(L) - kLengthBase[k]);
    match[L] = {lc.bits | (extra << lc.len) | (dist[2].bits << (lc.len + kLengthExtra[k])),
                lc.len + kLengthExtra[k] + dist[2].len};
  }

  // Pass 2: the zlib header, one final dynamic block, the Adler-32. Bound: 2 header bytes,
  // the block header (< 300 bytes: 17 + 19 × 3 bits and at most 289 code-length tokens of
  // at most 7 + 7 bits), at most 21 bits per token and the end code, 4 bytes of slack for
  // the writer's 32-bit stores.
  const std::size_t start = out.size();
  out.resize(start + 2 + 600 + (tokens.size() * 21 + 15 + 7) / 8 + 8);
  out[start] = 0x78;      // CMF: deflate, 32 K window
  out[start + 1] = 0x01;  // FLG: fastest, no dictionary; (0x78 << 8 | 0x01) % 31 == 0
  BitWriter w(out.data() + start + 2);
  w.Put(0x1u | (0x2u << 1), 3);  // BFINAL = 1, BTYPE = 10 (dynamic Huffman)
  w.Put(static_cast<std::uint32_t>(hlit - 257), 5);
  w.Put(3 - 1, 5);  // HDIST: distance codes 0..2
  w.Put(static_cast<std::uint32_t>(hclen - 4), 4);
  for (int k = 0; k < hclen; ++k) w.Put(cl_len[kCodeLengthOrder[k]], 3);
  for (const ClToken& t : cl) {
    w.Put(cl_code[t.symbol]);
    if (t.extra_bits) w.Put(t.extra, t.extra_bits);
  }
  for (const std::uint16_t t : tokens) w.Put(t < 256 ? litlen[t] : match[static_cast<std::size_t>(t - 256)]);
  w.Put(litlen[256]);
  out.resize(static_cast<std::size_t>(w.Flush() - out.data()));
  const std::uint32_t adler = libdeflate_adler32(1, data, n);
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(adler >> s));
}

}  // namespace fasp::render::internal

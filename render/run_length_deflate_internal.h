// A fast zlib stream (RFC 1950/1951) for PNG frames: one deflate block with
// dynamic Huffman codes (RFC 1951 §3.2.7) built from the block's own symbol counts, whose
// only matches repeat the byte three back — one RGB pixel, so a flat run of colour, and
// after PNG's "up" filter the zero runs of rows equal to the row above. Plots are mostly flat, so this finds
// most of what a general matcher finds at a fraction of the cost (bench/render_bench.cpp, BM_PngEncode).
// Deterministic (no state beyond the input). No paper equations.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fasp::render::internal {

/// Appends the zlib stream (header, deflate data, Adler-32) of data[0, n) to out.
void AppendRunLengthZlib(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out);

}  // namespace fasp::render::internal

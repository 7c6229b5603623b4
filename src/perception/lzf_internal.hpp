#pragma once
// LZF, the byte-oriented LZ77 variant PCD's binary_compressed encoding uses (liblzf's format; this
// is an independent implementation from the format description, no liblzf code).
//
// A stream is a sequence of runs, each introduced by a control byte c:
// - c < 32: a literal run; the next c + 1 bytes are copied verbatim (1 to 32 bytes).
// - c >= 32: a back reference; len = c >> 5 (1 to 6, or 7 meaning "7 + the next byte"), then one
//   byte low; the run copies len + 2 bytes starting (((c & 31) << 8) | low) + 1 bytes back in the
//   output (3 to 264 bytes, at most 8192 back). Overlapping copies repeat bytes, as in LZ77.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace apple::perception::lzf {

/// Compresses `input`. Never fails: an incompressible input grows by one byte per 32 literals.
[[nodiscard]] std::vector<std::uint8_t> compress(std::span<const std::uint8_t> input);

/// Decompresses `input` into exactly `output_size` bytes; std::nullopt when the stream is corrupt
/// (a reference before the start, a run past the end) or decodes to a different size.
[[nodiscard]] std::optional<std::vector<std::uint8_t>> decompress(
    std::span<const std::uint8_t> input, std::size_t output_size);

}  // namespace apple::perception::lzf

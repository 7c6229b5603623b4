#include <algorithm>
#include <array>
#include <cstring>

#include "lzf_internal.hpp"

namespace apple::perception::lzf {
namespace {

constexpr std::size_t kMaxLiteral = 32;
constexpr std::size_t kMaxOffset = 8192;          // distance back, 1-based
constexpr std::size_t kMaxMatch = 7 + 255 + 2;    // bytes copied by one reference
constexpr int kHashBits = 14;

std::uint32_t hash3(const std::uint8_t* p) {
  const std::uint32_t v = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  return (v * 2654435761u) >> (32 - kHashBits);
}

}  // namespace

std::vector<std::uint8_t> compress(std::span<const std::uint8_t> input) {
  std::vector<std::uint8_t> out;
  out.reserve(input.size() + input.size() / kMaxLiteral + 16);
  std::vector<std::int64_t> table(std::size_t{1} << kHashBits, -1);  // last position of a hash

  const std::size_t n = input.size();
  std::size_t literal_start = 0;  // first byte of the pending literal run
  auto flush_literals = [&](std::size_t end) {
    while (literal_start < end) {
      const std::size_t count = std::min(kMaxLiteral, end - literal_start);
      out.push_back(static_cast<std::uint8_t>(count - 1));
      out.insert(out.end(), input.begin() + static_cast<std::ptrdiff_t>(literal_start),
                 input.begin() + static_cast<std::ptrdiff_t>(literal_start + count));
      literal_start += count;
    }
  };

  std::size_t i = 0;
  while (i + 2 < n) {
    const std::uint32_t h = hash3(&input[i]);
    const std::int64_t candidate = table[h];
    table[h] = static_cast<std::int64_t>(i);
    if (candidate >= 0) {
      const auto ref = static_cast<std::size_t>(candidate);
      const std::size_t distance = i - ref;
      if (distance <= kMaxOffset && input[ref] == input[i] && input[ref + 1] == input[i + 1] &&
          input[ref + 2] == input[i + 2]) {
        std::size_t length = 3;
        const std::size_t max_length = std::min(kMaxMatch, n - i);
        while (length < max_length && input[ref + length] == input[i + length]) ++length;
        flush_literals(i);
        const std::size_t offset = distance - 1;
        const std::size_t len_code = length - 2;
        const auto high = static_cast<std::uint8_t>(offset >> 8);
        if (len_code < 7) {
          out.push_back(static_cast<std::uint8_t>((len_code << 5) | high));
        } else {
          out.push_back(static_cast<std::uint8_t>((7u << 5) | high));
          out.push_back(static_cast<std::uint8_t>(len_code - 7));
        }
        out.push_back(static_cast<std::uint8_t>(offset & 0xff));
        // Index the positions inside the match so later data can refer to them.
        for (std::size_t k = i + 1; k < i + length && k + 2 < n; ++k) {
          table[hash3(&input[k])] = static_cast<std::int64_t>(k);
        }
        i += length;
        literal_start = i;
        continue;
      }
    }
    ++i;
  }
  flush_literals(n);
  return out;
}

std::optional<std::vector<std::uint8_t>> decompress(std::span<const std::uint8_t> input,
                                                    std::size_t output_size) {
  std::vector<std::uint8_t> out(output_size);
  std::size_t in = 0;
  std::size_t pos = 0;
  while (in < input.size()) {
    const std::size_t control = input[in++];
    if (control < 32) {
      const std::size_t count = control + 1;
      if (in + count > input.size() || pos + count > output_size) return std::nullopt;
      std::memcpy(out.data() + pos, input.data() + in, count);
      in += count;
      pos += count;
      continue;
    }
    std::size_t length = control >> 5;
    if (length == 7) {
      if (in >= input.size()) return std::nullopt;
      length += input[in++];
    }
    length += 2;
    if (in >= input.size()) return std::nullopt;
    const std::size_t distance = (((control & 31u) << 8) | input[in++]) + 1;
    if (distance > pos || pos + length > output_size) return std::nullopt;
    for (std::size_t k = 0; k < length; ++k, ++pos) out[pos] = out[pos - distance];
  }
  if (pos != output_size) return std::nullopt;
  return out;
}

}  // namespace apple::perception::lzf

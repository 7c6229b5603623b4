#pragma once
// PCD files (PCL's Point Cloud Data format, v0.7), read and written in the three encodings PCL
// writes: ascii, binary (point-major records) and binary_compressed (field-major arrays, LZF).
//
// Read: fields x y z are required; rgb / rgba (U, I or F of size 4, PCL's packed colour),
// intensity, normal_x normal_y normal_z are kept; any other field (curvature, label, padding "_",
// multi-count descriptors) is skipped. HEIGHT > 1 makes the cloud organized.
// Write: x y z, then rgb (F 4, as PCL's PointXYZRGB), intensity and normals when the cloud has them.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "apple/core/point_cloud.hpp"

namespace apple::perception {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// A malformed PCD file: the message names the source and the header field or the data part
/// that is wrong, e.g. "scan.pcd: header field 'SIZE': 3 values for 4 FIELDS". Derives from
/// std::invalid_argument because it is bad input.
class PcdError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Parses PCD bytes; `source_name` stands in for the file name in messages. Throws PcdError.
[[nodiscard]] PointCloud parse_pcd(std::string_view bytes, std::string_view source_name);
/// Reads a PCD file. Throws PcdError (also for a missing or unreadable file).
[[nodiscard]] PointCloud read_pcd(const std::filesystem::path& path);

/// The PCD bytes of `cloud` (validated first; std::invalid_argument when its fields disagree).
[[nodiscard]] std::string encode_pcd(const PointCloud& cloud, PcdEncoding encoding);
/// Writes `cloud` to `path`; throws PcdError when the file cannot be written.
void write_pcd(const std::filesystem::path& path, const PointCloud& cloud, PcdEncoding encoding);

}  // namespace apple::perception

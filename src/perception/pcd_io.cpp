#include "apple/perception/pcd_io.hpp"

#include <fmt/core.h>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "lzf_internal.hpp"

namespace apple::perception {
namespace {

// Which member of PointCloud a PCD field lands in.
enum class Target { kSkip, kX, kY, kZ, kRgb, kIntensity, kNormalX, kNormalY, kNormalZ };

struct Field {
  std::string name;
  int size = 0;     // bytes per element
  char type = 'F';  // I, U or F
  int count = 1;    // elements
  Target target = Target::kSkip;
  std::size_t offset = 0;  // byte offset inside a point-major record
};

struct Header {
  std::vector<Field> fields;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::size_t points = 0;
  PcdEncoding encoding = PcdEncoding::kAscii;
  std::size_t record_size = 0;  // bytes per point, all fields
};

[[noreturn]] void fail(std::string_view source, std::string_view what) {
  throw PcdError(fmt::format("{}: {}", source, what));
}

Target target_of(std::string_view name) {
  if (name == "x") return Target::kX;
  if (name == "y") return Target::kY;
  if (name == "z") return Target::kZ;
  if (name == "rgb" || name == "rgba") return Target::kRgb;
  if (name == "intensity") return Target::kIntensity;
  if (name == "normal_x") return Target::kNormalX;
  if (name == "normal_y") return Target::kNormalY;
  if (name == "normal_z") return Target::kNormalZ;
  return Target::kSkip;
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

template <typename T>
std::optional<T> parse_number(std::string_view word) {
  T value{};
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (ec != std::errc() || ptr != word.data() + word.size()) return std::nullopt;
  return value;
}

std::optional<double> parse_double(std::string_view word) {
  if (auto v = parse_number<double>(word)) return v;
  // from_chars does not take a leading '+'; PCL writes "nan" which it does take.
  if (!word.empty() && word.front() == '+') return parse_number<double>(word.substr(1));
  return std::nullopt;
}

std::uint64_t parse_count(std::string_view source, std::string_view key, std::string_view word) {
  const auto value = parse_number<std::uint64_t>(word);
  if (!value) fail(source, fmt::format("header field '{}': '{}' is not a non-negative integer", key, word));
  return *value;
}

// Parses the header; `data_start` receives the offset of the first data byte.
Header parse_header(std::string_view bytes, std::string_view source, std::size_t& data_start) {
  Header header;
  std::vector<std::string_view> sizes, types, counts;
  bool have_fields = false, have_width = false, have_height = false, have_points = false;
  std::size_t pos = 0;
  while (true) {
    if (pos >= bytes.size()) fail(source, "header ends before the DATA line");
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    const std::string_view line = bytes.substr(pos, end - pos);
    pos = std::min(bytes.size(), end + 1);
    const auto words = split_words(line);
    if (words.empty() || words[0].front() == '#') continue;
    const std::string_view key = words[0];
    const std::vector<std::string_view> values(words.begin() + 1, words.end());
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      for (auto v : values) header.fields.push_back({.name = std::string(v)});
      have_fields = true;
    } else if (key == "SIZE") {
      sizes = values;
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      counts = values;
    } else if (key == "WIDTH") {
      if (values.size() != 1) fail(source, "header field 'WIDTH': expected one value");
      const auto w = parse_count(source, key, values[0]);
      if (w > std::numeric_limits<std::uint32_t>::max()) fail(source, "header field 'WIDTH': too large");
      header.width = static_cast<std::uint32_t>(w);
      have_width = true;
    } else if (key == "HEIGHT") {
      if (values.size() != 1) fail(source, "header field 'HEIGHT': expected one value");
      const auto h = parse_count(source, key, values[0]);
      if (h > std::numeric_limits<std::uint32_t>::max()) fail(source, "header field 'HEIGHT': too large");
      header.height = static_cast<std::uint32_t>(h);
      have_height = true;
    } else if (key == "POINTS") {
      if (values.size() != 1) fail(source, "header field 'POINTS': expected one value");
      header.points = parse_count(source, key, values[0]);
      have_points = true;
    } else if (key == "DATA") {
      if (values.size() != 1) fail(source, "header field 'DATA': expected one value");
      if (values[0] == "ascii") {
        header.encoding = PcdEncoding::kAscii;
      } else if (values[0] == "binary") {
        header.encoding = PcdEncoding::kBinary;
      } else if (values[0] == "binary_compressed") {
        header.encoding = PcdEncoding::kBinaryCompressed;
      } else {
        fail(source, fmt::format("header field 'DATA': unknown encoding '{}' (expected ascii, "
                                 "binary or binary_compressed)", values[0]));
      }
      break;
    } else {
      fail(source, fmt::format("unknown header field '{}'", key));
    }
  }
  data_start = pos;

  if (!have_fields) fail(source, "header field 'FIELDS' is missing");
  const std::size_t nf = header.fields.size();
  if (sizes.size() != nf) fail(source, fmt::format("header field 'SIZE': {} values for {} FIELDS", sizes.size(), nf));
  if (types.size() != nf) fail(source, fmt::format("header field 'TYPE': {} values for {} FIELDS", types.size(), nf));
  if (!counts.empty() && counts.size() != nf) {
    fail(source, fmt::format("header field 'COUNT': {} values for {} FIELDS", counts.size(), nf));
  }
  if (!have_width) fail(source, "header field 'WIDTH' is missing");
  if (!have_height) header.height = 1;
  const std::size_t expected_points = std::size_t{header.width} * header.height;
  if (!have_points) header.points = expected_points;
  if (header.points != expected_points) {
    fail(source, fmt::format("header field 'POINTS': {} disagrees with WIDTH x HEIGHT = {} x {}",
                             header.points, header.width, header.height));
  }

  std::size_t offset = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    Field& field = header.fields[f];
    const auto size = parse_number<int>(sizes[f]);
    if (!size || (*size != 1 && *size != 2 && *size != 4 && *size != 8)) {
      fail(source, fmt::format("header field 'SIZE': field '{}' has size '{}' (expected 1, 2, 4 or 8)",
                               field.name, sizes[f]));
    }
    field.size = *size;
    if (types[f].size() != 1 || std::string_view("IUF").find(types[f][0]) == std::string_view::npos) {
      fail(source, fmt::format("header field 'TYPE': field '{}' has unknown type '{}' (expected I, U or F)",
                               field.name, types[f]));
    }
    field.type = types[f][0];
    if (field.type == 'F' && field.size != 4 && field.size != 8) {
      fail(source, fmt::format("header field 'SIZE': float field '{}' has size {} (expected 4 or 8)",
                               field.name, field.size));
    }
    if (!counts.empty()) {
      const auto count = parse_number<int>(counts[f]);
      if (!count || *count < 1) {
        fail(source, fmt::format("header field 'COUNT': field '{}' has count '{}'", field.name, counts[f]));
      }
      field.count = *count;
    }
    field.target = target_of(field.name);
    if (field.target != Target::kSkip && field.count != 1) {
      fail(source, fmt::format("header field 'COUNT': field '{}' must have count 1, has {}",
                               field.name, field.count));
    }
    if (field.target == Target::kRgb && field.size != 4) {
      fail(source, fmt::format("header field 'SIZE': field '{}' must have size 4, has {}",
                               field.name, field.size));
    }
    field.offset = offset;
    offset += static_cast<std::size_t>(field.size) * static_cast<std::size_t>(field.count);
  }
  header.record_size = offset;
  for (auto required : {Target::kX, Target::kY, Target::kZ}) {
    bool found = false;
    for (const auto& field : header.fields) found = found || field.target == required;
    if (!found) fail(source, "header field 'FIELDS': x, y and z are required");
  }
  return header;
}

// Reads one element of `field` from raw bytes as a double (or the raw bits for rgb).
double read_element(const Field& field, const std::uint8_t* p) {
  switch (field.type) {
    case 'F':
      if (field.size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
    case 'U': {
      std::uint64_t v = 0;
      std::memcpy(&v, p, static_cast<std::size_t>(field.size));  // little-endian host
      return static_cast<double>(v);
    }
    default: {
      std::int64_t v = 0;
      std::memcpy(&v, p, static_cast<std::size_t>(field.size));
      const int shift = 64 - 8 * field.size;
      return static_cast<double>((v << shift) >> shift);  // sign-extend
    }
  }
}

std::uint32_t read_rgb_bits(const std::uint8_t* p) {
  std::uint32_t bits;
  std::memcpy(&bits, p, 4);
  return bits;
}

PointCloud make_cloud(const Header& header) {
  PointCloud cloud;
  cloud.width = header.width;
  cloud.height = header.height;
  cloud.organized = header.height > 1;
  const std::size_t n = header.points;
  cloud.x.resize(n);
  cloud.y.resize(n);
  cloud.z.resize(n);
  bool normals = false;
  for (const auto& field : header.fields) {
    if (field.target == Target::kRgb) cloud.rgb.resize(n);
    if (field.target == Target::kIntensity) cloud.intensity.resize(n);
    normals = normals || field.target == Target::kNormalX || field.target == Target::kNormalY ||
              field.target == Target::kNormalZ;
  }
  if (normals) {
    cloud.normal_x.assign(n, 0.0f);
    cloud.normal_y.assign(n, 0.0f);
    cloud.normal_z.assign(n, 0.0f);
  }
  return cloud;
}

void store(PointCloud& cloud, Target target, std::size_t i, double value) {
  const auto v = static_cast<float>(value);
  switch (target) {
    case Target::kX: cloud.x[i] = v; break;
    case Target::kY: cloud.y[i] = v; break;
    case Target::kZ: cloud.z[i] = v; break;
    case Target::kIntensity: cloud.intensity[i] = v; break;
    case Target::kNormalX: cloud.normal_x[i] = v; break;
    case Target::kNormalY: cloud.normal_y[i] = v; break;
    case Target::kNormalZ: cloud.normal_z[i] = v; break;
    case Target::kRgb:
    case Target::kSkip: break;
  }
}

void read_ascii(std::string_view data, const Header& header, std::string_view source, PointCloud& cloud) {
  std::size_t values_per_point = 0;
  for (const auto& field : header.fields) values_per_point += static_cast<std::size_t>(field.count);
  std::size_t pos = 0;
  std::size_t point = 0;
  std::size_t line_number = 0;
  while (point < header.points) {
    if (pos >= data.size()) {
      fail(source, fmt::format("DATA ascii: {} points for header field 'POINTS' {}", point, header.points));
    }
    std::size_t end = data.find('\n', pos);
    if (end == std::string_view::npos) end = data.size();
    const auto words = split_words(data.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (words.empty()) continue;
    if (words.size() != values_per_point) {
      fail(source, fmt::format("DATA ascii: point {} has {} values, header fields say {}", point,
                               words.size(), values_per_point));
    }
    std::size_t w = 0;
    for (const auto& field : header.fields) {
      for (int c = 0; c < field.count; ++c, ++w) {
        if (field.target == Target::kSkip) continue;
        if (field.target == Target::kRgb) {
          // PCL writes a packed colour either as an integer or as the float with the same bits.
          if (auto u = parse_number<std::uint32_t>(words[w])) {
            cloud.rgb[point] = *u;
          } else if (auto f = parse_double(words[w])) {
            cloud.rgb[point] = std::bit_cast<std::uint32_t>(static_cast<float>(*f));
          } else {
            fail(source, fmt::format("DATA ascii: point {} field '{}': '{}' is not a number", point, field.name, words[w]));
          }
          continue;
        }
        const auto value = parse_double(words[w]);
        if (!value) {
          fail(source, fmt::format("DATA ascii: point {} field '{}': '{}' is not a number", point,
                                   field.name, words[w]));
        }
        store(cloud, field.target, point, *value);
      }
    }
    ++point;
  }
  for (; pos < data.size(); ++pos) {
    const char c = data[pos];
    if (c != ' ' && c != '\n' && c != '\r' && c != '\t') {
      fail(source, fmt::format("DATA ascii: more data than header field 'POINTS' {}", header.points));
    }
  }
}

void read_binary(std::string_view data, const Header& header, std::string_view source, PointCloud& cloud) {
  const std::size_t needed = header.points * header.record_size;
  if (data.size() < needed) {
    fail(source, fmt::format("DATA binary: {} bytes, header field 'POINTS' {} x {} bytes per point "
                             "needs {} (truncated file)", data.size(), header.points,
                             header.record_size, needed));
  }
  const auto* base = reinterpret_cast<const std::uint8_t*>(data.data());
  for (const auto& field : header.fields) {
    if (field.target == Target::kSkip) continue;
    for (std::size_t i = 0; i < header.points; ++i) {
      const std::uint8_t* p = base + i * header.record_size + field.offset;
      if (field.target == Target::kRgb) {
        cloud.rgb[i] = read_rgb_bits(p);
      } else {
        store(cloud, field.target, i, read_element(field, p));
      }
    }
  }
}

std::uint32_t read_u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

void read_compressed(std::string_view data, const Header& header, std::string_view source, PointCloud& cloud) {
  if (data.size() < 8) fail(source, "DATA binary_compressed: the two size words are missing (truncated file)");
  const auto* base = reinterpret_cast<const std::uint8_t*>(data.data());
  const std::size_t compressed_size = read_u32(base);
  const std::size_t uncompressed_size = read_u32(base + 4);
  const std::size_t needed = header.points * header.record_size;
  if (uncompressed_size != needed) {
    fail(source, fmt::format("DATA binary_compressed: uncompressed size {} disagrees with header "
                             "field 'POINTS' {} x {} bytes per point = {}", uncompressed_size,
                             header.points, header.record_size, needed));
  }
  if (data.size() - 8 < compressed_size) {
    fail(source, fmt::format("DATA binary_compressed: {} compressed bytes announced, {} present "
                             "(truncated file)", compressed_size, data.size() - 8));
  }
  std::vector<std::uint8_t> raw;
  if (needed > 0) {
    auto decoded = lzf::decompress({base + 8, compressed_size}, needed);
    if (!decoded) fail(source, "DATA binary_compressed: corrupt LZF stream");
    raw = std::move(*decoded);
  }
  // Field-major: all values of the first field, then all of the second, ...
  std::size_t field_start = 0;
  for (const auto& field : header.fields) {
    const std::size_t element_bytes = static_cast<std::size_t>(field.size) * static_cast<std::size_t>(field.count);
    if (field.target != Target::kSkip) {
      for (std::size_t i = 0; i < header.points; ++i) {
        const std::uint8_t* p = raw.data() + field_start + i * element_bytes;
        if (field.target == Target::kRgb) {
          cloud.rgb[i] = read_rgb_bits(p);
        } else {
          store(cloud, field.target, i, read_element(field, p));
        }
      }
    }
    field_start += element_bytes * header.points;
  }
}

// The float columns written for a cloud, in file order.
struct Column {
  const char* name;
  const std::vector<float>* values;  // nullptr for rgb
};

std::vector<Column> columns_of(const PointCloud& cloud) {
  std::vector<Column> columns{{"x", &cloud.x}, {"y", &cloud.y}, {"z", &cloud.z}};
  if (cloud.has_rgb()) columns.push_back({"rgb", nullptr});
  if (cloud.has_intensity()) columns.push_back({"intensity", &cloud.intensity});
  if (cloud.has_normals()) {
    columns.push_back({"normal_x", &cloud.normal_x});
    columns.push_back({"normal_y", &cloud.normal_y});
    columns.push_back({"normal_z", &cloud.normal_z});
  }
  return columns;
}

std::array<std::uint8_t, 4> column_bytes(const PointCloud& cloud, const Column& column, std::size_t i) {
  std::array<std::uint8_t, 4> bytes;
  if (column.values == nullptr) {
    std::memcpy(bytes.data(), &cloud.rgb[i], 4);
  } else {
    std::memcpy(bytes.data(), &(*column.values)[i], 4);
  }
  return bytes;
}

}  // namespace

PointCloud parse_pcd(std::string_view bytes, std::string_view source_name) {
  std::size_t data_start = 0;
  const Header header = parse_header(bytes, source_name, data_start);
  PointCloud cloud = make_cloud(header);
  const std::string_view data = bytes.substr(data_start);
  switch (header.encoding) {
    case PcdEncoding::kAscii: read_ascii(data, header, source_name, cloud); break;
    case PcdEncoding::kBinary: read_binary(data, header, source_name, cloud); break;
    case PcdEncoding::kBinaryCompressed: read_compressed(data, header, source_name, cloud); break;
  }
  return cloud;
}

PointCloud read_pcd(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw PcdError(fmt::format("{}: cannot open the file", path.string()));
  std::ostringstream content;
  content << file.rdbuf();
  return parse_pcd(content.str(), path.string());
}

std::string encode_pcd(const PointCloud& cloud, PcdEncoding encoding) {
  cloud.validate();
  const auto columns = columns_of(cloud);
  const std::size_t n = cloud.size();
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& c : columns) out += fmt::format(" {}", c.name);
  out += "\nSIZE";
  for (std::size_t i = 0; i < columns.size(); ++i) out += " 4";
  out += "\nTYPE";
  for (std::size_t i = 0; i < columns.size(); ++i) out += " F";
  out += "\nCOUNT";
  for (std::size_t i = 0; i < columns.size(); ++i) out += " 1";
  out += fmt::format("\nWIDTH {}\nHEIGHT {}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA {}\n",
                     cloud.width, cloud.height, n,
                     encoding == PcdEncoding::kAscii    ? "ascii"
                     : encoding == PcdEncoding::kBinary ? "binary"
                                                        : "binary_compressed");
  if (encoding == PcdEncoding::kAscii) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        if (c > 0) out += ' ';
        if (columns[c].values == nullptr) {
          // The float with the colour's bits, as PCL writes it; %.9g keeps every bit.
          out += fmt::format("{:.9g}", std::bit_cast<float>(cloud.rgb[i]));
        } else {
          const float v = (*columns[c].values)[i];
          out += std::isnan(v) ? std::string("nan") : fmt::format("{}", v);  // shortest round trip
        }
      }
      out += '\n';
    }
    return out;
  }
  std::vector<std::uint8_t> raw(n * columns.size() * 4);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto bytes = column_bytes(cloud, columns[c], i);
      const std::size_t at = encoding == PcdEncoding::kBinary ? (i * columns.size() + c) * 4
                                                              : (c * n + i) * 4;
      std::memcpy(raw.data() + at, bytes.data(), 4);
    }
  }
  if (encoding == PcdEncoding::kBinary) {
    out.append(reinterpret_cast<const char*>(raw.data()), raw.size());
    return out;
  }
  const auto compressed = lzf::compress(raw);
  const auto compressed_size = static_cast<std::uint32_t>(compressed.size());
  const auto raw_size = static_cast<std::uint32_t>(raw.size());
  out.append(reinterpret_cast<const char*>(&compressed_size), 4);
  out.append(reinterpret_cast<const char*>(&raw_size), 4);
  out.append(reinterpret_cast<const char*>(compressed.data()), compressed.size());
  return out;
}

void write_pcd(const std::filesystem::path& path, const PointCloud& cloud, PcdEncoding encoding) {
  const std::string bytes = encode_pcd(cloud, encoding);
  std::ofstream file(path, std::ios::binary);
  if (!file) throw PcdError(fmt::format("{}: cannot open the file for writing", path.string()));
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!file) throw PcdError(fmt::format("{}: writing failed", path.string()));
}

}  // namespace apple::perception

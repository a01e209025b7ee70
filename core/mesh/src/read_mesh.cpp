#include "evbatch/mesh/read_mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <vector>

namespace evbatch::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

std::string lowercase_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext.front() == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// The CGAL readers reject "nan"/"inf" tokens as unparsable; look for them so the error says why.
bool text_mentions_non_finite(const std::string& path) {
  std::ifstream in(path);
  std::string token;
  while (in >> token) {
    std::string lower = token;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos) {
      return true;
    }
  }
  return false;
}

// Next whitespace-separated token of an OFF file, skipping '#' comments to the end of the line.
bool next_off_token(std::istream& in, std::string& token) {
  while (in >> token) {
    if (token[0] != '#') return true;
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return false;
}

// The number a stream extraction reads from the start of `token` ("8429x" -> 8429; saturates):
// what CGAL's header parsers take as a count. False without a leading digit.
bool leading_count(const std::string& token, std::uint64_t& value) {
  value = 0;
  std::size_t k = token.size() > 0 && token[0] == '+' ? 1 : 0;
  if (k >= token.size() || token[k] < '0' || token[k] > '9') return false;
  for (; k < token.size() && token[k] >= '0' && token[k] <= '9'; ++k) {
    const std::uint64_t digit = static_cast<std::uint64_t>(token[k] - '0');
    value = value > (std::numeric_limits<std::uint64_t>::max() - digit) / 10
                ? std::numeric_limits<std::uint64_t>::max()
                : value * 10 + digit;
  }
  return true;
}

bool parse_count(const std::string& token, std::uint64_t& value) {
  if (token.empty() || token.size() > 19) return false;
  value = 0;
  for (const char c : token) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

struct PlyProperty {
  bool list = false;
  std::uint64_t bytes = 4;       // scalar: its size; list: the size of its count
  std::uint64_t item_bytes = 0;  // list: the size of an item
  std::string type;              // scalar or count type name
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

std::uint64_t ply_scalar_bytes(const std::string& type, bool binary) {
  if (!binary) return 2;
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "double" || type == "float64") return 8;
  return 4;
}

// Walks a PLY file's records after the header and refuses a list whose declared item count does
// not fit in the rest of the file: a face of four billion corners must not make CGAL's reader
// reserve memory for them. Stops quietly at anything malformed (CGAL's reader reports it).
void check_ply_lists(const std::string& path, std::istream& in, std::uint64_t header_bytes,
                     std::uint64_t size, bool binary, bool big_endian,
                     const std::vector<PlyElement>& elements) {
  bool any_list = false;
  for (const PlyElement& e : elements) {
    for (const PlyProperty& p : e.properties) any_list |= p.list;
  }
  if (!any_list) return;
  auto refuse = [&](const PlyElement& e, std::uint64_t record, std::uint64_t count, std::uint64_t left) {
    throw MeshError(path, "element '" + e.name + "' record " + std::to_string(record) +
                              " declares a list of " + std::to_string(count) + " items, but only " +
                              std::to_string(left) + " bytes of the file are left");
  };
  if (!binary) {
    std::string token;
    for (const PlyElement& e : elements) {
      for (std::uint64_t r = 0; r < e.count; ++r) {
        for (const PlyProperty& p : e.properties) {
          if (!(in >> token)) return;
          if (!p.list) continue;
          std::uint64_t count = 0;
          if (!parse_count(token, count)) return;
          const std::streamoff at = in.tellg();
          const std::uint64_t left = at < 0 ? 0 : size - std::min<std::uint64_t>(size, at);
          if (count > left / 2) refuse(e, r, count, left);
          for (std::uint64_t k = 0; k < count; ++k) {
            if (!(in >> token)) return;
          }
        }
      }
    }
    return;
  }
  const std::streamoff start = in.tellg();
  std::uint64_t at = start >= 0 ? static_cast<std::uint64_t>(start) : header_bytes;
  auto read_unsigned = [&](std::uint64_t bytes, std::uint64_t* value) {
    unsigned char raw[8] = {0};
    if (bytes > 8 || !in.read(reinterpret_cast<char*>(raw), static_cast<std::streamsize>(bytes))) {
      return false;
    }
    std::uint64_t v = 0;
    for (std::uint64_t k = 0; k < bytes; ++k) {
      const unsigned char byte = big_endian ? raw[k] : raw[bytes - 1 - k];
      v = (v << 8) | byte;
    }
    *value = v;
    at += bytes;
    return true;
  };
  for (const PlyElement& e : elements) {
    for (std::uint64_t r = 0; r < e.count; ++r) {
      for (const PlyProperty& p : e.properties) {
        if (!p.list) {
          if (!in.seekg(static_cast<std::streamoff>(p.bytes), std::ios::cur)) return;
          at += p.bytes;
          continue;
        }
        std::uint64_t count = 0;
        if (!read_unsigned(p.bytes, &count)) return;
        // A signed count with its top bit set is negative.
        const bool is_signed = p.type == "char" || p.type == "int8" || p.type == "short" ||
                               p.type == "int16" || p.type == "int" || p.type == "int32";
        if (is_signed && (count >> (8 * p.bytes - 1)) != 0) {
          throw MeshError(path, "element '" + e.name + "' record " + std::to_string(r) +
                                    " declares a list of negative length");
        }
        const std::uint64_t left = size - std::min(size, at);
        if (p.item_bytes > 0 && count > left / p.item_bytes) refuse(e, r, count, left);
        if (!in.seekg(static_cast<std::streamoff>(count * p.item_bytes), std::ios::cur)) return;
        at += count * p.item_bytes;
      }
    }
  }
}

// The counts a file declares, checked against its size before CGAL's reader allocates for them:
// a 40-byte file must not make a reader reserve memory for two billion corners. Each vertex and
// each corner needs at least 2 bytes of text ("0 "), binary records at least their scalar sizes.
// Malformed headers are left to CGAL's reader, which reports them.
void check_declared_counts(const std::string& path, const std::string& ext, std::uint64_t size) {
  auto too_many = [&](const std::string& what, std::uint64_t count, std::uint64_t min_bytes) {
    throw MeshError(path, "declares " + std::to_string(count) + " " + what + ", which need at least " +
                              std::to_string(min_bytes) + " bytes, but the file has " +
                              std::to_string(size));
  };
  std::ifstream in(path, std::ios::binary);
  if (ext == "off") {
    std::string token;
    if (!next_off_token(in, token) || token.find("OFF") == std::string::npos) return;
    // CGAL's scanner takes what follows the keyword in the same word ("OFF-8") as the start of
    // the counts, where this check would see the next word: such a header is refused here.
    if (token.find("OFF") + 3 != token.size()) {
      throw MeshError(path, "header '" + token + "' is not an OFF keyword (text follows 'OFF')");
    }
    std::uint64_t counts[2] = {0, 0};
    std::string first;
    if (!next_off_token(in, first)) return;
    if (first.rfind("BINARY", 0) == 0) {
      // Binary OFF: three big-endian int32 counts after the header line, then records of at least
      // 12 bytes per vertex and 16 per face (a corner count and three indices).
      in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
      unsigned char raw[12];
      if (!in.read(reinterpret_cast<char*>(raw), sizeof raw)) return;
      std::int64_t binary_counts[2];
      for (int k = 0; k < 2; ++k) {
        const std::uint32_t u = (std::uint32_t{raw[4 * k]} << 24) | (std::uint32_t{raw[4 * k + 1]} << 16) |
                                (std::uint32_t{raw[4 * k + 2]} << 8) | std::uint32_t{raw[4 * k + 3]};
        binary_counts[k] = static_cast<std::int32_t>(u);
        if (binary_counts[k] < 0) {
          throw MeshError(path, std::string("declares a negative number of ") + (k == 0 ? "vertices" : "faces"));
        }
      }
      const std::uint64_t v = static_cast<std::uint64_t>(binary_counts[0]);
      const std::uint64_t f = static_cast<std::uint64_t>(binary_counts[1]);
      if (v > size / 12) too_many("vertices", v, v * 12);
      if (f > size / 16) too_many("faces", f, f * 16);
      if (v * 12 + f * 16 > size) too_many("vertices and faces", v + f, v * 12 + f * 16);
      return;
    }
    if (token.find('4') != std::string::npos || token.find('n') != std::string::npos) return;
    std::string second;
    if (!next_off_token(in, second)) return;
    for (const std::string* count : {&first, &second}) {
      if (!count->empty() && count->front() == '-') {
        throw MeshError(path, "declares a negative count (" + *count + ")");
      }
    }
    if (!leading_count(first, counts[0]) || !leading_count(second, counts[1])) return;
    const std::uint64_t vertices = counts[0], faces = counts[1];
    if (vertices > size / 6) too_many("vertices", vertices, vertices * 6);
    if (faces > size / 8) too_many("faces", faces, faces * 8);
    std::string rest_of_header;
    std::getline(in, rest_of_header);  // the edge count
    std::string line;
    for (std::uint64_t v = 0; v < vertices && std::getline(in, line);) {
      if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#') continue;
      ++v;
    }
    for (std::uint64_t f = 0; f < faces && next_off_token(in, token); ++f) {
      std::uint64_t corners = 0;
      // CGAL casts the count from a double: "-11" or "1e20" would be undefined behaviour there.
      if (!parse_count(token, corners)) {
        throw MeshError(path, "face " + std::to_string(f) + " has corner count '" + token +
                                  "', not a whole number");
      }
      const std::streamoff at = in.tellg();
      const std::uint64_t left = at < 0 ? 0 : size - static_cast<std::uint64_t>(at);
      if (corners > left / 2) {
        throw MeshError(path, "face " + std::to_string(f) + " declares " + std::to_string(corners) +
                                  " corners, but only " + std::to_string(left) +
                                  " bytes of the file are left");
      }
      // CGAL reads indices as doubles and casts them: "1e20", "-1" or "2.9" would give a wrong
      // face (or undefined behaviour) instead of an error.
      for (std::uint64_t k = 0; k < corners; ++k) {
        std::uint64_t index = 0;
        if (!next_off_token(in, token)) return;
        if (!parse_count(token, index) || index >= vertices) {
          throw MeshError(path, "face " + std::to_string(f) + " has vertex index '" + token +
                                    "', not a whole number from 0 to " + std::to_string(vertices > 0 ? vertices - 1 : 0));
        }
      }
      in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    }
  } else if (ext == "ply") {
    std::string line;
    if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return;
    bool binary = false;
    std::uint64_t header_bytes = line.size() + 1, need = 0;
    std::uint64_t element_count = 0, element_bytes = 0;
    bool in_element = false, header_ended = false, big_endian = false;
    std::string element_name;
    std::vector<PlyElement> elements;
    auto close_element = [&]() {
      // Every element takes at least a byte (a line in ASCII), also one without properties.
      element_bytes = std::max<std::uint64_t>(element_bytes, 1);
      if (element_count > 0 && element_count > (size - std::min(size, need)) / element_bytes) {
        too_many("elements", element_count, need + element_count * element_bytes);
      }
      need += element_count * element_bytes;
      element_count = element_bytes = 0;
    };
    auto scalar_bytes = [&](const std::string& type) -> std::uint64_t {
      if (!binary) return 2;
      if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
      if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
      if (type == "double" || type == "float64") return 8;
      return 4;
    };
    while (std::getline(in, line)) {
      header_bytes += line.size() + 1;
      std::istringstream fields(line);
      std::string word;
      fields >> word;
      if (word == "format") {
        std::string format;
        fields >> format;
        binary = format != "ascii";
        big_endian = format == "binary_big_endian";
      } else if (word == "element") {
        close_element();
        std::string name, count;
        fields >> name >> count;
        if (!count.empty() && count[0] == '-') {
          throw MeshError(path, "element '" + name + "' declares a negative count (" + count + ")");
        }
        if (!leading_count(count, element_count)) return;
        in_element = true;
        element_name = name;
        elements.push_back({name, element_count, {}});
      } else if (word == "property") {
        if (!in_element) throw MeshError(path, "a property comes before any element in the header");
        std::string type, count_type;
        fields >> type;
        std::string name;
        if (type != "list") fields >> name;
        // Vertex coordinates of an integer type crash CGAL's PLY reader: refuse them by name.
        if (element_name == "vertex" && (name == "x" || name == "y" || name == "z") &&
            type != "float" && type != "float32" && type != "double" && type != "float64") {
          throw MeshError(path, "vertex property " + name + " has type '" + type +
                                    "' (expected float or double)");
        }
        // A list needs at least its count; its items are not known before reading.
        PlyProperty property;
        if (type == "list") {
          std::string item_type;
          fields >> count_type >> item_type;
          property = {true, ply_scalar_bytes(count_type, true), ply_scalar_bytes(item_type, true),
                      count_type};
        } else {
          property = {false, ply_scalar_bytes(type, true), 0, type};
        }
        elements.back().properties.push_back(property);
        element_bytes += type == "list" ? scalar_bytes(count_type) : scalar_bytes(type);
      } else if (word == "end_header") {
        header_ended = true;
        break;
      }
    }
    close_element();  // also when the header never ends: its counts still have to fit
    if (header_ended) check_ply_lists(path, in, header_bytes, size, binary, big_endian, elements);
  } else if (ext == "stl") {
    // Binary STL: an 80-byte header, a 4-byte triangle count, 50 bytes per triangle.
    char header[84];
    if (!in.read(header, sizeof header)) return;
    if (std::string(header, 5) == "solid") return;  // ASCII STL (or a binary one that says so)
    std::uint32_t triangles = 0;
    std::memcpy(&triangles, header + 80, sizeof triangles);
    const std::uint64_t need = 84 + std::uint64_t{triangles} * 50;
    if (need > size) too_many("triangles", triangles, need);
  }
}

}  // namespace

TriangleMesh read_mesh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::exists(path, error)) throw MeshError(path, "file does not exist");
  if (fs::is_directory(path, error)) throw MeshError(path, "is a directory, not a mesh file");
  // A FIFO or a device would block the reader or never end.
  if (!fs::is_regular_file(path, error)) throw MeshError(path, "not a regular file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw MeshError(path, "cannot open file for reading");
  }
  const std::uint64_t size = fs::file_size(path, error);
  if (size == 0) throw MeshError(path, "empty file");

  const std::string ext = lowercase_extension(path);
  check_declared_counts(path, ext, size);
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  const auto params = CGAL::parameters::verbose(false);
  bool ok = false;
  if (ext == "off") {
    ok = CGAL::IO::read_OFF(path, points, polygons, params);
  } else if (ext == "obj") {
    ok = CGAL::IO::read_OBJ(path, points, polygons, params);
  } else if (ext == "ply") {
    ok = CGAL::IO::read_PLY(path, points, polygons, params);
  } else if (ext == "stl") {
    ok = CGAL::IO::read_STL(path, points, polygons, params);
  } else {
    throw MeshError(path,
                    "unknown mesh file extension '" + ext + "' (expected off, obj, ply or stl)");
  }
  if (!ok) {
    if (ext != "ply" && ext != "stl" && text_mentions_non_finite(path)) {
      throw MeshError(path, "NaN or infinite vertex coordinate");
    }
    throw MeshError(path, "cannot parse as " + ext +
                              " (malformed or truncated file, or a face index out of range)");
  }

  TriangleMesh mesh;
  mesh.vertices.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p(points[i].x(), points[i].y(), points[i].z());
    if (!p.allFinite()) {
      throw MeshError(path, "NaN or infinite coordinate at vertex " + std::to_string(i));
    }
    mesh.vertices.push_back(p);
  }
  if (mesh.vertices.empty()) throw MeshError(path, "no vertices");
  if (polygons.empty()) throw MeshError(path, "no faces");

  const std::size_t vertex_count = mesh.vertices.size();
  mesh.triangles.reserve(polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& polygon = polygons[f];
    if (polygon.size() < 3) {
      throw MeshError(path, "face " + std::to_string(f) + " has " + std::to_string(polygon.size()) +
                                " corners (at least 3 needed)");
    }
    for (std::size_t corner : polygon) {
      if (corner >= vertex_count) {
        throw MeshError(path, "face " + std::to_string(f) + " has vertex index " +
                                  std::to_string(corner) + " out of range (" +
                                  std::to_string(vertex_count) + " vertices)");
      }
    }
    // Fan triangulation from the first corner.
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      mesh.triangles.push_back({static_cast<int>(polygon[0]), static_cast<int>(polygon[k]),
                                static_cast<int>(polygon[k + 1])});
    }
  }
  return mesh;
}

}  // namespace evbatch::mesh

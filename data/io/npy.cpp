#include "data/io/npy.hpp"

#include <cstring>
#include <fstream>
#include <regex>
#include <vector>

#include "core/error.hpp"

namespace meshlm {
namespace {

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = (h & 0x8000u) << 16, exp = (h >> 10) & 0x1f, mant = h & 0x3ff;
  std::uint32_t bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal: normalise
      int e = -1;
      std::uint32_t m = mant;
      do {
        ++e;
        m <<= 1;
      } while ((m & 0x400) == 0);
      bits = sign | ((127 - 15 - e) << 23) | ((m & 0x3ff) << 13);
    }
  } else if (exp == 31) {
    bits = sign | 0x7f800000u | (mant << 13);
  } else {
    bits = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace

PointCloud read_npy_points(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  MESHLM_CHECK(in.good(), path << ": cannot open for reading");
  char magic[8];
  in.read(magic, 8);
  MESHLM_CHECK(in.good() && std::memcmp(magic, "\x93NUMPY", 6) == 0, path << ": not a .npy file");
  std::uint32_t header_len = 0;
  if (magic[6] == 1) {
    unsigned char b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    header_len = b[0] | (b[1] << 8);
  } else {
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  }
  MESHLM_CHECK(in.good() && header_len < (1u << 20), path << ": bad .npy header");
  std::string header(header_len, '\0');
  in.read(header.data(), header_len);
  MESHLM_CHECK(in.good(), path << ": truncated .npy header");
  std::smatch m;
  MESHLM_CHECK(std::regex_search(header, m, std::regex("'descr':\\s*'([<>|=]?)([fF])(\\d)'")),
               path << ": points must be float16, float32 or float64 (header: " << header << ")");
  MESHLM_CHECK(m[1] != ">", path << ": big-endian .npy files are not supported");
  const int width = std::stoi(m[3]);
  MESHLM_CHECK(width == 2 || width == 4 || width == 8, path << ": unsupported float width " << width);
  MESHLM_CHECK(header.find("'fortran_order': False") != std::string::npos, path << ": only C-order arrays are supported");
  MESHLM_CHECK(std::regex_search(header, m, std::regex("'shape':\\s*\\((\\d+),\\s*(\\d+)\\)")),
               path << ": expected a 2-D array of shape (P, 6)");
  const long rows = std::stol(m[1]), cols = std::stol(m[2]);
  MESHLM_CHECK(cols == 6 && rows > 0 && rows < (1L << 28), path << ": expected shape (P, 6), got (" << rows << ", " << cols << ")");
  std::vector<char> data(static_cast<std::size_t>(rows) * 6 * width);
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  MESHLM_CHECK(in.gcount() == static_cast<std::streamsize>(data.size()), path << ": truncated data (expected " << rows << " x 6 values)");
  PointCloud out(rows, 6);
  for (long i = 0; i < rows * 6; ++i) {
    float v;
    if (width == 2) {
      std::uint16_t h;
      std::memcpy(&h, data.data() + 2 * i, 2);
      v = half_to_float(h);
    } else if (width == 4) {
      std::memcpy(&v, data.data() + 4 * i, 4);
    } else {
      double d;
      std::memcpy(&d, data.data() + 8 * i, 8);
      v = static_cast<float>(d);
    }
    out(i / 6, i % 6) = v;
  }
  return out;
}

}  // namespace meshlm

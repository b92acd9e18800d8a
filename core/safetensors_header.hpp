// The header of a safetensors file, read and checked without torch: an
// 8-byte little-endian header size, a JSON object {name: {dtype, shape,
// data_offsets: [begin, end]}, "__metadata__": {...}}, then the tensor bytes
// (offsets relative to their start). Model files come from other people: a
// header that lies about sizes or offsets is an Error here, so that the
// reader only ever copies ranges that lie inside the file.
#pragma once

#include <cstdint>
#include <istream>
#include <map>
#include <string>
#include <vector>

namespace meshlm {

struct SafetensorsEntry {
  std::string dtype;                // "F32", "BF16", ...
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0, end = 0;  // within the data bytes; end - begin = elements x element size
};

struct SafetensorsHeader {
  std::map<std::string, SafetensorsEntry> tensors;
  std::map<std::string, std::string> metadata;
  std::uint64_t data_size = 0;  // bytes after the header
};

// Bytes per element of a safetensors dtype name, or 0 when unknown.
std::size_t safetensors_element_size(const std::string& dtype);

// Reads the size and header from `in` (positioned at the file's start) of a
// file of `file_size` bytes; leaves `in` at the first data byte. Throws Error
// naming `path` and the tensor.
SafetensorsHeader read_safetensors_header(std::istream& in, std::uint64_t file_size, const std::string& path);

}  // namespace meshlm

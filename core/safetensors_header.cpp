#include "core/safetensors_header.hpp"

#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace meshlm {

std::size_t safetensors_element_size(const std::string& dtype) {
  static const std::map<std::string, std::size_t> sizes = {{"F64", 8}, {"F32", 4}, {"F16", 2}, {"BF16", 2}, {"I64", 8},
                                                           {"I32", 4}, {"I16", 2}, {"I8", 1},  {"U8", 1},   {"BOOL", 1}};
  const auto it = sizes.find(dtype);
  return it == sizes.end() ? 0 : it->second;
}

SafetensorsHeader read_safetensors_header(std::istream& in, std::uint64_t file_size, const std::string& path) {
  MESHLM_CHECK(file_size >= 8, path << ": too short for a safetensors file");
  unsigned char size_bytes[8];
  in.read(reinterpret_cast<char*>(size_bytes), 8);
  MESHLM_CHECK(in.good(), path << ": cannot read the header size");
  std::uint64_t header_size = 0;
  for (int i = 7; i >= 0; --i) header_size = (header_size << 8) | size_bytes[i];
  MESHLM_CHECK(header_size <= file_size - 8 && header_size < (std::uint64_t{1} << 30),
               path << ": header size " << header_size << " does not fit in a file of " << file_size << " bytes");
  std::string text(header_size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(header_size));
  MESHLM_CHECK(in.good() || header_size == 0, path << ": cannot read the header");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    MESHLM_FAIL(path << ": header is not valid JSON: " << e.what());
  }
  MESHLM_CHECK(j.is_object(), path << ": header is not a JSON object");

  SafetensorsHeader out;
  out.data_size = file_size - 8 - header_size;
  for (const auto& [name, entry] : j.items()) {
    const std::string where = path + ": tensor '" + name + "'";
    if (name == "__metadata__") {
      MESHLM_CHECK(entry.is_object(), path << ": __metadata__ is not an object");
      for (const auto& [k, v] : entry.items()) out.metadata[k] = v.is_string() ? v.get<std::string>() : v.dump();
      continue;
    }
    MESHLM_CHECK(entry.is_object() && entry.contains("dtype") && entry["dtype"].is_string() && entry.contains("shape") &&
                     entry["shape"].is_array() && entry.contains("data_offsets") && entry["data_offsets"].is_array() &&
                     entry["data_offsets"].size() == 2,
                 where << ": needs dtype, shape and data_offsets [begin, end]");
    SafetensorsEntry e;
    e.dtype = entry["dtype"].get<std::string>();
    const std::size_t element = safetensors_element_size(e.dtype);
    MESHLM_CHECK(element > 0, where << ": unsupported dtype '" << e.dtype << "'");
    // Bounded so that elements x element size cannot overflow 64 bits.
    constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 40;
    std::uint64_t numel = 1;
    for (const auto& d : entry["shape"]) {
      MESHLM_CHECK(d.is_number_unsigned() || (d.is_number_integer() && d.get<std::int64_t>() >= 0), where << ": bad shape");
      const std::uint64_t n = d.get<std::uint64_t>();
      MESHLM_CHECK(n < kMaxElements && (n == 0 || numel <= kMaxElements / n), where << ": shape too large");
      numel *= n;
      e.shape.push_back(static_cast<std::int64_t>(n));
    }
    const auto& offsets = entry["data_offsets"];
    MESHLM_CHECK(offsets[0].is_number_unsigned() && offsets[1].is_number_unsigned(), where << ": bad data_offsets");
    e.begin = offsets[0].get<std::uint64_t>();
    e.end = offsets[1].get<std::uint64_t>();
    MESHLM_CHECK(e.begin <= e.end && e.end <= out.data_size,
                 where << ": data_offsets [" << e.begin << ", " << e.end << "] outside the " << out.data_size << " data bytes");
    const std::uint64_t bytes = numel * element;
    MESHLM_CHECK(e.end - e.begin == bytes, where << ": " << e.end - e.begin << " bytes for shape " << entry["shape"].dump()
                                                 << " of " << e.dtype << " (needs " << bytes << ")");
    out.tensors[name] = std::move(e);
  }
  return out;
}

}  // namespace meshlm

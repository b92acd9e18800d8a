#include "model/safetensors.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "data/error.hpp"

namespace meshlm {
namespace {

struct DtypeName {
  const char* name;
  torch::ScalarType type;
};
constexpr DtypeName kDtypes[] = {
    {"F64", torch::kFloat64}, {"F32", torch::kFloat32}, {"F16", torch::kFloat16}, {"BF16", torch::kBFloat16},
    {"I64", torch::kInt64},   {"I32", torch::kInt32},   {"I16", torch::kInt16},   {"I8", torch::kInt8},
    {"U8", torch::kUInt8},    {"BOOL", torch::kBool},
};

torch::ScalarType dtype_from_name(const std::string& name, const std::string& where) {
  for (const auto& d : kDtypes)
    if (name == d.name) return d.type;
  MESHLM_FAIL(where << ": unsupported dtype '" << name << "'");
}

const char* dtype_name(torch::ScalarType type) {
  for (const auto& d : kDtypes)
    if (type == d.type) return d.name;
  MESHLM_FAIL("safetensors: cannot store dtype " << type);
}

}  // namespace

SafetensorsFile read_safetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  MESHLM_CHECK(in.good(), path << ": cannot open for reading");
  std::error_code ec;
  const std::uint64_t file_size = std::filesystem::file_size(path, ec);
  MESHLM_CHECK(!ec && file_size >= 8, path << ": too short for a safetensors file");
  unsigned char size_bytes[8];
  in.read(reinterpret_cast<char*>(size_bytes), 8);
  std::uint64_t header_size = 0;
  for (int i = 7; i >= 0; --i) header_size = (header_size << 8) | size_bytes[i];
  MESHLM_CHECK(header_size <= file_size - 8 && header_size < (std::uint64_t{1} << 30),
               path << ": header size " << header_size << " does not fit in a file of " << file_size << " bytes");
  std::string header(header_size, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header_size));
  MESHLM_CHECK(in.good(), path << ": cannot read the header");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(header);
  } catch (const nlohmann::json::exception& e) {
    MESHLM_FAIL(path << ": header is not valid JSON: " << e.what());
  }
  MESHLM_CHECK(j.is_object(), path << ": header is not a JSON object");
  const std::uint64_t data_size = file_size - 8 - header_size;
  std::vector<char> data(data_size);
  in.read(data.data(), static_cast<std::streamsize>(data_size));
  MESHLM_CHECK(in.good() || data_size == 0, path << ": cannot read the tensor data");

  SafetensorsFile out;
  for (const auto& [name, entry] : j.items()) {
    const std::string where = path + ": tensor '" + name + "'";
    if (name == "__metadata__") {
      MESHLM_CHECK(entry.is_object(), path << ": __metadata__ is not an object");
      for (const auto& [k, v] : entry.items())
        out.metadata[k] = v.is_string() ? v.get<std::string>() : v.dump();
      continue;
    }
    MESHLM_CHECK(entry.is_object() && entry.contains("dtype") && entry["dtype"].is_string() && entry.contains("shape") &&
                     entry["shape"].is_array() && entry.contains("data_offsets") && entry["data_offsets"].is_array() &&
                     entry["data_offsets"].size() == 2,
                 where << ": needs dtype, shape and data_offsets [begin, end]");
    const torch::ScalarType type = dtype_from_name(entry["dtype"].get<std::string>(), where);
    std::vector<int64_t> shape;
    std::uint64_t numel = 1;
    for (const auto& d : entry["shape"]) {
      MESHLM_CHECK(d.is_number_unsigned() || (d.is_number_integer() && d.get<int64_t>() >= 0), where << ": bad shape");
      const std::uint64_t n = d.get<std::uint64_t>();
      MESHLM_CHECK(n < (std::uint64_t{1} << 40) && (n == 0 || numel <= (std::uint64_t{1} << 40) / n), where << ": shape too large");
      numel *= n;
      shape.push_back(static_cast<int64_t>(n));
    }
    const auto& offsets = entry["data_offsets"];
    MESHLM_CHECK(offsets[0].is_number_unsigned() && offsets[1].is_number_unsigned(), where << ": bad data_offsets");
    const std::uint64_t begin = offsets[0].get<std::uint64_t>(), end = offsets[1].get<std::uint64_t>();
    MESHLM_CHECK(begin <= end && end <= data_size,
                 where << ": data_offsets [" << begin << ", " << end << "] outside the " << data_size << " data bytes");
    const std::uint64_t bytes = numel * torch::elementSize(type);
    MESHLM_CHECK(end - begin == bytes, where << ": " << end - begin << " bytes for shape " << entry["shape"].dump()
                                              << " of " << entry["dtype"].get<std::string>() << " (needs " << bytes << ")");
    torch::Tensor t = torch::empty(shape, torch::TensorOptions().dtype(type));
    if (bytes > 0) std::memcpy(t.data_ptr(), data.data() + begin, bytes);
    out.tensors[name] = t;
  }
  return out;
}

void write_safetensors(const std::string& path, const std::map<std::string, torch::Tensor>& tensors,
                       const std::map<std::string, std::string>& metadata) {
  nlohmann::ordered_json header;
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::vector<torch::Tensor> contiguous;
  std::uint64_t offset = 0;
  for (const auto& [name, t] : tensors) {
    torch::Tensor c = t.detach().to(torch::kCPU).contiguous();
    const std::uint64_t bytes = static_cast<std::uint64_t>(c.numel()) * c.element_size();
    header[name] = {{"dtype", dtype_name(c.scalar_type())}, {"shape", c.sizes().vec()}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
    contiguous.push_back(c);
  }
  std::string text = header.dump();
  while ((text.size() + 8) % 8 != 0) text.push_back(' ');  // keep tensor data 8-byte aligned
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    MESHLM_CHECK(out.good(), path << ": cannot open for writing");
    unsigned char size_bytes[8];
    std::uint64_t n = text.size();
    for (int i = 0; i < 8; ++i, n >>= 8) size_bytes[i] = static_cast<unsigned char>(n & 0xff);
    out.write(reinterpret_cast<const char*>(size_bytes), 8);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    for (const auto& c : contiguous)
      out.write(static_cast<const char*>(c.data_ptr()), static_cast<std::streamsize>(c.numel() * c.element_size()));
    out.flush();
    MESHLM_CHECK(out.good(), path << ": write failed");
  }
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  MESHLM_CHECK(!ec, path << ": cannot rename temporary file: " << ec.message());
}

}  // namespace meshlm

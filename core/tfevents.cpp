#include "core/tfevents.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace meshlm {

namespace {

std::array<uint32_t, 256> crc_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;  // reflected Castagnoli polynomial
    t[i] = c;
  }
  return t;
}

// Protocol buffer wire format: a field's key is (number << 3) | wire type.
void put_varint(std::string* out, uint64_t v) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}
template <typename T>
void put_fixed(std::string* out, T v) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));  // little endian, as x86 stores it
  out->append(bytes, sizeof(T));
}
void put_bytes(std::string* out, int field, const std::string& bytes) {
  put_varint(out, static_cast<uint64_t>(field) << 3 | 2);
  put_varint(out, bytes.size());
  *out += bytes;
}

// Event fields: 1 wall_time (double), 2 step (int64), 3 file_version
// (string), 5 summary. Summary: 1 value (repeated). Value: 1 tag, 2
// simple_value (float).
std::string event_header(int64_t step, double wall_time) {
  std::string e;
  put_varint(&e, 1 << 3 | 1);
  put_fixed(&e, wall_time);
  put_varint(&e, 2 << 3 | 0);
  put_varint(&e, static_cast<uint64_t>(step));
  return e;
}

}  // namespace

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

uint32_t crc32c(const void* data, std::size_t size) {
  static const std::array<uint32_t, 256> table = crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

uint32_t masked_crc32c(const void* data, std::size_t size) {
  const uint32_t c = crc32c(data, size);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

EventFileWriter::EventFileWriter(const std::string& dir) {
  char host[256] = "localhost";
  gethostname(host, sizeof(host) - 1);
  const double now = wall_seconds();
  path_ = (std::filesystem::path(dir) / ("events.out.tfevents." + std::to_string(static_cast<long long>(now)) + "." + host))
              .string();
  out_.open(path_, std::ios::binary | std::ios::trunc);
  MESHLM_CHECK(out_.good(), path_ << ": cannot write the TensorBoard event file");
  std::string e = event_header(0, now);
  put_bytes(&e, 3, "brain.Event:2");
  write_record(e);
  out_.flush();
}

void EventFileWriter::scalars(int64_t step, const std::vector<std::pair<std::string, double>>& values, double wall_time) {
  std::string summary;
  for (const auto& [tag, value] : values) {
    std::string v;
    put_bytes(&v, 1, tag);
    put_varint(&v, 2 << 3 | 5);
    put_fixed(&v, static_cast<float>(value));
    put_bytes(&summary, 1, v);
  }
  std::string e = event_header(step, wall_time);
  put_bytes(&e, 5, summary);
  write_record(e);
}

void EventFileWriter::write_record(const std::string& payload) {
  std::string record;
  put_fixed(&record, static_cast<uint64_t>(payload.size()));
  put_fixed(&record, masked_crc32c(record.data(), 8));
  record += payload;
  put_fixed(&record, masked_crc32c(payload.data(), payload.size()));
  out_.write(record.data(), static_cast<std::streamsize>(record.size()));
  MESHLM_CHECK(out_.good(), path_ << ": writing the TensorBoard event file failed (disk full?)");
}

}  // namespace meshlm

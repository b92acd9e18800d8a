// TensorBoard's event files, written without TensorFlow: a record is the
// payload's length (uint64, little endian), the masked CRC32C of those 8
// bytes, the payload, and its masked CRC32C; the payload is an Event
// protocol buffer (wall_time, step, and a Summary of scalar values), encoded
// here by hand because its few fields do not justify a protobuf dependency.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace meshlm {

// CRC-32C (Castagnoli), and TensorFlow's mask of it for record framing.
uint32_t crc32c(const void* data, std::size_t size);
uint32_t masked_crc32c(const void* data, std::size_t size);

// Seconds since the epoch, as an Event's wall_time.
double wall_seconds();

class EventFileWriter {
 public:
  // Creates DIR/events.out.tfevents.<seconds>.<host> and writes the
  // file_version event TensorBoard looks for first.
  explicit EventFileWriter(const std::string& dir);
  // One event at `step` carrying every (tag, value) pair as a scalar.
  void scalars(int64_t step, const std::vector<std::pair<std::string, double>>& values, double wall_time);
  void flush() { out_.flush(); }
  const std::string& path() const { return path_; }

 private:
  void write_record(const std::string& payload);
  std::string path_;
  std::ofstream out_;
};

}  // namespace meshlm

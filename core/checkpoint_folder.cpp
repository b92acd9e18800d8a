#include "core/checkpoint_folder.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/fnv1a.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

std::uint64_t file_hash(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  Fnv1a h;
  char buf[1 << 16];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) h.add(buf, static_cast<std::size_t>(in.gcount()));
  return h.value();
}

}  // namespace

long checkpoint_step(const std::string& dir) {
  static const std::regex re("step_(\\d+)");
  std::smatch m;
  const std::string name = fs::path(dir).filename().string();
  return std::regex_match(name, m, re) ? std::stol(m[1]) : -1;
}

namespace {

// The run's complete checkpoints (a manifest written), newest first.
std::vector<std::string> complete_checkpoints(const std::string& run_dir) {
  const fs::path root = fs::path(run_dir) / "checkpoints";
  std::vector<std::pair<long, std::string>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const long s = checkpoint_step(e.path().string());
    if (s >= 0 && fs::exists(e.path() / "manifest.json")) found.emplace_back(s, e.path().string());
  }
  std::sort(found.rbegin(), found.rend());
  std::vector<std::string> out;
  for (auto& [step, dir] : found) out.push_back(std::move(dir));
  return out;
}

}  // namespace

std::string latest_checkpoint(const std::string& run_dir) {
  const std::vector<std::string> all = complete_checkpoints(run_dir);
  return all.empty() ? "" : all.front();
}

std::string newest_verified_checkpoint(const std::string& run_dir, std::vector<std::string>* refused) {
  for (const std::string& dir : complete_checkpoints(run_dir)) {
    try {
      verify_manifest(dir);
      return dir;
    } catch (const Error& e) {
      refused->push_back(e.what());
    }
  }
  return "";
}

std::uintmax_t folder_bytes(const std::string& dir) {
  std::uintmax_t bytes = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) bytes += e.file_size(ec);
  return bytes;
}

void write_manifest(const std::string& dir, const std::vector<std::string>& files) {
  const fs::path d(dir);
  nlohmann::json manifest;
  for (const auto& f : files) {
    fsync_path(d / f);
    manifest[f] = {{"size", fs::file_size(d / f)}, {"fnv1a64", file_hash(d / f)}};
  }
  write_file_atomically(d / "manifest.json", manifest.dump(2) + "\n");
}

void verify_manifest(const std::string& dir) {
  const fs::path d(dir);
  MESHLM_CHECK(fs::exists(d / "manifest.json"), dir << ": not a complete checkpoint (no manifest.json)");
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(std::ifstream(d / "manifest.json"));
  } catch (const nlohmann::json::exception& e) {
    MESHLM_FAIL(dir << ": corrupt manifest.json: " << e.what());
  }
  for (const auto& [file, entry] : manifest.items()) {
    const fs::path p = d / file;
    MESHLM_CHECK(fs::exists(p), dir << ": checkpoint file " << file << " is missing");
    MESHLM_CHECK(fs::file_size(p) == entry["size"].get<std::uintmax_t>(),
                 dir << ": " << file << " has " << fs::file_size(p) << " bytes, the manifest says " << entry["size"] << " (truncated?)");
    MESHLM_CHECK(file_hash(p) == entry["fnv1a64"].get<std::uint64_t>(), dir << ": " << file << " does not match its checksum (corrupt)");
  }
}

std::string resolve_model_file(const std::string& checkpoint) {
  const fs::path p(checkpoint);
  MESHLM_CHECK(fs::exists(p), checkpoint << ": no such checkpoint");
  if (fs::is_regular_file(p)) return checkpoint;
  if (fs::exists(p / "model.safetensors")) {
    if (fs::exists(p / "manifest.json")) verify_manifest(checkpoint);
    return (p / "model.safetensors").string();
  }
  const std::string latest = latest_checkpoint(checkpoint);
  MESHLM_CHECK(!latest.empty(), checkpoint << ": neither a model file, a checkpoint folder nor a run folder with checkpoints");
  verify_manifest(latest);
  return (fs::path(latest) / "model.safetensors").string();
}

}  // namespace meshlm

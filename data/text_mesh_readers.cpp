#include "data/text_mesh_readers.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "data/error.hpp"

namespace meshlm {
namespace {

struct Builder {
  std::vector<double> xyz;
  std::vector<int> tri;

  void add_polygon(const std::vector<long>& idx, const std::string& where) {
    MESHLM_CHECK(idx.size() >= 3, where << ": a face needs at least 3 vertices, got " << idx.size());
    const long n = static_cast<long>(xyz.size() / 3);
    for (long i : idx) MESHLM_CHECK(i >= 0 && i < n, where << ": face refers to vertex " << i + 1 << " of " << n);
    for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
      tri.push_back(static_cast<int>(idx[0]));
      tri.push_back(static_cast<int>(idx[k]));
      tri.push_back(static_cast<int>(idx[k + 1]));
    }
  }

  Mesh finish() const {
    Mesh m;
    m.vertices = Eigen::Map<const Vertices>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
    m.faces = Eigen::Map<const Faces>(tri.data(), static_cast<Eigen::Index>(tri.size() / 3), 3);
    return m;
  }
};

double parse_double(const std::string& word, const std::string& where) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  MESHLM_CHECK(end != word.c_str() && *end == '\0' && errno != ERANGE, where << ": '" << word << "' is not a number");
  return v;
}

long parse_long(const std::string& word, const std::string& where) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(word.c_str(), &end, 10);
  MESHLM_CHECK(end != word.c_str() && (*end == '\0' || *end == '/') && errno != ERANGE,
               where << ": '" << word << "' is not a vertex index");
  return v;
}

std::string location(const std::string& path, std::size_t line) { return path + ":" + std::to_string(line); }

}  // namespace

Mesh read_obj(const std::string& path) {
  std::ifstream in(path);
  MESHLM_CHECK(in.good(), path << ": cannot open for reading");
  Builder b;
  std::string line, word;
  std::size_t number = 0;
  std::vector<long> idx;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream s(line);
    if (!(s >> word)) continue;
    if (word == "v") {
      for (int c = 0; c < 3; ++c) {
        MESHLM_CHECK(s >> word, location(path, number) << ": vertex has fewer than 3 coordinates");
        b.xyz.push_back(parse_double(word, location(path, number)));
      }
    } else if (word == "f") {
      idx.clear();
      const long n = static_cast<long>(b.xyz.size() / 3);
      while (s >> word) {
        const long i = parse_long(word, location(path, number));
        MESHLM_CHECK(i != 0, location(path, number) << ": vertex index 0 (OBJ indices start at 1)");
        idx.push_back(i > 0 ? i - 1 : n + i);
      }
      b.add_polygon(idx, location(path, number));
    }
  }
  MESHLM_CHECK(!in.bad(), path << ": read error");
  return b.finish();
}

Mesh read_off(const std::string& path) {
  std::ifstream in(path);
  MESHLM_CHECK(in.good(), path << ": cannot open for reading");
  // Tokens with their line numbers, comments removed.
  std::vector<std::pair<std::string, std::size_t>> words;
  std::string line, word;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream s(line);
    while (s >> word) words.emplace_back(word, number);
  }
  std::size_t at = 0;
  auto next = [&](const char* what) -> const std::pair<std::string, std::size_t>& {
    MESHLM_CHECK(at < words.size(), path << ": file ends before " << what << " (truncated?)");
    return words[at++];
  };
  const auto& header = next("the OFF header");
  MESHLM_CHECK(header.first == "OFF", location(path, header.second) << ": expected 'OFF', got '" << header.first << "'");
  auto count = [&](const char* what) {
    const auto& w = next(what);
    const long v = parse_long(w.first, location(path, w.second));
    MESHLM_CHECK(v >= 0 && v < (1L << 31), location(path, w.second) << ": bad " << what << " " << v);
    return v;
  };
  const long nv = count("the vertex count"), nf = count("the face count");
  count("the edge count");
  Builder b;
  b.xyz.reserve(static_cast<std::size_t>(nv) * 3);
  for (long i = 0; i < nv * 3; ++i) {
    const auto& w = next("all vertices are read");
    b.xyz.push_back(parse_double(w.first, location(path, w.second)));
  }
  std::vector<long> idx;
  for (long f = 0; f < nf; ++f) {
    const auto& w = next("all faces are read");
    const long k = parse_long(w.first, location(path, w.second));
    MESHLM_CHECK(k >= 0 && k < 1000000, location(path, w.second) << ": bad face size " << k);
    idx.clear();
    for (long j = 0; j < k; ++j) idx.push_back(parse_long(next("all faces are read").first, location(path, w.second)));
    // Optional colour values follow on the same line; skip them.
    while (at < words.size() && words[at].second == w.second) ++at;
    b.add_polygon(idx, location(path, w.second));
  }
  return b.finish();
}

}  // namespace meshlm

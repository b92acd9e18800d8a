#include "data/io/text_mesh_readers.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <iterator>
#include <string_view>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.hpp"

namespace meshlm {
namespace {

struct Builder {
  std::vector<double> xyz;
  std::vector<int> tri;

  // `path` and `line` name the face in messages.
  void add_polygon(const std::vector<long>& idx, const std::string& path, std::size_t line) {
    MESHLM_CHECK(idx.size() >= 3, path << ":" << line << ": a face needs at least 3 vertices, got " << idx.size());
    const long n = static_cast<long>(xyz.size() / 3);
    for (long i : idx) MESHLM_CHECK(i >= 0 && i < n, path << ":" << line << ": face refers to vertex " << i + 1 << " of " << n);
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

// Whitespace-separated words of a line, without copies.
class Words {
 public:
  Words(const char* begin, const char* end) : at_(begin), end_(end) {}
  bool next(std::string_view* word) {
    while (at_ < end_ && is_space(*at_)) ++at_;
    if (at_ == end_) return false;
    const char* start = at_;
    while (at_ < end_ && !is_space(*at_)) ++at_;
    *word = std::string_view(start, static_cast<std::size_t>(at_ - start));
    return true;
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
  const char* at_;
  const char* end_;
};

// The whole OBJ is read at once and parsed in place (std::from_chars: exact
// double precision, no locale, no allocation); messages name the line.
bool obj_double(std::string_view w, double* v) {
  if (!w.empty() && w.front() == '+') w.remove_prefix(1);  // strtod's syntax, which from_chars lacks
  const auto r = std::from_chars(w.data(), w.data() + w.size(), *v);
  return r.ec == std::errc() && r.ptr == w.data() + w.size();
}

bool obj_index(std::string_view w, long* v) {
  if (!w.empty() && w.front() == '+') w.remove_prefix(1);
  const auto r = std::from_chars(w.data(), w.data() + w.size(), *v);
  return r.ec == std::errc() && r.ptr != w.data() && (r.ptr == w.data() + w.size() || *r.ptr == '/');
}

}  // namespace

Mesh read_obj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  MESHLM_CHECK(in.good(), path << ": cannot open for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  MESHLM_CHECK(!in.bad(), path << ": read error");
  Builder b;
  b.xyz.reserve(text.size() / 16);
  std::vector<long> idx;
  std::size_t number = 0;
  std::string_view word;
  for (const char* line = text.data(); line < text.data() + text.size();) {
    const char* eol = static_cast<const char*>(std::memchr(line, '\n', static_cast<std::size_t>(text.data() + text.size() - line)));
    if (!eol) eol = text.data() + text.size();
    ++number;
    Words words(line, eol);
    line = eol + 1;
    if (!words.next(&word)) continue;
    if (word == "v") {
      for (int c = 0; c < 3; ++c) {
        MESHLM_CHECK(words.next(&word), location(path, number) << ": vertex has fewer than 3 coordinates");
        double v = 0;
        MESHLM_CHECK(obj_double(word, &v), location(path, number) << ": '" << word << "' is not a number");
        b.xyz.push_back(v);
      }
    } else if (word == "f") {
      idx.clear();
      const long n = static_cast<long>(b.xyz.size() / 3);
      while (words.next(&word)) {
        long i = 0;
        MESHLM_CHECK(obj_index(word, &i), location(path, number) << ": '" << word << "' is not a vertex index");
        MESHLM_CHECK(i != 0, location(path, number) << ": vertex index 0 (OBJ indices start at 1)");
        idx.push_back(i > 0 ? i - 1 : n + i);
      }
      b.add_polygon(idx, path, number);
    }
  }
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
    b.add_polygon(idx, path, w.second);
  }
  return b.finish();
}

}  // namespace meshlm

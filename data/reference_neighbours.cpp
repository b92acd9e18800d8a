#include "data/reference_neighbours.hpp"

#include <fstream>
#include <stdexcept>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace meshlm {

namespace {

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, sep)) out.push_back(part);
  return out;
}

}  // namespace

namespace {

std::string stem_of(const std::string& dataset) {
  const std::string::size_type dot = dataset.rfind(".h5");
  return dot == std::string::npos ? dataset : dataset.substr(0, dot);
}

}  // namespace

std::string neighbours_path_for(const std::string& dataset) { return stem_of(dataset) + ".neighbours.tsv"; }

std::string fitted_neighbours_path_for(const std::string& dataset, const std::string& fit) {
  return stem_of(dataset) + ".neighbours-" + fit + ".tsv";
}

std::string fitted_references_path_for(const std::string& dataset, const std::string& fit) {
  return stem_of(dataset) + ".references-" + fit + ".h5";
}

void ReferenceNeighbours::write(const std::string& path) const {
  std::ostringstream out;
  out.precision(9);
  out << "uid\tneighbours\tdistances\n";
  for (const Row& r : rows) {
    MESHLM_CHECK(r.neighbours.size() == r.distances.size(), path << ": " << r.uid << ": neighbours and distances differ in count");
    out << r.uid << '\t';
    for (std::size_t i = 0; i < r.neighbours.size(); ++i) out << (i ? ";" : "") << r.neighbours[i];
    out << '\t';
    for (std::size_t i = 0; i < r.distances.size(); ++i) out << (i ? ";" : "") << r.distances[i];
    out << '\n';
  }
  write_file_atomically(path, out.str());
}

ReferenceNeighbours ReferenceNeighbours::read(const std::string& path) {
  std::ifstream in(path);
  MESHLM_CHECK(in, path << ": cannot read the neighbours file (meshlm neighbours writes it)");
  ReferenceNeighbours table;
  std::string line;
  MESHLM_CHECK(std::getline(in, line) && line == "uid\tneighbours\tdistances",
               path << ":1: not a neighbours file (expected the header 'uid<TAB>neighbours<TAB>distances')");
  for (long number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line, '\t');
    MESHLM_CHECK(fields.size() == 3, path << ":" << number << ": expected 3 tab-separated fields, got " << fields.size());
    Row r;
    r.uid = fields[0];
    r.neighbours = split(fields[1], ';');
    for (const std::string& d : split(fields[2], ';')) {
      try {
        std::size_t used = 0;
        r.distances.push_back(std::stod(d, &used));
        if (used != d.size()) throw std::invalid_argument(d);
      } catch (const std::exception&) {
        MESHLM_FAIL(path << ":" << number << ": distance '" << d << "' is not a number");
      }
    }
    MESHLM_CHECK(!r.uid.empty() && !r.neighbours.empty() && r.neighbours.size() == r.distances.size(),
                 path << ":" << number << ": " << r.neighbours.size() << " neighbours and " << r.distances.size()
                      << " distances for '" << r.uid << "'");
    for (const std::string& n : r.neighbours)
      MESHLM_CHECK(n != r.uid, path << ":" << number << ": '" << r.uid << "' names itself as a neighbour");
    table.rows.push_back(std::move(r));
  }
  return table;
}

}  // namespace meshlm

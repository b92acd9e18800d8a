// meshlm corpus-manifest: the manifest of a mesh corpus that
// scripts/corpus.sh gathered from Debian packages. For every mesh named in
// its sources table: vertex and face counts as meshlm loads it (merged,
// triangulated) and a geometry hash (the dedup key); files meshlm cannot
// read are reported and left out.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "apps/commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/parallel_for.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/quantize.hpp"
#include "data/prepare/dedup.hpp"

namespace meshlm::cli {
namespace {

struct Options {
  std::string sources, meshes, out;
};

struct Row {
  std::vector<std::string> fields;  // file, package, license, source
  long vertices = 0, faces = 0;
  std::uint64_t hash = 0;
  std::string error;
};

int run(const Options& o) {
  std::ifstream in(o.sources);
  MESHLM_CHECK(in.good(), o.sources << ": cannot open the sources table");
  std::vector<Row> rows;
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    Row r;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, '\t');) r.fields.push_back(f);
    MESHLM_CHECK(r.fields.size() == 4, o.sources << ":" << number << ": expected file, package, license, source (tab separated)");
    rows.push_back(r);
  }
  parallel_for(rows.size(), 0, [&](std::size_t i) {
    Row& r = rows[i];
    try {
      const Mesh m = load_mesh((std::filesystem::path(o.meshes) / r.fields[0]).string());
      r.vertices = m.vertices.rows();
      r.faces = m.faces.rows();
      r.hash = geometry_key(normalize_to_unit_box(m));
    } catch (const Error& e) {
      r.error = e.what();
    }
  });
  long kept = 0, failed = 0;
  write_file_atomically(o.out, [&](std::ostream& out) {
    out << "file\tpackage\tlicense\tvertices\tfaces\tsource\tgeom_hash\n";
    for (const Row& r : rows) {
      if (!r.error.empty()) {
        ++failed;
        std::cerr << "meshlm corpus-manifest: left out " << r.error << "\n";
        continue;
      }
      char hash[17];
      std::snprintf(hash, sizeof(hash), "%016" PRIx64, r.hash);
      out << r.fields[0] << '\t' << r.fields[1] << '\t' << r.fields[2] << '\t' << r.vertices << '\t' << r.faces << '\t'
          << r.fields[3] << '\t' << hash << '\n';
      ++kept;
    }
  });
  std::printf("%ld meshes in %s, %ld files left out (unreadable)\n", kept, o.out.c_str(), failed);
  return kept > 0 ? 0 : 1;
}

}  // namespace

std::function<int()> add_corpus_manifest_command(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("corpus-manifest", "Write a corpus's manifest.tsv (counts, geometry hash) from its sources table");
  sub->add_option("--sources", o->sources, "sources.tsv: file, package, license, source")->required();
  sub->add_option("--meshes", o->meshes, "the folder holding the files")->required();
  sub->add_option("--out", o->out, "manifest.tsv to write")->required();
  return [o] { return run(*o); };
}

}  // namespace meshlm::cli

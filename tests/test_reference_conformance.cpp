// The real artist meshes of ../shared/corpus/dev: AMT tokens identical to
// the MeshAnything V2 reference algorithm's, and every method lossless.
// Skipped (with a message) where ../shared is absent; the product never needs it.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "data/io/load_quantized.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "data/mesh/triangle_set.hpp"

using namespace meshlm;

namespace {
const std::filesystem::path kCorpus = std::filesystem::path(MESHLM_SOURCE_DIR) / ".." / "shared" / "corpus" / "dev";
}

TEST_CASE("amt matches amt_reference.jsonl on the dev corpus", "[conformance]") {
  const auto reference = kCorpus / "amt_reference.jsonl";
  if (!std::filesystem::exists(reference)) {
    WARN("skipped: " << reference << " not found");
    return;
  }
  const auto amt = make_tokenizer("amt");
  std::ifstream in(reference);
  std::string line;
  int meshes = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    const std::string name = j["name"];
    INFO(name);
    const QuantizedMesh mesh = load_quantized((kCorpus / name).string(), 128);
    CHECK(mesh.faces.rows() == j["faces"].get<long>());
    REQUIRE(amt->encode(mesh).tokens == j["tokens"].get<std::vector<int>>());
    ++meshes;
  }
  CHECK(meshes == 400);
}

TEST_CASE("every method round-trips every dev-corpus mesh", "[conformance][roundtrip]") {
  if (!std::filesystem::exists(kCorpus)) {
    WARN("skipped: " << kCorpus << " not found");
    return;
  }
  std::vector<std::unique_ptr<Tokenizer>> toks;
  for (const auto& n : tokenizer_names()) toks.push_back(make_tokenizer(n));
  int meshes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kCorpus)) {
    if (entry.path().extension() != ".obj") continue;
    const QuantizedMesh mesh = load_quantized(entry.path().string(), 128);
    for (const auto& t : toks) {
      INFO(entry.path().filename() << " " << t->name());
      REQUIRE(same_triangles(t->decode(t->encode(mesh).tokens), mesh));
    }
    ++meshes;
  }
  CHECK(meshes == 400);
}

// Real artist meshes against the MeshAnything V2 reference algorithm: AMT
// tokens identical to amt_reference.jsonl, and every method lossless. Runs on
// the 20 meshes of tests/fixtures/dev-sample everywhere; the whole dev corpus
// (../shared/corpus/dev, 400 meshes) is a separate ctest entry, tagged
// [.shared], that ctest reports as skipped where that folder is absent.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "data/io/load_quantized.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "tests/test_data.hpp"

using namespace meshlm;

namespace {

// Every mesh of `corpus`'s amt_reference.jsonl: same face count after
// cleaning, same tokens. Returns the number of meshes compared.
int check_amt_against_reference(const std::filesystem::path& corpus) {
  const auto reference = corpus / "amt_reference.jsonl";
  REQUIRE(std::filesystem::exists(reference));
  const auto amt = make_tokenizer("amt");
  std::ifstream in(reference);
  int meshes = 0;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    const std::string name = j["name"];
    INFO(name);
    const QuantizedMesh mesh = load_quantized((corpus / name).string(), 128);
    CHECK(mesh.faces.rows() == j["faces"].get<long>());
    REQUIRE(amt->encode(mesh).tokens == j["tokens"].get<std::vector<int>>());
    ++meshes;
  }
  return meshes;
}

int check_every_method_round_trips(const std::filesystem::path& corpus) {
  std::vector<std::unique_ptr<Tokenizer>> toks;
  for (const auto& n : tokenizer_names()) toks.push_back(make_tokenizer(n));
  int meshes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(corpus)) {
    if (entry.path().extension() != ".obj") continue;
    const QuantizedMesh mesh = load_quantized(entry.path().string(), 128);
    for (const auto& t : toks) {
      INFO(entry.path().filename() << " " << t->name());
      REQUIRE(same_triangles(t->decode(t->encode(mesh).tokens), mesh));
    }
    ++meshes;
  }
  return meshes;
}

}  // namespace

TEST_CASE("amt matches the reference tokens on the dev sample", "[conformance]") {
  CHECK(check_amt_against_reference(test::dev_sample()) == 20);
}

TEST_CASE("every method round-trips every dev-sample mesh", "[conformance][roundtrip]") {
  CHECK(check_every_method_round_trips(test::dev_sample()) == 20);
}

TEST_CASE("amt matches the reference tokens on the whole dev corpus", "[.shared][conformance]") {
  CHECK(check_amt_against_reference(test::shared_dev_corpus()) == 400);
}

TEST_CASE("every method round-trips every dev-corpus mesh", "[.shared][conformance][roundtrip]") {
  CHECK(check_every_method_round_trips(test::shared_dev_corpus()) == 400);
}

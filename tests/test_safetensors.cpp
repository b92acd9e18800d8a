// safetensors: round trip, and malformed files refused with a clear error.
#include <catch2/catch.hpp>

#include <fstream>

#include "core/error.hpp"
#include "model/safetensors.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;
using test::TempDir;

namespace {
std::string raw_file(const std::string& header, const std::string& data) {
  std::string s(8, '\0');
  std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i, n >>= 8) s[i] = static_cast<char>(n & 0xff);
  return s + header + data;
}
std::string error_of(const std::string& path) {
  try {
    read_safetensors(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST_CASE("safetensors round-trips tensors of every dtype and metadata", "[safetensors]") {
  TempDir dir;
  std::map<std::string, torch::Tensor> t = {
      {"a.f32", torch::randn({3, 4})},
      {"b.bf16", torch::randn({5}).to(torch::kBFloat16)},
      {"c.i64", torch::arange(7)},
      {"d.bool", torch::tensor({true, false, true})},
      {"e.empty", torch::zeros({0, 3})},
      {"f.scalar", torch::tensor(2.5)},
  };
  write_safetensors(dir.path("x.safetensors"), t, {{"format", "pt"}});
  const SafetensorsFile back = read_safetensors(dir.path("x.safetensors"));
  REQUIRE(back.tensors.size() == t.size());
  for (const auto& [name, v] : t) {
    INFO(name);
    CHECK(back.tensors.at(name).scalar_type() == v.scalar_type());
    CHECK(back.tensors.at(name).sizes() == v.sizes());
    CHECK(torch::equal(back.tensors.at(name), v));
  }
  CHECK(back.metadata.at("format") == "pt");
}

TEST_CASE("malformed safetensors files are refused without reading out of bounds", "[safetensors][bad-input]") {
  TempDir dir;
  CHECK_THAT(error_of(dir.file("short.safetensors", "abc")), Catch::Contains("too short"));
  CHECK_THAT(error_of(dir.file("big.safetensors", raw_file("", "") + std::string(4, 'x'))),
             Catch::Contains("does not fit") || Catch::Contains("not valid JSON"));
  std::string huge = raw_file("{}", "");
  huge[0] = '\xff';
  huge[1] = '\xff';
  CHECK_THAT(error_of(dir.file("huge.safetensors", huge)), Catch::Contains("does not fit"));
  CHECK_THAT(error_of(dir.file("json.safetensors", raw_file("{not json", ""))), Catch::Contains("not valid JSON"));
  CHECK_THAT(error_of(dir.file("off.safetensors",
                               raw_file(R"({"w":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", std::string(8, '\0')))),
             Catch::Contains("'w'") && Catch::Contains("outside"));
  CHECK_THAT(error_of(dir.file("size.safetensors",
                               raw_file(R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", std::string(8, '\0')))),
             Catch::Contains("needs 12"));
  CHECK_THAT(error_of(dir.file("dtype.safetensors",
                               raw_file(R"({"w":{"dtype":"Q4","shape":[1],"data_offsets":[0,1]}})", std::string(1, '\0')))),
             Catch::Contains("unsupported dtype 'Q4'"));
  CHECK_THAT(error_of(dir.file("neg.safetensors",
                               raw_file(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", std::string(4, '\0')))),
             Catch::Contains("bad shape"));
  // Sizes whose product overflows 64 bits, offsets that run backwards, an
  // entry that is not an object: all refused before any copy.
  CHECK_THAT(error_of(dir.file("overflow.safetensors",
                               raw_file(R"({"w":{"dtype":"F64","shape":[4294967296,4294967296,16],"data_offsets":[0,0]}})", ""))),
             Catch::Contains("shape too large"));
  CHECK_THAT(error_of(dir.file("back.safetensors",
                               raw_file(R"({"w":{"dtype":"U8","shape":[4],"data_offsets":[8,4]}})", std::string(8, '\0')))),
             Catch::Contains("outside"));
  CHECK_THAT(error_of(dir.file("entry.safetensors", raw_file(R"({"w":3})", ""))), Catch::Contains("needs dtype"));
  CHECK_THAT(error_of(dir.path("missing.safetensors")), Catch::Contains("cannot open"));
}

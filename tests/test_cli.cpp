// The meshlm binary as a user runs it: tokenize a folder with a bad file in
// it, detokenize the JSONL, and the exit statuses.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sys/wait.h>

#include "data/io/load_quantized.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "tests/temp_dir.hpp"

using meshlm::test::TempDir;

namespace {
struct Run {
  int status;
  std::string output;  // stdout and stderr
};

Run run(const std::string& args) {
  const std::string cmd = std::string(MESHLM_BINARY) + " " + args + " 2>&1";
  Run r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

const char* kTetra = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
const char* kQuad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
}  // namespace

TEST_CASE("meshlm tokenize writes JSONL, reports bad files and carries on", "[cli]") {
  TempDir dir;
  dir.file("in/tetra.obj", kTetra);
  dir.file("in/sub/quad.obj", kQuad);
  dir.file("in/broken.obj", "v 0 0 0\nf 1 2 3\n");
  const std::string out = dir.path("tokens.jsonl");
  const Run r = run("tokenize --method amt --out " + out + " " + dir.path("in"));
  INFO(r.output);
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("broken.obj") && Catch::Contains("failed: 1"));
  std::ifstream in(out);
  std::string line;
  std::vector<nlohmann::json> lines;
  while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
  REQUIRE(lines.size() == 2);
  CHECK(lines[1]["name"] == "tetra.obj");
  CHECK(lines[1]["faces"] == 4);
  CHECK(lines[1]["vertices"] == 4);
  CHECK(lines[1]["roundtrip"] == true);
  CHECK(lines[1]["s_ratio"].get<double>() == Approx(18.0 / 36.0));
  CHECK(lines[0]["name"] == "quad.obj");

  const Run strict = run("tokenize --strict --method amt " + dir.path("in"));
  CHECK(strict.status == 1);
  const Run none = run("tokenize --method amt " + dir.path("in/broken.obj"));
  CHECK(none.status == 1);
  const Run bad_method = run("tokenize --method amtt " + dir.path("in"));
  CHECK(bad_method.status == 1);
  CHECK_THAT(bad_method.output, Catch::Contains("unknown tokenizer 'amtt'"));
}

TEST_CASE("meshlm tokenize --method all prints a column for every method", "[cli]") {
  TempDir dir;
  dir.file("tetra.obj", kTetra);
  const Run r = run("tokenize --method all " + dir.path("tetra.obj"));
  INFO(r.output);
  CHECK(r.status == 0);
  for (const char* m : {"naive", "unsort", "polygen_amt", "amt", "amt_swap", "bpt", "edgebreaker"}) CHECK_THAT(r.output, Catch::Contains(m));
}

TEST_CASE("meshlm detokenize writes OBJs and names undecodable lines", "[cli]") {
  TempDir dir;
  const std::string mesh = dir.file("tetra.obj", kTetra);
  const std::string jsonl = dir.path("t.jsonl");
  REQUIRE(run("tokenize --method amt_swap --out " + jsonl + " " + mesh).status == 0);
  {
    std::ofstream app(jsonl, std::ios::app);
    app << R"({"name": "bad.obj", "tokens": [1, 2, 3, 129]})" << "\n";
    app << "not json\n";
  }
  const Run r = run("detokenize --method amt_swap --out " + dir.path("out") + " " + jsonl);
  INFO(r.output);
  // The malformed JSON line is an error of the file itself: named with its line.
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::Contains("t.jsonl:2") && Catch::Contains("bad.obj") && Catch::Contains("token 3"));
  CHECK_THAT(r.output, Catch::Contains("t.jsonl:3") && Catch::Contains("not valid JSON"));

  // Without the broken JSON line it succeeds, and the OBJ is the same mesh.
  const std::string clean_jsonl = dir.path("c.jsonl");
  REQUIRE(run("tokenize --method amt_swap --out " + clean_jsonl + " " + mesh).status == 0);
  const Run ok = run("detokenize --method amt_swap --out " + dir.path("out2") + " " + clean_jsonl);
  INFO(ok.output);
  CHECK(ok.status == 0);
  // Written as the reference de-quantizes, q / 128 - 0.5: (v + 0.5) * 128 is q exactly.
  const auto original = meshlm::load_quantized(mesh, 128);
  const meshlm::Mesh written = meshlm::load_mesh(dir.path("out2/tetra.obj"));
  meshlm::QuantizedMesh back;
  back.vertices = ((written.vertices.array() + 0.5) * 128.0).round().cast<int>().matrix();
  CHECK(((written.vertices.array() + 0.5) * 128.0 - back.vertices.cast<double>().array()).abs().maxCoeff() < 1e-9);
  back.faces = written.faces;
  CHECK(meshlm::same_triangles(back, original));
}

TEST_CASE("meshlm init-model and generate, and their errors", "[cli][generation]") {
  TempDir dir;
  const std::string config = dir.file("small.yaml",
                                      "model:\n  tokenizer: amt\n  max_faces: 100\n"
                                      "  decoder: {layers: 1, hidden: 32, heads: 2, ffn: 64, pre_layer_norm: true}\n"
                                      "  encoder: {width: 32, heads: 2, num_latents: 8, encoder_layers: 1, decoder_layers: 1, embed_dim: 8}\n");
  const std::string weights = dir.path("m.safetensors");
  REQUIRE(run("init-model --config " + config + " --out " + weights).status == 0);
  const std::string mesh = dir.file("tetra.obj", kTetra);
  const Run r = run("generate --checkpoint " + weights + " --mesh " + mesh + " --num-points 256 --max-tokens 60 --out " +
                    dir.path("g.obj"));
  INFO(r.output);
  CHECK(r.status == 0);
  CHECK(std::filesystem::exists(dir.path("g.obj")));
  const Run bad_key = run("init-model --config " + dir.file("typo.yaml", "model:\n  decodr: {layers: 1}\n") + " --out x");
  CHECK(bad_key.status == 1);
  CHECK_THAT(bad_key.output, Catch::Contains("typo.yaml:2") && Catch::Contains("unknown key 'model.decodr'") &&
                                 Catch::Contains("did you mean 'model.decoder'"));
  const Run not_weights = run("generate --checkpoint " + mesh + " --mesh " + mesh);
  CHECK(not_weights.status == 1);
  CHECK_THAT(not_weights.output, Catch::Contains("tetra.obj"));
  const Run both = run("generate --checkpoint " + weights + " --mesh " + mesh + " --points x.npy");
  CHECK(both.status == 1);
  CHECK_THAT(both.output, Catch::Contains("exactly one of --points and --mesh"));

  // Several inputs: one batch, --out a folder of <input name>.obj, and the
  // same meshes whatever the batch size (input i samples with seed + i).
  std::filesystem::create_directories(dir.path("other"));
  const std::string second = dir.path("other/second.obj");
  std::filesystem::copy_file(mesh, second);
  const std::string both_meshes = " --mesh " + mesh + " " + second + " --num-points 256 --max-tokens 60";
  const Run batched = run("generate --checkpoint " + weights + both_meshes + " --out " + dir.path("batch2"));
  INFO(batched.output);
  REQUIRE(batched.status == 0);
  const Run single = run("generate --checkpoint " + weights + both_meshes + " --batch 1 --out " + dir.path("batch1"));
  REQUIRE(single.status == 0);
  for (const char* name : {"tetra.obj", "second.obj"}) {
    INFO(name);
    REQUIRE(std::filesystem::exists(dir.path("batch2/") + name));
    CHECK(meshlm::test::slurp(dir.path("batch2/") + name) == meshlm::test::slurp(dir.path("batch1/") + name));
  }
  const Run to_file = run("generate --checkpoint " + weights + both_meshes + " --out " + dir.path("x.obj"));
  CHECK(to_file.status == 1);
  CHECK_THAT(to_file.output, Catch::Contains("x.obj") && Catch::Contains("--out is a folder"));
  std::filesystem::copy_file(mesh, dir.path("other/tetra.obj"));
  const Run same_name =
      run("generate --checkpoint " + weights + " --mesh " + mesh + " " + dir.path("other/tetra.obj") + " --out " + dir.path("dup"));
  CHECK(same_name.status == 1);
  CHECK_THAT(same_name.output, Catch::Contains("other/tetra.obj") && Catch::Contains("the name 'tetra'"));
}

TEST_CASE("meshlm formats lists exactly the extensions load_mesh reads", "[cli][formats]") {
  const Run r = run("formats --extensions");
  REQUIRE(r.status == 0);
  std::vector<std::string> listed;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) listed.push_back(line);
  REQUIRE(listed.size() == meshlm::mesh_formats().size());
  for (const auto& e : listed) {
    INFO(e);
    CHECK(meshlm::is_mesh_file("a." + e));
  }
  CHECK(std::find(listed.begin(), listed.end(), "obj") != listed.end());
  CHECK(std::find(listed.begin(), listed.end(), "fbx") != listed.end());
  CHECK_FALSE(meshlm::is_mesh_file("notes.xml"));
  // The error for an unknown extension lists the same formats.
  TempDir dir;
  dir.file("m.xyz", "1 2 3\n");
  const Run bad = run("tokenize --method amt " + dir.path("m.xyz"));
  CHECK(bad.output.find(".pmd") != std::string::npos);
}

// One meaning per flag name: across every subcommand's --help, a flag name
// takes one kind of value (TEXT, INT, FLOAT or none). Before, `--points` was
// a list of .npy files in generate and a count in eval.
TEST_CASE("every flag name takes one kind of value across the subcommands, and every flag has a help line", "[cli]") {
  const Run top = run("--help");
  REQUIRE(top.status == 0);
  std::vector<std::string> commands;
  {
    std::istringstream in(top.output.substr(top.output.find("Subcommands:")));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream words(line);
      std::string name;
      if (words >> name) commands.push_back(name);
    }
  }
  REQUIRE(commands.size() >= 16);
  const std::regex option(R"(^  (?:-[a-z],)?(--[a-z0-9-]+)(?:,--[a-z0-9-]+)*(?: ([A-Z]+))?)");
  std::map<std::string, std::pair<std::string, std::string>> kind_of;  // flag -> (kind, first command)
  long flags = 0;
  for (const std::string& command : commands) {
    const Run help = run(command + " --help");
    INFO(command);
    REQUIRE(help.status == 0);
    std::vector<std::string> lines;
    std::istringstream in(help.output);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const std::string& line = lines[i];
      std::smatch m;
      if (!std::regex_search(line, m, option) || m[1] == "--help") continue;
      ++flags;
      // Every flag has a help line: after the flag (two spaces or more), or
      // on the next line when the flag fills the 30-wide column.
      const std::size_t gap = line.find("  ", 2);
      std::string after = gap == std::string::npos ? "" : line.substr(gap);
      if (after.empty() && line.size() > 30 && line[29] == ' ') after = line.substr(30);  // a flag exactly 28 wide
      const bool next_is_help = i + 1 < lines.size() && lines[i + 1].rfind(std::string(30, ' '), 0) == 0 &&
                                lines[i + 1].find_first_not_of(' ') != std::string::npos;
      INFO(line);
      CHECK((after.find_first_not_of(' ') != std::string::npos || next_is_help));
      const std::string kind = m[2].matched ? m[2].str() : "none";
      const auto [it, inserted] = kind_of.emplace(m[1].str(), std::make_pair(kind, command));
      INFO(m[1].str() << " in " << command << ": " << kind << "; in " << it->second.second << ": " << it->second.first);
      CHECK(it->second.first == kind);
    }
  }
  CHECK(flags >= 100);
  // The spellings replaced are second names only, never a flag's own.
  CHECK(kind_of.count("--output") == 0);
  CHECK(kind_of.at("--out").first == "TEXT");
  CHECK(kind_of.at("--num-points").first == "INT");
}

TEST_CASE("a replaced flag spelling still works for a release, and says what replaces it", "[cli]") {
  TempDir dir;
  dir.file("in/t.obj", kTetra);
  const std::string out = dir.path("tokens.jsonl");
  const Run r = run("tokenize --method amt --output " + out + " " + dir.path("in/t.obj"));
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("meshlm tokenize: --output is deprecated") && Catch::Contains("use --out"));
  CHECK(std::filesystem::exists(out));
  const Run now = run("tokenize --method amt --out " + out + " " + dir.path("in/t.obj"));
  CHECK(now.status == 0);
  CHECK_THAT(now.output, !Catch::Contains("deprecated"));
}

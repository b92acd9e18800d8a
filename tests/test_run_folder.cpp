// Run folders under stress: resume after batches that the loader dropped
// whole, a kill before the first checkpoint, starts that fail, which must
// leave an earlier run byte for byte as it was, a flipped bit in the newest
// checkpoint, and a disk that fills up while a checkpoint is written.
#include <catch2/catch.hpp>

#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <sys/wait.h>
#include <thread>

#include "core/checkpoint_folder.hpp"
#include "core/child_process.hpp"
#include "data/loader.hpp"
#include "tests/fill_disk.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/train_config.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;
using test::lines_of;
using test::slurp;

namespace fs = std::filesystem;

namespace {

// Every file under `dir` with its bytes.
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return out;
}

// Losses as the log prints them: resumed and uninterrupted runs compare as text.
std::vector<std::string> loss_texts(const std::string& run) {
  std::vector<std::string> out;
  for (double l : test::losses(run)) {
    std::ostringstream s;
    s.precision(17);
    s << l;
    out.push_back(s.str());
  }
  return out;
}

struct CliRun {
  int status;
  std::string output;
};

CliRun run_cli(const std::string& args) {
  FILE* p = popen((std::string(MESHLM_BINARY) + " " + args + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  CliRun r{-1, ""};
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof(buf), p)) > 0;) r.output.append(buf, n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

// Starts `meshlm train` and kill -9s it once it has logged `steps` steps.
void kill_after_steps(const std::vector<std::string>& args, const std::string& run, long steps, const std::string& log) {
  std::vector<ChildProcess> children{spawn_child(args, log)};
  const std::string metrics = run + "/metrics.jsonl";
  for (int i = 0; i < 3000 && lines_of(metrics) < steps; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(lines_of(metrics) >= steps);
  REQUIRE(kill(children[0].pid, SIGKILL) == 0);
  CHECK(wait_any(&children).exit_code == 128 + SIGKILL);
}

}  // namespace

TEST_CASE("resume is exact when the loader drops whole batches", "[trainer][resume][dropped]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  // A token-ratio limit inside the spread of the augmented samples' ratios,
  // so that some samples of every few epochs are dropped; with batch 1 each
  // drop is a whole batch.
  LoaderConfig lc;
  lc.max_seq_ratio = 10;
  Loader probe(dir.path("data/train.h5"), lc);
  std::vector<double> ratios;
  for (int epoch = 0; epoch < 4; ++epoch)
    for (long i = 0; i < 6; ++i) {
      Sample s;
      REQUIRE(probe.make_sample(i, epoch, &s));
      ratios.push_back(static_cast<double>(s.encoded.tokens.size()) / (9.0 * s.faces));
    }
  std::sort(ratios.begin(), ratios.end());
  // The cut between two distinct ratios that keeps closest to half.
  double limit = 0;
  std::size_t best = ratios.size();
  for (std::size_t k = 1; k < ratios.size(); ++k) {
    const std::size_t off = k > ratios.size() / 2 ? k - ratios.size() / 2 : ratios.size() / 2 - k;
    if (ratios[k] > ratios[k - 1] && off < best) {
      best = off;
      limit = (ratios[k - 1] + ratios[k]) / 2;
    }
  }
  REQUIRE(ratios.front() < limit);
  REQUIRE(ratios.back() > limit);
  std::ostringstream ratio;
  ratio.precision(17);
  ratio << limit;
  const std::vector<std::string> overrides = {"train.batch_size=1", "train.steps=14", "loader.max_seq_ratio=" + ratio.str(),
                                              "train.eval_data="};
  run_training({config, dir.path("straight"), false, overrides, true, 0});
  const auto want = loss_texts(dir.path("straight"));
  REQUIRE(want.size() == 14);
  for (long stop = 1; stop < 14; ++stop) {
    const std::string run = dir.path("stopped-" + std::to_string(stop));
    TrainRunOptions o{config, run, false, overrides, true, stop};
    REQUIRE(run_training(o).interrupted);
    o.resume = true;
    o.stop_after = 0;
    run_training(o);
    INFO("stopped after step " << stop);
    CHECK(loss_texts(run) == want);
  }
}

TEST_CASE("a run killed before its first checkpoint starts over when run again", "[trainer][kill]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  const std::string run = dir.path("run");
  const std::vector<std::string> args = {MESHLM_BINARY,         "train",           "--config", config, "--run-dir", run,
                                         "train.steps=40",      "train.log_every=1", "train.checkpoint_every=1000"};
  std::string command;
  for (std::size_t i = 1; i < args.size(); ++i) command += (i > 1 ? " " : "") + args[i];
  run_training({config, dir.path("fresh"), false, std::vector<std::string>(args.begin() + 6, args.end()), true, 0});
  const auto want = loss_texts(dir.path("fresh"));

  for (const char* again : {"", " --resume"}) {
    INFO("rerun" << again);
    kill_after_steps(args, run, 3, dir.path("killed.log"));
    REQUIRE(latest_checkpoint(run).empty());
    REQUIRE(fs::exists(run + "/metrics.jsonl"));
    const CliRun r = run_cli(command + again);
    INFO(r.output);
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("no complete checkpoint") && Catch::Contains("starting the run over"));
    CHECK(loss_texts(run) == want);
    CHECK(checkpoint_step(latest_checkpoint(run)) == 40);
    fs::remove_all(run);
  }
  // --resume of a folder that never existed is a mistake, not a fresh start.
  const CliRun typo = run_cli("train --config " + config + " --run-dir " + run + "-typo --resume");
  CHECK(typo.status != 0);
  CHECK_THAT(typo.output, Catch::Contains("run-typo") && Catch::Contains("no run to resume"));
  CHECK_FALSE(fs::exists(run + "-typo"));
}

TEST_CASE("a start that fails leaves the run folder byte for byte as it was", "[trainer][bad-input]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  const std::string run = dir.path("run");
  run_training({config, run, false, {"train.steps=5"}, true, 0});
  const auto before = snapshot(run);
  REQUIRE(before.count("config.yaml"));
  REQUIRE(before.count("metrics.jsonl"));
  // Half of each dataset file, as an interrupted copy leaves it.
  for (const char* name : {"train", "eval"}) {
    const std::string whole = slurp(dir.path(std::string("data/") + name + ".h5"));
    dir.file(std::string("cut/") + name + ".h5", whole.substr(0, whole.size() / 2));
  }
  const std::vector<std::pair<std::vector<std::string>, std::string>> failing = {
      {{"train.steps=8", "train.train_data=" + dir.path("cut/train.h5")}, "cut/train.h5"},
      {{"train.steps=8", "train.eval_data=" + dir.path("cut/eval.h5")}, "cut/eval.h5"},
      {{"train.steps=8", "model.decoder.layers=3"}, "is missing"},
      {{"train.steps=8", "model.decoder.hidden=48"}, "model.safetensors"},
      {{"train.stpes=8"}, "train.stpes"},
  };
  for (const auto& [overrides, message] : failing) {
    INFO(overrides.back());
    CHECK_THROWS_WITH(run_training({config, run, true, overrides, true, 0}), Catch::Contains(message));
    CHECK(snapshot(run) == before);
  }
  CHECK_THROWS_WITH(run_training({config, run, false, {"train.steps=8"}, true, 0}), Catch::Contains("--resume"));
  CHECK(snapshot(run) == before);
  // A new run whose eval data is cut fails before step 1: no folder is made.
  CHECK_THROWS_WITH(run_training({config, dir.path("new"), false, {"train.eval_data=" + dir.path("cut/eval.h5")}, true, 0}),
                    Catch::Contains("train.eval_data") && Catch::Contains("cut/eval.h5"));
  CHECK_FALSE(fs::exists(dir.path("new")));
  // The same resume with good input goes on from step 5.
  run_training({config, run, true, {"train.steps=8"}, true, 0});
  CHECK(test::losses(run).size() == 8);
}

TEST_CASE("a corrupt newest checkpoint: resume names it and goes on from the one before, eval refuses it", "[trainer][corrupt]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  run_training({config, dir.path("fresh"), false, {}, true, 0});
  const auto want = loss_texts(dir.path("fresh"));
  const std::string run = dir.path("run");
  run_training({config, run, false, {}, true, 12});  // checkpoints at 5, 10 and 12 (keep_last 2)
  const std::string newest = latest_checkpoint(run);
  REQUIRE(checkpoint_step(newest) == 12);
  {
    std::fstream f(newest + "/model.safetensors", std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(fs::file_size(newest + "/model.safetensors") / 2));
    const char byte = static_cast<char>(f.get());
    f.seekp(static_cast<std::streamoff>(fs::file_size(newest + "/model.safetensors") / 2));
    f.put(static_cast<char>(byte ^ 0x10));
  }
  // eval (and generate) read weights through resolve_model_file.
  CHECK_THROWS_WITH(resolve_model_file(run), Catch::Contains("step_12") && Catch::Contains("model.safetensors") &&
                                                 Catch::Contains("does not match its checksum"));
  const CliRun r = run_cli("train --config " + config + " --run-dir " + run + " --resume --quiet");
  INFO(r.output);
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("step_12: model.safetensors does not match its checksum") &&
                           Catch::Contains("resuming from " + run + "/checkpoints/step_10, the newest checkpoint that verifies"));
  CHECK(loss_texts(run) == want);
  CHECK(checkpoint_step(latest_checkpoint(run)) == 20);
  CHECK_NOTHROW(verify_manifest(latest_checkpoint(run)));
}

// Hidden: tests/run_or_skip.sh smallfs runs it in its own mount namespace
// with a small tmpfs at $MESHLM_SMALL_FS.
TEST_CASE("a checkpoint that fills the disk fails by name, leaves no partial folder, and --resume goes on once space is freed",
          "[.][smallfs]") {
  const std::string small = test::small_fs();
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  run_training({config, dir.path("fresh"), false, {}, true, 0});
  const auto want = loss_texts(dir.path("fresh"));
  const std::uintmax_t checkpoint = folder_bytes(latest_checkpoint(dir.path("fresh")));
  const std::uintmax_t margin = 256 * 1024;  // config, metrics, event file, loss curve
  INFO("a checkpoint takes " << checkpoint << " bytes");
  REQUIRE(checkpoint > 2 * margin);
  // Room for the first checkpoint and half of the second.
  const std::string run = small + "/run", filler = small + "/filler";
  test::fill_leaving(filler, checkpoint + checkpoint / 2 + margin);
  CHECK_THROWS_WITH(run_training({config, run, false, {}, true, 0}),
                    Catch::Contains(run + "/checkpoints/step_10: writing the checkpoint of step 10 failed") &&
                        Catch::Contains("MB free in " + run + "/checkpoints)") && Catch::Contains("after removing the partial folder") &&
                        Catch::Contains("newest complete checkpoint is " + run + "/checkpoints/step_5") &&
                        Catch::Contains("--resume"));
  CHECK_FALSE(fs::exists(run + "/checkpoints/step_10.tmp"));
  CHECK_FALSE(fs::exists(run + "/checkpoints/step_10"));
  REQUIRE(checkpoint_step(latest_checkpoint(run)) == 5);
  CHECK_NOTHROW(verify_manifest(latest_checkpoint(run)));
  fs::remove(filler);
  run_training({config, run, true, {}, true, 0});
  CHECK(loss_texts(run) == want);
}

// A reader plotting throughput must not get zeros: a step's line carries
// tokens_per_s and s_per_step only when it measured them (log and eval steps).
TEST_CASE("metrics.jsonl: throughput on log steps only, never a zero", "[trainer][metrics]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  run_training({config, dir.path("run"), false, {"train.steps=12", "train.log_every=5", "train.eval_every=100"}, true, 0});
  std::ifstream in(dir.path("run/metrics.jsonl"));
  long step = 0;
  for (std::string line; std::getline(in, line);) {
    ++step;
    INFO(line);
    const bool measured = step % 5 == 0 || step == 12;
    CHECK((line.find("\"tokens_per_s\":") != std::string::npos) == measured);
    CHECK((line.find("\"s_per_step\":") != std::string::npos) == measured);
    CHECK(line.find("\"tokens_per_s\":0.0") == std::string::npos);
  }
  CHECK(step == 12);
}

// The run folder says how the run trains: a resume reads its config.yaml,
// and a --config beside it that sets anything otherwise is refused, naming
// the settings, before anything is written.
TEST_CASE("train --resume reads the run's own config, and refuses a --config that differs unless --override-config",
          "[trainer][resume][bad-input]") {
  TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir), run = dir.path("run");
  const std::string other = dir.file("other.yaml", "defaults: [" + config + "]\ntrain: {weight_decay: 0.5}\n");
  run_training({config, run, false, {"train.steps=4"}, true, 0});
  const std::string first_line = slurp(run + "/config.yaml").substr(0, slurp(run + "/config.yaml").find('\n'));
  CHECK_THAT(first_line, Catch::Contains(config));

  const auto before = snapshot(run);
  CHECK_THROWS_WITH(run_training({other, run, true, {"train.steps=6"}, true, 0}),
                    Catch::Contains("1 setting(s)") && Catch::Contains("train.weight_decay: 0.1") && Catch::Contains(" -> 0.5") &&
                        Catch::Contains("--override-config"));
  CHECK(snapshot(run) == before);
  CHECK_THROWS_WITH(run_training({"", dir.path("new"), false, {}, true, 0}), Catch::Contains("no --config"));

  // No --config: the run's own settings, the overrides on top; the source line kept.
  const CliRun r = run_cli("train --quiet --run-dir " + run + " --resume train.steps=6");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(test::losses(run).size() == 6);
  CHECK(slurp(run + "/config.yaml").substr(0, first_line.size() + 1) == first_line + "\n");
  CHECK(RunConfig::from_file(run + "/config.yaml", {}).train.weight_decay == 0.1);

  // --override-config: the other file's settings from here on.
  TrainRunOptions o{other, run, true, {"train.steps=8"}, true, 0};
  o.override_config = true;
  run_training(o);
  CHECK(test::losses(run).size() == 8);
  CHECK(RunConfig::from_file(run + "/config.yaml", {}).train.weight_decay == 0.5);
}

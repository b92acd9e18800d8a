// Data parallelism: two processes with per-rank batch b follow the losses of
// one process with batch 2b, on 127.0.0.1 and across two network namespaces
// (two hosts as far as the network goes, with one or two processes each),
// where a host that dies stops the other.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "core/child_process.hpp"
#include "data/dataset.hpp"
#include "data/prepare/prepare.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/distributed.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/train_config.hpp"

using namespace meshlm;
using test::TempDir;
using test::lines_of;
using test::slurp;
using test::losses;

namespace {

int run(const std::string& args) { return std::system((std::string(MESHLM_BINARY) + " " + args + " > /dev/null 2>&1").c_str()); }

// A training set whose size `ranks` divides: ranks split an epoch evenly
// only then (one process would otherwise see a last partial batch that they
// leave out).
void prepare_divisible(const TempDir& dir, long ranks) {
  for (int count = 8; count < 8 + 2 * ranks; ++count) {
    std::filesystem::remove_all(dir.path("data"));
    test::prepare_data(dir, count);
    if (DatasetReader(dir.path("data/train.h5")).size() % ranks == 0) return;
  }
  FAIL("no mesh count from 8 gives a training set divisible by " << ranks);
}

bool sh(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()) == 0; }

// Two network namespaces joined by a veth pair, 192.0.2.1 and 192.0.2.2
// (TEST-NET-1), no other link and no route out; removed with the object.
struct TwoHosts {
  std::string ns[2], dev[2];
  bool ok = false;
  TwoHosts() {
    const std::string id = std::to_string(getpid() % 100000);
    for (int h = 0; h < 2; ++h) {
      ns[h] = "meshlm-test-" + id + (h ? "b" : "a");
      dev[h] = "mlm" + id + (h ? "b" : "a");
    }
    ok = sh("ip netns add " + ns[0]) && sh("ip netns add " + ns[1]) &&
         sh("ip link add " + dev[0] + " netns " + ns[0] + " type veth peer name " + dev[1] + " netns " + ns[1]);
    for (int h = 0; ok && h < 2; ++h)
      ok = sh("ip -n " + ns[h] + " addr add 192.0.2." + std::to_string(h + 1) + "/24 dev " + dev[h]) &&
           sh("ip -n " + ns[h] + " link set " + dev[h] + " up") && sh("ip -n " + ns[h] + " link set lo up");
  }
  ~TwoHosts() {
    for (int h = 0; h < 2; ++h) sh("ip netns del " + ns[h]);  // takes the veth pair along
  }
  // `meshlm launch` for host h (`nproc` processes each), the command after `--`.
  ChildProcess launch(int h, const std::string& port, const std::vector<std::string>& command, const std::string& log,
                      int nproc = 1) const {
    std::vector<std::string> args = {"/usr/bin/env", "ip", "netns", "exec", ns[h], MESHLM_BINARY, "launch", "--nproc", std::to_string(nproc),
                                     "--nnodes", "2", "--node-rank", std::to_string(h), "--master-addr", "192.0.2.1",
                                     "--master-port", port, "--"};
    args.insert(args.end(), command.begin(), command.end());
    return spawn_child(args, log, {"GLOO_SOCKET_IFNAME=" + dev[h]});
  }
};

// -1 while running after `seconds`, else the exit code.
int wait_for(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

// Cleanup of a process a test may not find: kill(-1, ...) would signal every
// process the user owns (it once ended a training beside the suite).
void kill_found(pid_t pid, int sig) {
  if (pid > 0) kill(pid, sig);
}

// The first child process of `parent` (launch's training process).
pid_t child_of(pid_t parent) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    std::ifstream in(e.path() / "stat");
    std::string pid, name, state;
    long ppid = 0;
    if (in >> pid >> name >> state >> ppid && ppid == parent) return static_cast<pid_t>(std::stol(pid));
  }
  return -1;
}

// True once `path` has `lines` lines (a run's metrics.jsonl: steps
// logged), false after a minute.
bool wait_for_lines(const std::string& path, long lines) {
  for (int i = 0; i < 3000 && lines_of(path) < lines; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return lines_of(path) >= lines;
}

// The child of `parent` whose environment has RANK=`rank` (launch's ranks).
pid_t rank_child_of(pid_t parent, int rank) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    std::ifstream in(e.path() / "stat");
    std::string pid, name, state;
    long ppid = 0;
    if (!(in >> pid >> name >> state >> ppid) || ppid != parent) continue;
    std::ifstream env(e.path() / "environ");
    const std::string nul(1, '\0'), vars = nul + std::string(std::istreambuf_iterator<char>(env), {});
    if (vars.find(nul + "RANK=" + std::to_string(rank) + nul) != std::string::npos) return static_cast<pid_t>(std::stol(pid));
  }
  return -1;
}

}  // namespace

TEST_CASE("two processes with batch b give the losses of one process with batch 2b", "[distributed]") {
  TempDir dir;
  prepare_divisible(dir, 2);
  const std::string config = test::write_config(dir);
  const std::string common = " train.steps=5 train.log_every=1 train.eval_every=100 model.decoder.dropout=0 train.threads=1";
  REQUIRE(run("train --quiet --config " + config + " --run-dir " + dir.path("one") + common + " train.batch_size=2") == 0);
  const std::string port = std::to_string(29500 + getpid() % 2000);  // apart from parallel test runs
  REQUIRE(run("launch --nproc 2 --master-port " + port + " -- train --quiet --config " + config + " --run-dir " +
              dir.path("two") + common + " train.batch_size=1") == 0);
  const auto one = losses(dir.path("one"));
  test::check_curves_match(losses(dir.path("two")), one, 5, 1e-5);
  CHECK(one[0] != one[4]);  // the runs moved: equal losses are not trivial
  // Rank 0 alone wrote the run folder's checkpoints.
  CHECK(std::filesystem::exists(dir.path("two/checkpoints/step_5/manifest.json")));
}

// train.local_ranks: a training that starts its own ranks is the launch of
// above with batch_size split between them, one run folder, and it resumes.
TEST_CASE("train.local_ranks 2 splits batch_size between two processes it starts, and resumes", "[distributed]") {
  TempDir dir;
  prepare_divisible(dir, 2);
  const std::string config = test::write_config(dir);
  const std::string common = " train.steps=5 train.log_every=1 train.eval_every=100 train.checkpoint_every=1 model.decoder.dropout=0 "
                             "train.threads=1 train.batch_size=2";
  REQUIRE(run("train --quiet --config " + config + " --run-dir " + dir.path("one") + common) == 0);
  REQUIRE(run("train --quiet --config " + config + " --run-dir " + dir.path("ranks") + common + " train.local_ranks=2 --stop-after 3") == 0);
  CHECK(losses(dir.path("ranks")).size() == 3);
  REQUIRE(run("train --quiet --resume --run-dir " + dir.path("ranks")) == 0);  // its own config.yaml: local_ranks 2
  const auto one = losses(dir.path("one"));
  test::check_curves_match(losses(dir.path("ranks")), one, 5, 1e-5);
  CHECK(one[0] != one[4]);
  const std::string written = slurp(dir.path("ranks/config.yaml"));
  CHECK(written.find("local_ranks: 2") != std::string::npos);
  CHECK(written.find("batch_size: 2") != std::string::npos);  // the training's batch, not a rank's
  CHECK(std::filesystem::exists(dir.path("ranks/checkpoints/step_5/manifest.json")));
}

TEST_CASE("train.local_ranks auto: as many ranks as the run's threads that the batch and the data allow and one for a large decoder", "[distributed][config]") {
  TrainConfig t;
  const DecoderConfig tiny{4, 256, 4, 1024}, opt125m{12, 768, 12, 3072};
  REQUIRE(decoder_weights(tiny) == 4 * (4 * 256 * 256 + 2 * 256 * 1024));
  t.train_data = "x.h5";
  t.batch_size = 4;
  CHECK(auto_local_ranks(t, tiny, 2, 100) == 2);  // threads 0: the machine's cores
  CHECK(auto_local_ranks(t, tiny, 1, 100) == 1);
  CHECK(auto_local_ranks(t, tiny, 8, 100) == 4);  // no more ranks than samples in a batch
  CHECK(auto_local_ranks(t, opt125m, 2, 100) == 1);  // its gradients' all-reduce and AdamW outweigh the ranks' gain
  CHECK(decoder_weights(opt125m) >= kOneProcessDecoderWeights);
  t.threads = 1;
  CHECK(auto_local_ranks(t, tiny, 8, 100) == 1);  // a one-thread run stays one process
  t.threads = 3;
  CHECK(auto_local_ranks(t, tiny, 8, 100) == 2);  // the largest count up to 3 that divides 4
  t.threads = 2;
  CHECK(auto_local_ranks(t, tiny, 2, 1) == 1);  // a rank without a sample would have no epoch
  t.batch_size = 3;
  CHECK(auto_local_ranks(t, tiny, 2, 100) == 1);
  t.batch_size = 4;
  t.tokens_per_batch = 512;
  CHECK(auto_local_ranks(t, tiny, 2, 100) == 1);  // a token budget is one process's
  t.tokens_per_batch = 0;
  t.objective = "occupancy";
  CHECK(auto_local_ranks(t, tiny, 2, 100) == 1);
  for (const char* bad : {"0", "-1", "two", "2x", ""}) {
    t.local_ranks = bad;
    CHECK_THROWS_WITH(t.local_rank_count(), Catch::Contains("train.local_ranks must be auto or at least 1") &&
                                                Catch::Contains(std::string("'") + bad + "'"));
  }
  t.local_ranks = "auto";
  CHECK(t.local_rank_count() == 1);  // unresolved (in-process, or under launch): one process
}

TEST_CASE("train.local_ranks auto starts the ranks its threads allow, writes the count, and resumes with it", "[distributed]") {
  TempDir dir;
  prepare_divisible(dir, 2);
  const std::string config = test::write_config(dir);  // local_ranks left to its default, auto
  const std::string common = " train.steps=4 train.log_every=1 train.eval_every=100 train.checkpoint_every=1 model.decoder.dropout=0";
  auto ranks_written = [&](const std::string& run) {
    const std::string text = slurp(dir.path(run + "/config.yaml"));
    const std::size_t at = text.find("local_ranks: ");
    return at == std::string::npos ? std::string("(none)") : text.substr(at + 13, text.find('\n', at) - at - 13);
  };
  REQUIRE(run("train --quiet --config " + config + " --run-dir " + dir.path("one") + common) == 0);  // threads 1
  CHECK(ranks_written("one") == "1");
  REQUIRE(run("train --quiet --config " + config + " --run-dir " + dir.path("auto") + common + " train.threads=2 --stop-after 2") == 0);
  CHECK(ranks_written("auto") == "2");
  // With the same --config (auto) the resume agrees with the start's count.
  REQUIRE(run("train --quiet --resume --config " + config + " --run-dir " + dir.path("auto") + common +
              " train.threads=2 --stop-after 1") == 0);
  // With one thread auto would choose 1; the run keeps its 2 ranks.
  REQUIRE(run("train --quiet --resume --run-dir " + dir.path("auto") + " train.threads=1") == 0);
  CHECK(ranks_written("auto") == "2");
  test::check_curves_match(losses(dir.path("auto")), losses(dir.path("one")), 4, 1e-5);
}

TEST_CASE("train.local_ranks is refused with a batch it does not divide, and under a launch of another size", "[distributed][bad-input]") {
  TempDir dir;
  test::prepare_data(dir, 8);
  const std::string config = test::write_config(dir);
  const std::string log = dir.path("err.log");
  auto fails_with = [&](const std::string& args, const std::string& text) {
    const int code = std::system((std::string(MESHLM_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
    INFO(slurp(log));
    CHECK(code != 0);
    CHECK(slurp(log).find(text) != std::string::npos);
  };
  fails_with("train --quiet --config " + config + " --run-dir " + dir.path("a") + " train.local_ranks=2 train.batch_size=3",
             "train.batch_size (3) must be a multiple of train.local_ranks (2)");
  CHECK_FALSE(std::filesystem::exists(dir.path("a")));
  // auto opens the training split to count its samples: a missing one is named by its key.
  fails_with("train --quiet --config " + config + " --run-dir " + dir.path("a") + " train.train_data=" + dir.path("none.h5"),
             "train.train_data: " + dir.path("none.h5") + ": no such dataset");
  CHECK_FALSE(std::filesystem::exists(dir.path("a")));
  const std::string port = std::to_string(29500 + (getpid() + 7) % 2000);
  fails_with("launch --nproc 2 --master-port " + port + " -- train --quiet --config " + config + " --run-dir " + dir.path("b") +
                 " train.local_ranks=4 train.batch_size=4",
             "train.local_ranks 4 in a group of 2 processes");
}

TEST_CASE("torchrun variables: read, and refused when malformed", "[distributed]") {
  auto with_env = [](const char* rank, const char* world) {
    setenv("RANK", rank, 1);
    setenv("WORLD_SIZE", world, 1);
  };
  with_env("1", "2");
  const DistributedEnv e = DistributedEnv::from_environment();
  CHECK(e.rank == 1);
  CHECK(e.world_size == 2);
  with_env("3", "2");
  CHECK_THROWS_WITH(DistributedEnv::from_environment(), Catch::Contains("RANK=3"));
  with_env("one", "2");
  CHECK_THROWS_WITH(DistributedEnv::from_environment(), Catch::Contains("RANK='one'"));
  unsetenv("RANK");
  unsetenv("WORLD_SIZE");
  CHECK(DistributedEnv::from_environment().world_size == 1);
}

TEST_CASE("launch stops with the failing process's status", "[distributed]") {
  TempDir dir;
  CHECK(run("launch --nproc 2 -- train --config " + dir.path("missing.yaml") + " --run-dir " + dir.path("r")) != 0);
}

// A rank stopped with SIGSTOP (no reset, just silence): the other gives up
// after distributed.timeout_s naming the collective and the rank it waited
// for, and launch, whose SIGTERM a stopped process never acts on, kills the
// stopped rank after --grace-s and ends instead of waiting forever.
TEST_CASE("launch --nproc 2: a stopped rank times the other out, and launch kills it after the grace", "[distributed]") {
  TempDir dir;
  prepare_divisible(dir, 2);
  const std::string config = test::write_config(dir), log = dir.path("launch.log");
  const std::string port = std::to_string(33600 + getpid() % 2000);
  const ChildProcess launch = spawn_child(
      {MESHLM_BINARY, "launch", "--nproc", "2", "--master-port", port, "--grace-s", "2", "--", "train", "--quiet", "--config",
       config, "--run-dir", dir.path("run"), "train.steps=100000", "train.batch_size=1", "train.checkpoint_every=100000",
       "train.log_every=1", "train.eval_every=100000", "train.threads=1", "distributed.timeout_s=5"},
      log);
  REQUIRE(wait_for_lines(dir.path("run/metrics.jsonl"), 3));
  const pid_t stopped = rank_child_of(launch.pid, 1);
  REQUIRE(stopped > 0);
  REQUIRE(kill(stopped, SIGSTOP) == 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int exit_code = wait_for(launch.pid, 60);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (exit_code < 0) {  // do not leave them running
    kill_found(stopped, SIGKILL);
    kill_found(rank_child_of(launch.pid, 0), SIGKILL);
    kill_found(launch.pid, SIGKILL);
    wait_for(launch.pid, 10);
  }
  INFO("launch after " << waited << " s: " << slurp(log));
  CHECK(exit_code > 0);
  CHECK(waited < 5 + 2 + 15);
  CHECK_THAT(slurp(log), Catch::Contains("rank 0 of 2") && Catch::Contains("timed out after 5 s") &&
                             Catch::Contains("waiting for rank 1") && Catch::Contains("rank 1 (pid " + std::to_string(stopped)) &&
                             Catch::Contains("killing it"));
}

// Hidden ([.netns]): ctest runs it through tests/run_or_skip.sh, which
// reports a skip where network namespaces cannot be made.
TEST_CASE("two hosts (network namespaces): the losses of one process, and a dead or silent host stops the other",
          "[.netns][distributed][two-hosts]") {
  TwoHosts hosts;
  REQUIRE(hosts.ok);
  TempDir dir;
  prepare_divisible(dir, 4);
  const std::string config = test::write_config(dir);
  const std::vector<std::string> common = {"train.log_every=1", "train.eval_every=100", "model.decoder.dropout=0",
                                           "train.threads=1"};
  auto train = [&](const std::string& run, std::vector<std::string> extra) {
    std::vector<std::string> c = {"train", "--quiet", "--config", config, "--run-dir", run};
    c.insert(c.end(), common.begin(), common.end());
    c.insert(c.end(), extra.begin(), extra.end());
    return c;
  };
  const std::string port = std::to_string(31500 + getpid() % 2000);
  // One process per host with batch 1, then two per host (four ranks, which
  // two ranks would not match): the losses of one process with the combined
  // batch. Both hosts' processes see the same folder, as machines sharing a
  // file system would.
  for (const int per_host : {1, 2}) {
    const std::string batch = std::to_string(2 * per_host), name = "hosts-x" + std::to_string(per_host);
    INFO(per_host << " processes per host");
    REQUIRE(run("train --quiet --config " + config + " --run-dir " + dir.path("one-" + name) + " train.steps=5 " +
                "train.batch_size=" + batch + " train.log_every=1 train.eval_every=100 model.decoder.dropout=0 train.threads=1") == 0);
    const auto cmd = train(dir.path(name), {"train.steps=5", "train.batch_size=1"});
    const ChildProcess a = hosts.launch(0, port, cmd, dir.path(name + "-a.log"), per_host),
                       b = hosts.launch(1, port, cmd, dir.path(name + "-b.log"), per_host);
    const int ea = wait_for(a.pid, 300), eb = wait_for(b.pid, 60);
    {
      std::ifstream la(dir.path(name + "-a.log")), lb(dir.path(name + "-b.log"));
      INFO("host a: " << std::string(std::istreambuf_iterator<char>(la), {}) << "\nhost b: "
                      << std::string(std::istreambuf_iterator<char>(lb), {}));
      REQUIRE(ea == 0);
      REQUIRE(eb == 0);
    }
    const auto one = losses(dir.path("one-" + name));
    test::check_curves_match(losses(dir.path(name)), one, 5, 1e-5);
    CHECK(one[0] != one[4]);
  }

  // A long run; host b's training process is killed after a few steps.
  const auto long_cmd = train(dir.path("long"), {"train.steps=100000", "train.batch_size=1", "train.checkpoint_every=100000"});
  const ChildProcess a2 = hosts.launch(0, port, long_cmd, dir.path("a2.log")),
                     b2 = hosts.launch(1, port, long_cmd, dir.path("b2.log"));
  REQUIRE(wait_for_lines(dir.path("long/metrics.jsonl"), 3));
  const pid_t victim = child_of(b2.pid);
  REQUIRE(victim > 0);
  REQUIRE(kill(victim, SIGKILL) == 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int survivor = wait_for(a2.pid, 60);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (survivor < 0) {  // do not leave it running
    kill_found(child_of(a2.pid), SIGKILL);
    wait_for(a2.pid, 10);
  }
  std::ifstream la(dir.path("a2.log"));
  const std::string log_a(std::istreambuf_iterator<char>(la), {});
  INFO("host a after " << took << " s: " << log_a);
  CHECK(survivor > 0);  // ended (not -1, still running), and not with success
  CHECK_THAT(log_a, Catch::Contains("rank 0 of 2") && Catch::Contains("failed"));
  CHECK(wait_for(b2.pid, 30) == 128 + SIGKILL);

  // Host b's process stopped (SIGSTOP: no reset, just silence), then host
  // b's link taken down: host a gives up after distributed.timeout_s plus a
  // few seconds, naming the rank and the collective.
  for (const char* fault : {"sigstop", "link-down"}) {
    INFO(fault);
    const std::string run = dir.path(std::string("silent-") + fault), log_a3 = run + "-a.log";
    auto silent_cmd = train(run, {"train.steps=100000", "train.batch_size=1", "train.checkpoint_every=100000",
                                  "distributed.timeout_s=10"});
    const ChildProcess a3 = hosts.launch(0, port, silent_cmd, log_a3), b3 = hosts.launch(1, port, silent_cmd, run + "-b.log");
    REQUIRE(wait_for_lines(run + "/metrics.jsonl", 3));
    const pid_t silent = child_of(b3.pid);
    REQUIRE(silent > 0);
    if (std::string(fault) == "sigstop") REQUIRE(kill(silent, SIGSTOP) == 0);
    else REQUIRE(sh("ip -n " + hosts.ns[1] + " link set " + hosts.dev[1] + " down"));
    const auto t1 = std::chrono::steady_clock::now();
    const int exit_a = wait_for(a3.pid, 40);
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    if (exit_a < 0) {
      kill_found(child_of(a3.pid), SIGKILL);
      wait_for(a3.pid, 10);
    }
    kill_found(silent, SIGKILL);
    wait_for(b3.pid, 30);
    if (std::string(fault) == "link-down") sh("ip -n " + hosts.ns[1] + " link set " + hosts.dev[1] + " up");
    std::ifstream la3(log_a3);
    const std::string log(std::istreambuf_iterator<char>(la3), {});
    INFO("host a after " << waited << " s: " << log);
    CHECK(exit_a > 0);
    CHECK(waited < 10 + 15);
    CHECK_THAT(log, Catch::Contains("rank 0 of 2") && Catch::Contains("timed out after 10 s") &&
                        Catch::Contains("waiting for rank 1") && Catch::Contains("all-reduce"));
  }
}

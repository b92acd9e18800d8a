#include "sweep/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include <signal.h>

#include "core/atomic_file.hpp"
#include "core/checkpoint_folder.hpp"
#include "core/child_process.hpp"
#include "core/config_reader.hpp"
#include "core/error.hpp"
#include "core/number_format.hpp"
#include "core/reference_pick.hpp"
#include "core/run_folder.hpp"
#include "core/settings_table.hpp"
#include "sweep/sweep_rows.hpp"
#include "sweep/sweep_table.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/train_config.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

SweepEval read_eval(ConfigReader r, const SweepEval& defaults) {
  SweepEval e = defaults;
  read_settings(r, [&](auto&& f) { SweepEval::for_each_setting(e, f); });
  MESHLM_CHECK(e.limit >= 0 && e.samples > 0 && e.faces_scale > 0 && e.points >= 0 && e.candidates >= 1,
               r.where("eval") << ": limit, samples, faces_scale, points, candidates out of range");
  MESHLM_CHECK(is_reference_pick(e.reference),
               r.where("eval") << ": reference must be " << kReferencePicks << ", got '" << e.reference << "'");
  MESHLM_CHECK(is_retrieval_fit(e.retrieval_fit),
               r.where("eval") << ": retrieval_fit must be " << kRetrievalFits << ", got '" << e.retrieval_fit << "'");
  MESHLM_CHECK(e.retrieval_fit == "none" || !e.retrieval.empty(),
               r.where("eval") << ": retrieval_fit " << e.retrieval_fit << " fits the retrieved mesh: set retrieval too");
  return e;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : " ") + s;
  return out;
}

SweepReference read_reference(ConfigReader r) {
  SweepReference ref;
  ref.source = r.get("source", std::string());
  std::vector<ConfigReader> rows = r.children("rows");
  MESHLM_CHECK(rows.empty() || !ref.source.empty(), r.where("source") << ": reference rows need a source");
  for (auto& row : rows) {
    SweepReferenceRow x;
    x.name = row.require<std::string>("name");
    const double blank = SweepReferenceRow::kBlank;
    x.cd = row.get("cd", blank);
    x.ecd = row.get("ecd", blank);
    x.nc = row.get("nc", blank);
    x.num_v = row.get("num_v", blank);
    x.num_f = row.get("num_f", blank);
    x.v_ratio = row.get("v_ratio", blank);
    x.f_ratio = row.get("f_ratio", blank);
    x.s_ratio = row.get("s_ratio", blank);
    x.perplexity = row.get("perplexity", blank);
    ref.rows.push_back(x);
  }
  return ref;
}


// One unit of work: train a run, or evaluate a variant once its run is done.
struct Job {
  bool train = false;
  std::string run;      // runs/<run>
  std::size_t variant = 0;
  std::vector<std::string> args;
  std::string log;
  bool started = false, finished = false, failed = false;
  ChildExit exit;
};


// Mean seconds of the jobs of one kind finished so far.
struct JobTimes {
  double seconds = 0;
  long count = 0;
  void add(double s) {
    seconds += s;
    ++count;
  }
};

// "  [k of n jobs done, ETA T s]": the jobs not yet finished at the mean time
// of their kind so far, spread over the parallel slots; no ETA while a kind
// left to run has no finished job to go by.
std::string sweep_eta(const std::vector<Job>& jobs, const JobTimes& trained, const JobTimes& evaluated, int parallel) {
  long done = 0;
  double left = 0;
  bool known = true;
  for (const Job& j : jobs) {
    if (j.finished) {
      ++done;
      continue;
    }
    const JobTimes& t = j.train ? trained : evaluated;
    if (t.count == 0) known = false;
    else left += t.seconds / static_cast<double>(t.count);
  }
  std::string out = "  [" + std::to_string(done) + " of " + std::to_string(jobs.size()) + " jobs done";
  if (done < static_cast<long>(jobs.size()) && known)
    out += ", ETA " + std::to_string(static_cast<long>(left / std::max(1, parallel))) + " s";
  return out + "]";
}

// Signals: passed on to the running children, and no new child starts.
constexpr int kMaxChildren = 256;
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_children[kMaxChildren];  // pids; 0 = free slot
void on_signal(int sig) {
  g_stop = 1;
  for (int i = 0; i < kMaxChildren; ++i)
    if (g_children[i] > 0) kill(static_cast<pid_t>(g_children[i]), sig);
}
void remember_child(pid_t pid, bool running) {
  for (int i = 0; i < kMaxChildren; ++i)
    if (running ? g_children[i] == 0 : g_children[i] == pid) {
      g_children[i] = running ? pid : 0;
      return;
    }
}

// Installs the handlers for the sweep's lifetime (SA_RESTART: waits go on).
struct SignalForwarding {
  struct sigaction old_int {}, old_term {};
  SignalForwarding() {
    g_stop = 0;
    for (int i = 0; i < kMaxChildren; ++i) g_children[i] = 0;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~SignalForwarding() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

// Finished means the newest checkpoint spent the budget (its last step or its
// token budget): a training stopped by a signal also exits with status 0.
bool training_complete(const fs::path& run_dir, const SweepVariant& v) {
  const RunFolder::Progress p = RunFolder::at(run_dir).progress();
  return p.step >= v.train_steps || (v.train_max_tokens > 0 && p.tokens >= v.train_max_tokens);
}

}  // namespace

SweepConfig SweepConfig::from_file(const std::string& path) {
  ConfigReader root = ConfigReader::from_file(path);
  ConfigReader r = root.child("sweep");
  SweepConfig c;
  c.source = path;
  const std::string base = r.require<std::string>("base");
  c.base = (fs::path(path).parent_path() / base).lexically_normal().string();
  MESHLM_CHECK(fs::exists(c.base), r.where("base") << ": " << c.base << ": no such run config");
  c.out = r.get("out", "sweeps-out/" + fs::path(path).stem().string());
  c.train = r.get("train", std::vector<std::string>{});
  const SweepEval eval_defaults = read_eval(r.child("eval"), SweepEval{});
  std::vector<ConfigReader> variants = r.children("variants");
  MESHLM_CHECK(!variants.empty(), r.where("variants") << ": a sweep needs at least one variant");
  std::map<std::string, int> names;
  for (auto& v : variants) {
    SweepVariant variant;
    variant.name = v.require<std::string>("name");
    MESHLM_CHECK(!variant.name.empty() && variant.name.find('/') == std::string::npos,
                 v.where("name") << ": a variant name must be a non-empty file name");
    MESHLM_CHECK(names[variant.name]++ == 0, v.where("name") << ": variant '" << variant.name << "' appears twice");
    variant.train = v.get("train", std::vector<std::string>{});
    variant.eval = read_eval(v.child("eval"), eval_defaults);
    c.variants.push_back(variant);
  }
  c.reference = read_reference(r.child("reference"));
  root.finish();
  // Every variant's run config must resolve before anything runs.
  for (auto& v : c.variants) {
    std::vector<std::string> overrides = c.train;
    overrides.insert(overrides.end(), v.train.begin(), v.train.end());
    try {
      const RunConfig run = RunConfig::from_file(c.base, overrides);
      if (v.eval.data.empty()) v.eval.data = run.train.eval_data;
      if (v.eval.retrieval == "train") v.eval.retrieval = run.train.train_data;
      // The encoder sees as many points as in training unless told otherwise.
      if (v.eval.points == 0) v.eval.points = run.train.points;
      v.train_steps = run.train.steps;
      v.train_max_tokens = run.train.max_tokens;
    } catch (const Error& e) {
      MESHLM_FAIL(path << ": variant '" << v.name << "': " << e.what());
    }
    MESHLM_CHECK(!v.eval.data.empty(), path << ": variant '" << v.name << "': no eval data (sweep.eval.data or the run's train.eval_data)");
  }
  return c;
}

namespace {

// The sweep's child jobs: one training per distinct set of train overrides
// (named after its first variant) unless finished, one evaluation per
// variant unless its summary exists.
struct SweepPlan {
  std::vector<Job> jobs;
  std::map<std::string, std::size_t> train_job;  // run -> its training job
  std::vector<std::string> run_of_variant;
};

SweepPlan plan_jobs(const SweepConfig& c, const SweepOptions& o, int threads) {
  const fs::path out(c.out);
  SweepPlan plan;
  auto& jobs = plan.jobs;
  auto& train_job = plan.train_job;
  auto& run_of_variant = plan.run_of_variant;
  // The trainings that the chosen variants (--variants; all by default) need.
  std::set<std::string> needed;
  for (std::size_t i = 0; i < c.variants.size(); ++i)
    if (o.chosen(c.variants[i].name)) needed.insert(join(c.variants[i].train));
  std::map<std::string, std::string> run_of_overrides;
  for (std::size_t i = 0; i < c.variants.size(); ++i) {
    const SweepVariant& v = c.variants[i];
    const std::string key = join(v.train);
    if (!run_of_overrides.count(key)) {
      const std::string run = v.name;
      run_of_overrides[key] = run;
      const fs::path dir = out / "runs" / run;
      if (!needed.count(key)) {
        // Not asked for: neither trained nor checked.
      } else if (fs::exists(dir / "done.json")) {
        // A finished run of another length (the base config changed since) would
        // be evaluated as if it were this sweep's.
        const long trained = RunFolder::at(dir).progress().step;
        MESHLM_CHECK(training_complete(dir, v) && (v.train_max_tokens > 0 || trained == v.train_steps),
                     dir.string() << ": finished with " << trained << " steps, but variant '" << v.name << "' now asks for "
                                  << v.train_steps << " steps" << (v.train_max_tokens > 0 ? " or " + std::to_string(v.train_max_tokens) + " tokens" : "")
                                  << "; move the run away or set sweep.out to a new folder");
      } else {
        Job j;
        j.train = true;
        j.run = run;
        j.variant = i;
        j.args = {o.meshlm, "train", "--config", c.base, "--run-dir", dir.string(), "--quiet"};
        if (!latest_checkpoint(dir.string()).empty()) {
          j.args.push_back("--resume");
        } else if (fs::exists(dir)) {
          // Logs of a run that never reached a checkpoint: kept aside, not deleted.
          move_into_place(dir, dir.string() + ".incomplete-" + std::to_string(std::time(nullptr)));
        }
        for (const auto& s : c.train) j.args.push_back(s);
        for (const auto& s : v.train) j.args.push_back(s);
        j.args.push_back("train.threads=" + std::to_string(threads));
        j.log = (out / "runs" / (run + ".train.log")).string();
        train_job[run] = jobs.size();
        jobs.push_back(j);
      }
    }
    run_of_variant.push_back(run_of_overrides[key]);
  }
  for (std::size_t i = 0; i < c.variants.size(); ++i) {
    const SweepVariant& v = c.variants[i];
    const fs::path dir = out / "variants" / v.name;
    if (!o.chosen(v.name) || fs::exists(dir / "summary.json")) continue;
    Job j;
    j.run = run_of_variant[i];
    j.variant = i;
    j.args = {o.meshlm, "eval", "--checkpoint", (out / "runs" / j.run).string(), "--data", v.eval.data, "--out", dir.string(),
              "--quiet", "--limit", std::to_string(v.eval.limit), "--samples", std::to_string(v.eval.samples),
              "--faces-scale", format_fixed(v.eval.faces_scale, 4), "--seed", std::to_string(v.eval.seed), "--threads",
              std::to_string(threads), "--num-points", std::to_string(v.eval.points)};
    if (v.eval.greedy) j.args.push_back("--greedy");
    if (v.eval.candidates != 1) j.args.insert(j.args.end(), {"--candidates", std::to_string(v.eval.candidates)});
    if (!v.eval.retrieval.empty()) j.args.insert(j.args.end(), {"--retrieval", v.eval.retrieval});
    if (v.eval.reference != "nearest") j.args.insert(j.args.end(), {"--reference", v.eval.reference});
    if (v.eval.retrieval_fit != "none") j.args.insert(j.args.end(), {"--retrieval-fit", v.eval.retrieval_fit});
    j.log = (out / "variants" / (v.name + ".eval.log")).string();
    jobs.push_back(j);
  }
  return plan;
}

// Runs the plan, at most --parallel children at once; an evaluation waits
// for its run. Returns the children's seconds.
double run_jobs(SweepPlan& plan, const SweepConfig& c, const SweepOptions& o) {
  const fs::path out(c.out);
  auto& jobs = plan.jobs;
  const auto& train_job = plan.train_job;
  const auto& run_of_variant = plan.run_of_variant;
  std::vector<ChildProcess> running;
  std::map<pid_t, std::size_t> job_of_pid;
  auto run_ready = [&](const Job& j) {
    if (j.train) return true;
    auto t = train_job.find(j.run);
    return t == train_job.end() || jobs[t->second].finished;
  };
  auto run_failed = [&](const Job& j) {
    auto t = train_job.find(j.run);
    return !j.train && t != train_job.end() && jobs[t->second].failed;
  };
  double child_seconds = 0;
  // Evaluations first: a variant's rows appear as soon as its run is done,
  // not after every training of the sweep.
  std::vector<std::size_t> order;
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t k = 0; k < jobs.size(); ++k)
      if (jobs[k].train == (pass == 1)) order.push_back(k);
  const SignalForwarding forwarding;
  JobTimes trained, evaluated;  // of the jobs this invocation ran
  for (;;) {
    for (std::size_t k : order) {
      if (static_cast<int>(running.size()) >= o.parallel || g_stop) break;
      Job& j = jobs[k];
      if (j.started) continue;
      if (run_failed(j)) {
        j.started = j.finished = j.failed = true;
        continue;
      }
      if (!run_ready(j)) continue;
      if (!o.quiet) std::printf("sweep: start %s %s (log %s)\n", j.train ? "train" : "eval",
                                j.train ? j.run.c_str() : c.variants[j.variant].name.c_str(), j.log.c_str());
      std::fflush(stdout);
      running.push_back(spawn_child(j.args, j.log));
      remember_child(running.back().pid, true);
      job_of_pid[running.back().pid] = k;
      j.started = true;
    }
    if (running.empty()) break;
    const ChildExit e = wait_any(&running);
    remember_child(e.pid, false);
    Job& j = jobs[job_of_pid[e.pid]];
    j.exit = e;
    j.finished = true;
    j.failed = e.exit_code != 0 ||
               (j.train && !training_complete(out / "runs" / j.run, c.variants[j.variant]));
    child_seconds += e.seconds;
    if (j.train && !j.failed) {
      nlohmann::json done = {{"seconds", e.seconds}, {"peak_mb", e.peak_mb}};
      write_file_atomically(out / "runs" / j.run / "done.json", done.dump(2) + "\n");
    }
    if (!j.train && !j.failed) {
      nlohmann::json done = {{"seconds", e.seconds}, {"peak_mb", e.peak_mb}};
      write_file_atomically(out / "variants" / c.variants[j.variant].name / "eval_process.json", done.dump(2) + "\n");
      write_tables(c, out, collect_rows(c, out, run_of_variant), "\n(sweep in progress)\n");
    }
    (j.train ? trained : evaluated).add(e.seconds);
    if (!o.quiet) std::printf("sweep: %s %s %s in %.0f s (peak %.0f MB)%s\n", j.train ? "train" : "eval",
                              j.train ? j.run.c_str() : c.variants[j.variant].name.c_str(),
                              !j.failed ? "finished"
                              : e.exit_code == 0 ? ("stopped before its last step (see " + j.log + ")").c_str()
                                                 : ("FAILED (exit " + std::to_string(e.exit_code) + ", see " + j.log + ")").c_str(),
                              e.seconds, e.peak_mb, sweep_eta(jobs, trained, evaluated, o.parallel).c_str());
    std::fflush(stdout);
  }
  return child_seconds;
}

}  // namespace

SweepResult run_sweep(const SweepOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  const SweepConfig c = SweepConfig::from_file(o.config);
  std::string names;
  for (const auto& v : c.variants) names += (names.empty() ? "" : ", ") + v.name;
  for (const std::string& name : o.variants)
    MESHLM_CHECK(std::any_of(c.variants.begin(), c.variants.end(), [&](const SweepVariant& v) { return v.name == name; }),
                 "sweep " << c.source << ": --variants: no variant named '" << name << "' (its variants: " << names << ")");
  MESHLM_CHECK(o.parallel >= 1 && o.parallel <= kMaxChildren, "sweep: --parallel must be in 1.." << kMaxChildren);
  const fs::path out(c.out);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  fs::create_directories(out / "variants", ec);
  MESHLM_CHECK(!ec, c.out << ": cannot create the sweep folder: " << ec.message());
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  const int threads = o.threads > 0 ? o.threads : std::max(1, cores / o.parallel);
  SweepPlan plan = plan_jobs(c, o, threads);
  const double child_seconds = run_jobs(plan, c, o);
  const auto& run_of_variant = plan.run_of_variant;

  SweepResult result;
  result.rows = collect_rows(c, out, run_of_variant);
  // Variants left out by --variants are in the tables as they stand, not failures.
  std::vector<std::string> failures;
  for (const SweepRow& row : result.rows)
    if (!row.ok && o.chosen(row.name)) failures.push_back(row.name + ": " + row.error);
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  result.child_seconds = child_seconds;
  std::ostringstream footer;
  footer << "\nSweep " << c.source << " (base " << c.base << "): " << format_fixed(result.wall_seconds, 1) << " s wall, "
         << format_fixed(child_seconds, 1) << " s in training and evaluation processes run by this invocation, parallel "
         << o.parallel << ", " << threads << " threads each.\n";
  result.table_md = sweep_table_markdown(result.rows, c.reference) + footer.str();
  result.table_csv = sweep_table_csv(result.rows);
  write_tables(c, out, result.rows, footer.str());
  MESHLM_CHECK(!g_stop, "sweep " << c.source << ": interrupted by a signal; finished trainings and evaluations are kept "
                                   "and the interrupted ones saved a checkpoint: run the same command again to resume");
  if (!failures.empty()) {
    std::string msg;
    for (const auto& f : failures) msg += "\n  " + f;
    MESHLM_FAIL("sweep " << c.source << ": " << failures.size() << " variant(s) failed (table written to "
                         << (out / "results.md").string() << "):" << msg);
  }
  return result;
}

}  // namespace meshlm

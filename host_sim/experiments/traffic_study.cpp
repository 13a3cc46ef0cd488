// A traffic study cell over seeds, and the merge of shards (host_sim/experiments/traffic_study.hpp).
#include "host_sim/experiments/traffic_study.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "host_sim/experiments/traffic_report.hpp"
#include "host_sim/loop/run_files.hpp"
#include "host_sim/sumo/sumo_library.hpp"

namespace hlad::sim {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string episode_dir(const std::string& out, int seed) {
  return out + "/" + std::to_string(seed);
}

std::vector<std::string> read_lines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// SUMO's own error lines in a log it wrote ("Error: ..." and their continuation lines).
std::string sumo_errors(const std::string& log) {
  std::string out;
  bool in_error = false;
  for (const std::string& line : read_lines(log)) {
    if (line.rfind("Error: ", 0) == 0) {
      in_error = true;
    } else if (line.rfind("Warning: ", 0) == 0 || line.rfind("Quitting", 0) == 0) {
      in_error = false;
    }
    if (in_error) out += (out.empty() ? "" : " ") + line;
  }
  return out;
}

// What one finished episode left for the study.
struct Outcome {
  bool ok = false;
  std::string error;
  std::string row;
  std::vector<std::string> lane_changes;
  double wall_s = 0.0;
};

bool write_outcome_files(const std::string& dir, const EpisodeResult& r) {
  std::string lc = std::string(kLaneChangeHeader) + "\n";
  for (const std::string& row : r.lane_change_rows) lc += row + "\n";
  return make_dirs(dir) &&
         write_text(dir + "/episode.csv", std::string(kSummaryHeader) + "\n" + r.summary_row + "\n") &&
         write_text(dir + "/lane_changes.csv", lc);
}

Outcome read_outcome(const std::string& dir) {
  Outcome o;
  const std::vector<std::string> row = read_lines(dir + "/episode.csv");
  if (row.size() != 2) {
    o.error = dir + "/episode.csv: missing or incomplete";
    return o;
  }
  o.ok = true;
  o.row = row[1];
  const std::vector<std::string> lcs = read_lines(dir + "/lane_changes.csv");
  o.lane_changes.assign(lcs.size() > 1 ? lcs.begin() + 1 : lcs.end(), lcs.end());
  return o;
}

// The child process of one in-process episode: SUMO's messages go to DIR/<seed>/sumo.log.
[[noreturn]] void episode_child(const EpisodeOptions& eo) {
  const std::string log = eo.out_dir + "/sumo.log";
  const int fd = make_dirs(eo.out_dir) ? ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644) : -1;
  if (fd >= 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
  }
  std::string err;
  std::unique_ptr<SumoApi> api = open_sumo(SumoLink::kInProcess, &err);
  EpisodeResult r;
  if (api != nullptr) {
    r = run_episode(*api, eo);
    api->close();
  } else {
    r.error = err;
  }
  std::fflush(nullptr);
  if (r.error.empty() && write_outcome_files(eo.out_dir, r)) ::_exit(0);
  const std::string sumo = sumo_errors(log);
  const std::string why = sumo.empty() ? r.error : "SUMO: " + sumo;
  write_text(eo.out_dir + "/error.txt", (why.empty() ? "cannot write the episode's files" : why) + "\n");
  ::_exit(1);
}

// Progress on stderr: one line per finished episode with the ETA.
class StudyProgress {
 public:
  StudyProgress(bool on, std::string name, int total) : on_(on), name_(std::move(name)), total_(total) {}
  void done(int seed, double episode_s, double wall_s) {
    ++done_;
    sim_s_ += episode_s, wall_sum_ += wall_s;
    if (!on_) return;
    const double elapsed = since(t0_);
    const double eta = elapsed / done_ * (total_ - done_);
    std::fprintf(stderr, "traffic %s: seed %d done (%d/%d), %.1f s elapsed, ETA %.0f s, %.0fx real time\n",
                 name_.c_str(), seed, done_, total_, elapsed, eta, episode_s / wall_s);
  }
  // The speed of the episodes (warm-up included in their wall time) and of the study.
  std::string summary(int jobs) const {
    char b[256];
    std::snprintf(
        b, sizeof b,
        "traffic %s: %d episodes, %.0f simulated s in %.1f s wall (%d job%s); each episode %.0fx real "
        "time, the study %.0fx",
        name_.c_str(), done_, sim_s_, since(t0_), jobs, jobs == 1 ? "" : "s",
        wall_sum_ > 0 ? sim_s_ / wall_sum_ : 0.0, sim_s_ / std::max(since(t0_), 1e-9));
    return b;
  }
  double wall() const { return since(t0_); }
  double wall_sum() const { return wall_sum_; }
  double simulated() const { return sim_s_; }

 private:
  bool on_;
  std::string name_;
  int total_, done_ = 0;
  double sim_s_ = 0.0, wall_sum_ = 0.0;
  Clock::time_point t0_ = Clock::now();
};

int fail(const std::string& what) {
  std::fprintf(stderr, "hlad-sim traffic: %s\n", what.c_str());
  return 1;
}

// In-process episodes, up to `jobs` child processes at a time.
bool run_forked(const TrafficStudyOptions& o, StudyProgress* progress, std::map<int, Outcome>* outcomes) {
  std::map<pid_t, std::pair<int, Clock::time_point>> running;
  int next = o.seed_from;
  bool failed = false;
  while ((next <= o.seed_to && !failed) || !running.empty()) {
    while (!failed && next <= o.seed_to && static_cast<int>(running.size()) < o.jobs) {
      EpisodeOptions eo = o.episode;
      eo.seed = next;
      eo.out_dir = episode_dir(o.out_dir, next);
      std::remove((eo.out_dir + "/episode.csv").c_str());
      std::remove((eo.out_dir + "/error.txt").c_str());
      std::fflush(nullptr);
      const pid_t pid = ::fork();
      if (pid < 0) {
        (*outcomes)[next].error = std::string("fork: ") + std::strerror(errno);
        failed = true;
        break;
      }
      if (pid == 0) episode_child(eo);
      running[pid] = {next++, Clock::now()};
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const int seed = it->second.first;
    const double wall = since(it->second.second);
    running.erase(it);
    const std::string dir = episode_dir(o.out_dir, seed);
    Outcome out;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      out = read_outcome(dir);
    } else if (WIFEXITED(status)) {
      const std::vector<std::string> why = read_lines(dir + "/error.txt");
      out.error = why.empty() ? "the episode failed without a message" : why[0];
    } else {
      out.error = "the episode's process died (signal " + std::to_string(WTERMSIG(status)) + "); see " + dir +
                  "/sumo.log";
    }
    out.wall_s = wall;
    failed = failed || !out.ok;
    if (out.ok) progress->done(seed, o.episode.duration_s, wall);
    (*outcomes)[seed] = out;
  }
  return !failed;
}

// After a TraCI failure: the same episode's start in this process's SUMO, for SUMO's own message.
std::string explain_in_process(EpisodeOptions eo) {
  char tmpl[] = "/tmp/hlad-traffic-check-XXXXXX";
  const char* dir = ::mkdtemp(tmpl);
  if (dir == nullptr) return "";
  eo.out_dir = dir;
  eo.duration_s = kSumoStep;  // the warm-up and the insertion are what can fail
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) episode_child(eo);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::vector<std::string> why = read_lines(std::string(dir) + "/error.txt");
  for (const char* f : {"/error.txt", "/sumo.log", "/episode.csv", "/lane_changes.csv", "/trajectory.csv",
                        "/metrics.json", "/can.log"}) {
    std::remove((std::string(dir) + f).c_str());
  }
  ::rmdir(dir);
  return why.empty() ? "" : why[0];
}

// Episodes one after the other through a SUMO server (each a fresh load of the same options).
bool run_traci(const TrafficStudyOptions& o, StudyProgress* progress, std::map<int, Outcome>* outcomes) {
  const std::string where = o.traci_host + ":" + std::to_string(o.traci_port);
  Outcome& first = (*outcomes)[o.seed_from];
  std::string err;
  std::unique_ptr<SumoApi> api = open_sumo(SumoLink::kTraci, &err);
  if (api == nullptr) {
    first.error = err;
    return false;
  }
  // One attempt (a probe of our own would take the server's only client slot).
  api->connect(o.traci_host, o.traci_port);
  if (!api->ok()) {
    first.error = "--traci " + where + ": no SUMO server answers there (libtraci: " + api->error() +
                  "); start one with sumo-gui --start --remote-port " + std::to_string(o.traci_port) +
                  " -c build/sumo/road.sumocfg";
    return false;
  }
  for (int seed = o.seed_from; seed <= o.seed_to; ++seed) {
    EpisodeOptions eo = o.episode;
    eo.seed = seed;
    eo.out_dir = episode_dir(o.out_dir, seed);
    eo.gui_start = true;
    const Clock::time_point t0 = Clock::now();
    const EpisodeResult r = run_episode(*api, eo);
    Outcome& out = (*outcomes)[seed];
    out.wall_s = since(t0);
    if (!r.error.empty()) {
      const std::string sumo = explain_in_process(eo);
      out.error = "--traci " + where + ": " + r.error +
                  (sumo.empty() ? "" : "; the same options in-process: " + sumo);
      return false;
    }
    if (!write_outcome_files(eo.out_dir, r)) {
      out.error = eo.out_dir + ": cannot write (" + std::strerror(errno) + ")";
      return false;
    }
    out.ok = true;
    out.row = r.summary_row;
    out.lane_changes = r.lane_change_rows;
    progress->done(seed, o.episode.duration_s, out.wall_s);
  }
  api->close();
  return true;
}

bool write_summary(const std::string& dir, const std::vector<std::string>& rows,
                   const std::vector<std::string>& lcs) {
  std::string s = std::string(kSummaryHeader) + "\n", l = std::string(kLaneChangeHeader) + "\n";
  for (const std::string& r : rows) s += r + "\n";
  for (const std::string& r : lcs) l += r + "\n";
  // The summary appears complete or not at all: written aside, then renamed.
  const std::string part = dir + "/summary.csv.part";
  return write_text(dir + "/lane_changes.csv", l) && write_text(part, s) &&
         std::rename(part.c_str(), (dir + "/summary.csv").c_str()) == 0;
}

}  // namespace

int run_traffic_study(const TrafficStudyOptions& o) {
  if (!make_dirs(o.out_dir))
    return fail("--out " + o.out_dir + ": cannot create (" + std::strerror(errno) + ")");
  std::remove((o.out_dir + "/summary.csv").c_str());
  std::remove((o.out_dir + "/lane_changes.csv").c_str());
  std::string err;
  if (o.traci_port == 0 && open_sumo(SumoLink::kInProcess, &err) == nullptr) return fail(err);
  StudyProgress progress(o.progress, cell_name(o.episode.cell), o.seed_to - o.seed_from + 1);
  std::map<int, Outcome> outcomes;
  const bool ok = o.traci_port > 0 ? run_traci(o, &progress, &outcomes) : run_forked(o, &progress, &outcomes);
  if (!ok) {
    for (const auto& [seed, out] : outcomes) {
      if (!out.ok && !out.error.empty()) return fail("seed " + std::to_string(seed) + ": " + out.error);
    }
    return fail("an episode failed");
  }
  std::vector<std::string> rows, lcs;
  for (const auto& [seed, out] : outcomes) {
    rows.push_back(out.row);
    lcs.insert(lcs.end(), out.lane_changes.begin(), out.lane_changes.end());
  }
  if (!write_summary(o.out_dir, rows, lcs)) {
    return fail(o.out_dir + "/summary.csv: cannot write (" + std::strerror(errno) + ")");
  }
  char timing[160];
  std::snprintf(timing, sizeof timing,
                "episodes,simulated_s,wall_s,episode_wall_sum_s,jobs\n%zu,%.1f,%.3f,%.3f,%d\n", rows.size(),
                progress.simulated(), progress.wall(), progress.wall_sum(), o.jobs);
  write_text(o.out_dir + "/timing.csv", timing);
  std::string table;
  if (traffic_report(o.out_dir, o.plots, &table, &err) != 0) return fail(err);
  std::printf("%s", table.c_str());
  std::fprintf(stderr, "%s\n", progress.summary(o.jobs).c_str());
  return 0;
}

int merge_traffic_studies(const std::vector<std::string>& dirs, const std::string& out, bool plots) {
  std::map<std::pair<std::string, int>, std::string> rows;  // (cell, seed) -> row
  std::map<std::pair<std::string, int>, std::vector<std::string>> lcs;
  double sim = 0.0, wall_sum = 0.0;
  // A stale joined summary must not outlive a failed merge (unless it is one of the shards).
  if (std::find(dirs.begin(), dirs.end(), out) == dirs.end()) std::remove((out + "/summary.csv").c_str());
  for (const std::string& d : dirs) {
    const std::vector<std::string> s = read_lines(d + "/summary.csv");
    if (s.empty() || s[0] != kSummaryHeader) {
      return fail("--merge " + d + ": no complete summary.csv (a shard still running or failed?)");
    }
    const std::vector<std::string> l = read_lines(d + "/lane_changes.csv");
    if (l.empty() || l[0] != kLaneChangeHeader) return fail("--merge " + d + ": no lane_changes.csv");
    for (size_t i = 1; i < s.size(); ++i) {
      const SummaryKey key = summary_key(s[i]);
      if (!rows.emplace(std::make_pair(key.cell, key.seed), s[i]).second) {
        return fail("--merge " + d + ": seed " + std::to_string(key.seed) + " of " + key.cell +
                    " is in another shard too");
      }
    }
    for (size_t i = 1; i < l.size(); ++i) {
      const SummaryKey key = summary_key(l[i]);
      lcs[{key.cell, key.seed}].push_back(l[i]);
    }
    const std::vector<std::string> t = read_lines(d + "/timing.csv");
    if (t.size() == 2) {
      double e = 0, si = 0, w = 0, ws = 0;
      if (std::sscanf(t[1].c_str(), "%lf,%lf,%lf,%lf", &e, &si, &w, &ws) == 4) sim += si, wall_sum += ws;
    }
  }
  if (!make_dirs(out)) return fail("--out " + out + ": cannot create (" + std::strerror(errno) + ")");
  std::vector<std::string> all_rows, all_lcs;
  for (const auto& [key, row] : rows) {
    all_rows.push_back(row);
    auto it = lcs.find(key);
    if (it != lcs.end()) all_lcs.insert(all_lcs.end(), it->second.begin(), it->second.end());
  }
  if (!write_summary(out, all_rows, all_lcs)) return fail(out + "/summary.csv: cannot write");
  std::string table, err;
  if (traffic_report(out, plots, &table, &err) != 0) return fail(err);
  std::printf("%s", table.c_str());
  if (wall_sum > 0) {
    std::fprintf(stderr,
                 "traffic: %zu episodes, %.0f simulated s; the episodes ran at %.0fx real time (warm-up "
                 "included)\n",
                 all_rows.size(), sim, sim / wall_sum);
  }
  return 0;
}

}  // namespace hlad::sim

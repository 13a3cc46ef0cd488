// A traffic study cell over a range of seeds (docs/traffic.md, "Running a study"): episodes in
// parallel processes (libsumo holds one simulation per process) or one after the other through
// a TraCI server; DIR/<seed>/ per episode, DIR/summary.csv and DIR/lane_changes.csv only when
// every episode succeeded. Shards of a study (seed ranges run anywhere) are joined by
// merge_traffic_studies.
#pragma once

#include <string>
#include <vector>

#include "host_sim/experiments/traffic_episode.hpp"

namespace hlad::sim {

struct TrafficStudyOptions {
  EpisodeOptions episode;  // everything but seed and out_dir
  int seed_from = 1, seed_to = 1;
  int jobs = 1;
  std::string traci_host;  // with traci_port > 0: episodes through that SUMO server
  int traci_port = 0;
  std::string out_dir;
  bool progress = true;  // a line per episode on stderr, with the ETA
  bool plots = true;     // DIR/plots/ (gnuplot) beside DIR/table.md
};

// 0: every episode ran (the summary written); 1: one failed (message on stderr, no summary.csv).
int run_traffic_study(const TrafficStudyOptions& o);

// Joins the shards' summaries (DIR/summary.csv, lane_changes.csv) into out: summary.csv,
// lane_changes.csv, table.md (printed) and the plots. 0, or 1 with the message on stderr.
int merge_traffic_studies(const std::vector<std::string>& dirs, const std::string& out, bool plots);

}  // namespace hlad::sim

// The traffic study's table and plots (docs/traffic.md, "Reading the table") from DIR/summary.csv
// and DIR/lane_changes.csv: per cell side by side (hlad's models beside SUMO's drivers), the
// acceptance figures of hlad against the LC2013 driver, the lane-change durations beside the
// naturalistic figures; gnuplot PNGs in DIR/plots/.
#pragma once

#include <string>
#include <vector>

namespace hlad::sim {

// Percentiles by linear interpolation between order statistics (Hyndman-Fan type 7).
double percentile(std::vector<double> v, double p);

// A summary or lane-change row's cell and seed (their first five columns).
struct SummaryKey {
  std::string cell;
  int seed = 0;
};
SummaryKey summary_key(const std::string& row);

// Writes DIR/table.md and (with_plots) DIR/plots/*.png (gnuplot); *table is the Markdown. 0, or 1
// with *err.
int traffic_report(const std::string& dir, bool with_plots, std::string* table, std::string* err);

}  // namespace hlad::sim

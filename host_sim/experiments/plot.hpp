// gnuplot figures like the paper's Figs. 11-18 from the runs `hlad-sim tables` wrote.
#pragma once

#include <string>

namespace hlad::sim {

// Reads DIR/runs/<run>/trajectory.csv, writes DIR/plots/*.gp and, with gnuplot, DIR/plots/*.png.
// Returns the number of PNGs written, or -1 with *err set.
int write_plots(const std::string& dir, std::string* err);

}  // namespace hlad::sim

// hlad-sim watch: a recorded run (DIR/trajectory.csv of run, tables or drive) replayed in the
// top-down view, in real time or faster, or one frame saved as a screenshot.
#pragma once

#include <string>
#include <vector>

#include "host_sim/hmi/viewer.hpp"

namespace hlad::sim {

// Reads a trajectory.csv into view frames; the required columns are the leading columns of
// `hlad-sim run`; v2_kappa, apf_risk and host_lc_state are shown when present.
bool load_frames(const std::string& path, std::vector<ViewFrame>* frames, std::string* error);
// A recorded drive (DIR/drive.json and DIR/inputs.csv): the person's inputs of each frame as its
// notice line; nothing when DIR holds no drive.
void attach_drive_inputs(const std::string& dir, std::vector<ViewFrame>* frames);
// Draws the frame at time `at` following vehicle `follow` (0..2) and saves it as a BMP.
bool screenshot(Viewer& viewer, const std::vector<ViewFrame>& frames, int follow, double at,
                const std::string& path, std::string* error);
// Replays until q, Esc or the window closes. Keys: space pause/resume, right arrow one step
// (paused), up/down speed x2 / /2, 1/2/3 follow V1/V2/V3.
void play(Viewer& viewer, const std::vector<ViewFrame>& frames, int follow, double speed);

}  // namespace hlad::sim

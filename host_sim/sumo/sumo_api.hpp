// What hlad needs of Eclipse SUMO, behind one small face with no SUMO header in it. Two modules
// implement it over SUMO's C++ API (host_sim/sumo/sumo_backend.hpp): SUMO in this process
// (libsumocpp) and the TraCI client of a SUMO server (libtracicpp). hlad-sim loads the one it
// needs at run time (host_sim/sumo/sumo_library.hpp), so that the other commands neither load
// SUMO's 200-odd shared libraries nor fail where SUMO is not installed.
//
// Errors are sticky: the first failing call records SUMO's message (error()), every later call
// does nothing and returns a neutral value, so that a caller checks ok() once per step.
#pragma once

#include <string>
#include <vector>

namespace hlad::sim {

// One vehicle as SUMO reports it (SUMO's conventions: the front bumper's centre, the heading in
// degrees clockwise from north).
struct SumoVehicle {
  std::string id;
  double x = 0.0, y = 0.0;  // m, front bumper centre
  double angle_deg = 90.0;  // deg, 0 north, 90 east (= +X)
  double speed = 0.0;       // m/s, along the heading
  double accel = 0.0;       // m/s^2, in the last step
  int lane = -1;            // lane index on its edge, 0 the rightmost
};

// One collision of the last step (SUMO's own check).
struct SumoCollision {
  std::string collider, victim;
};

class SumoApi {
 public:
  virtual ~SumoApi() = default;
  // TraCI only: connect to a SUMO server (one attempt); in-process: nothing to do.
  virtual void connect(const std::string& host, int port) = 0;
  // Start (in-process) or reload (TraCI) a simulation with SUMO's own command-line options.
  virtual void load(const std::vector<std::string>& args) = 0;
  virtual void step() = 0;
  virtual double time() = 0;  // s, SUMO's simulation time
  // Vehicle::add with SUMO's depart attributes ("now", a lane index, a position in m, a speed or
  // "max").
  virtual void add_vehicle(const std::string& id, const std::string& route, const std::string& type,
                           const std::string& lane, const std::string& pos, const std::string& speed) = 0;
  virtual bool present(const std::string& id) = 0;  // the vehicle is on the road
  // No lane change and no speed rule of SUMO's own for this vehicle: it is moved from outside.
  virtual void release_control(const std::string& id) = 0;
  // Put the vehicle exactly at its front bumper (x, y), heading angle_deg, speed, mapped to the
  // nearest lane (moveToXY keepRoute 2); SUMO moves it there in the next step.
  virtual void move(const std::string& id, double x, double y, double angle_deg, double speed) = 0;
  // Every vehicle within range_m of this one, from the next step on (a context subscription).
  virtual void watch_around(const std::string& id, double range_m) = 0;
  // The vehicles around it after the last step (itself excluded), sorted by id.
  virtual std::vector<SumoVehicle> around(const std::string& id) = 0;
  virtual SumoVehicle vehicle(const std::string& id) = 0;
  // Fixed per vehicle: its type's length and width (m) and the type's id.
  virtual void dimensions(const std::string& id, double* length, double* width, std::string* type) = 0;
  virtual std::vector<SumoCollision> collisions() = 0;
  // A lane's width (m) and shape (x0, y0, x1, y1, ...) for the road check.
  virtual double lane_width(const std::string& lane_id) = 0;
  virtual std::vector<double> lane_shape(const std::string& lane_id) = 0;
  virtual int lane_count(const std::string& edge_id) = 0;
  // End the simulation (TraCI: the server ends it too).
  virtual void close() = 0;

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 protected:
  // The first error wins; later ones are consequences.
  void fail(const std::string& what) {
    if (error_.empty()) error_ = what.empty() ? "SUMO failed without a message" : what;
  }

 private:
  std::string error_;
};

// The entry point each module exports (extern "C", resolved with dlsym).
using SumoApiFactory = SumoApi* (*)();
inline constexpr const char* kSumoApiFactory = "hlad_sumo_api_create";

}  // namespace hlad::sim

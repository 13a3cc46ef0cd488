// SumoApi over SUMO's C++ API, written once for both of SUMO's libraries: libsumo (in this
// process) and libtraci (a TraCI client) have the same classes in two namespaces, so the backend
// is a template over them. Included only by the two module sources (sumo_inproc.cpp,
// sumo_traci.cpp), after <libsumo/libsumo.h> or <libsumo/libtraci.h>.
#pragma once

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "host_sim/sumo/sumo_api.hpp"

namespace hlad::sim {

// API: a struct naming SUMO's classes (using Simulation = libsumo::Simulation; ...) and whether
// they are the TraCI client's (static constexpr bool kTraci).
template <typename API>
class SumoBackend final : public SumoApi {
 public:
  void connect(const std::string& host, int port) override {
    if constexpr (API::kTraci) guard([&] { API::Simulation::init(port, 0, host); });
  }
  void load(const std::vector<std::string>& args) override {
    guard([&] { API::Simulation::load(args); });
  }
  void step() override {
    guard([&] { API::Simulation::step(); });
  }
  double time() override {
    double t = 0.0;
    guard([&] { t = API::Simulation::getTime(); });
    return t;
  }
  void add_vehicle(const std::string& id, const std::string& route, const std::string& type,
                   const std::string& lane, const std::string& pos, const std::string& speed) override {
    guard([&] { API::Vehicle::add(id, route, type, "now", lane, pos, speed); });
  }
  bool present(const std::string& id) override {
    bool found = false;
    guard([&] {
      for (const std::string& v : API::Vehicle::getIDList()) found = found || v == id;
    });
    return found;
  }
  void release_control(const std::string& id) override {
    guard([&] {
      API::Vehicle::setLaneChangeMode(id, 0);
      API::Vehicle::setSpeedMode(id, 0);
    });
  }
  void move(const std::string& id, double x, double y, double angle_deg, double speed) override {
    guard([&] {
      API::Vehicle::moveToXY(id, "", -1, x, y, angle_deg, 2);
      API::Vehicle::setSpeed(id, speed);
    });
  }
  void watch_around(const std::string& id, double range_m) override {
    guard([&] {
      API::Vehicle::subscribeContext(id, libsumo::CMD_GET_VEHICLE_VARIABLE, range_m,
                                     {libsumo::VAR_POSITION, libsumo::VAR_ANGLE, libsumo::VAR_SPEED,
                                      libsumo::VAR_ACCELERATION, libsumo::VAR_LANE_INDEX});
    });
  }
  std::vector<SumoVehicle> around(const std::string& id) override {
    std::vector<SumoVehicle> out;
    guard([&] {
      for (const auto& [other, vars] : API::Vehicle::getContextSubscriptionResults(id)) {
        if (other == id) continue;
        SumoVehicle v;
        v.id = other;
        for (const auto& [var, value] : vars) read(var, *value, &v);
        out.push_back(v);
      }
    });
    return out;
  }
  SumoVehicle vehicle(const std::string& id) override {
    SumoVehicle v;
    v.id = id;
    guard([&] {
      const libsumo::TraCIPosition p = API::Vehicle::getPosition(id);
      v.x = p.x, v.y = p.y;
      v.angle_deg = API::Vehicle::getAngle(id);
      v.speed = API::Vehicle::getSpeed(id);
      v.accel = API::Vehicle::getAcceleration(id);
      v.lane = API::Vehicle::getLaneIndex(id);
    });
    return v;
  }
  void dimensions(const std::string& id, double* length, double* width, std::string* type) override {
    guard([&] {
      *length = API::Vehicle::getLength(id);
      *width = API::Vehicle::getWidth(id);
      *type = API::Vehicle::getTypeID(id);
    });
  }
  std::vector<SumoCollision> collisions() override {
    std::vector<SumoCollision> out;
    guard([&] {
      for (const libsumo::TraCICollision& c : API::Simulation::getCollisions()) {
        out.push_back(SumoCollision{c.collider, c.victim});
      }
    });
    return out;
  }
  double lane_width(const std::string& lane_id) override {
    double w = 0.0;
    guard([&] { w = API::Lane::getWidth(lane_id); });
    return w;
  }
  std::vector<double> lane_shape(const std::string& lane_id) override {
    std::vector<double> xy;
    guard([&] {
      for (const libsumo::TraCIPosition& p : API::Lane::getShape(lane_id).value) {
        xy.push_back(p.x);
        xy.push_back(p.y);
      }
    });
    return xy;
  }
  int lane_count(const std::string& edge_id) override {
    int n = 0;
    guard([&] { n = API::Edge::getLaneNumber(edge_id); });
    return n;
  }
  void close() override {
    if (closed_) return;
    closed_ = true;
    // After an error the connection or the simulation may be gone already: nothing to report.
    try {
      API::Simulation::close();
    } catch (...) {
    }
  }

 private:
  // Runs one call unless an earlier one failed; SUMO reports every error as an exception.
  template <typename F>
  void guard(F&& call) {
    if (!ok() || closed_) return;
    try {
      call();
    } catch (const std::exception& e) {
      fail(e.what());
    } catch (...) {
      fail("");
    }
  }

  static void read(int var, const libsumo::TraCIResult& value, SumoVehicle* v) {
    if (var == libsumo::VAR_POSITION) {
      if (const auto* p = dynamic_cast<const libsumo::TraCIPosition*>(&value)) v->x = p->x, v->y = p->y;
      return;
    }
    if (var == libsumo::VAR_LANE_INDEX) {
      if (const auto* i = dynamic_cast<const libsumo::TraCIInt*>(&value)) v->lane = i->value;
      return;
    }
    const auto* d = dynamic_cast<const libsumo::TraCIDouble*>(&value);
    if (d == nullptr) return;
    if (var == libsumo::VAR_ANGLE) v->angle_deg = d->value;
    if (var == libsumo::VAR_SPEED) v->speed = d->value;
    if (var == libsumo::VAR_ACCELERATION) v->accel = d->value;
  }

  bool closed_ = false;
};

}  // namespace hlad::sim

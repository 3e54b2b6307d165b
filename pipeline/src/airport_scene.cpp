#include "hybridnav/pipeline/airport_scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hybridnav/fusion/measurement.hpp"

namespace hybridnav::pipeline {

namespace earth = fusion::earth;

namespace {

earth::Geodetic thresholdOf(const geometry::Runway& r) {
  return {r.threshold_lat_rad, r.threshold_lon_rad, r.threshold_h_m};
}
earth::Geodetic endOf(const geometry::Runway& r) {
  return {r.end_lat_rad, r.end_lon_rad, r.end_h_m};
}

/// The airport in the local NED frame at `origin`, exact through ECEF. The
/// runways come from the asset; the taxiways, apron and buildings are a
/// synthetic layout derived from them (the asset has no taxiway data yet).
}  // namespace

render::AirportSpec airportSpec(const geometry::Aerodrome& aerodrome, const geometry::Runway& landing) {
  const earth::Geodetic origin = thresholdOf(landing);
  render::AirportSpec spec;
  spec.earth_radius_m = std::sqrt(earth::meridianRadius(origin.lat_rad) * earth::transverseRadius(origin.lat_rad));
  auto local = [&](const earth::Geodetic& p) { return earth::nedOffset(origin, p); };
  std::vector<const geometry::Runway*> order = {&landing};
  for (const auto& r : aerodrome.runways)
    if (r.name != landing.name) order.push_back(&r);
  std::vector<std::string> done;
  for (const geometry::Runway* r : order) {
    if (std::find(done.begin(), done.end(), r->name) != done.end()) continue;
    render::RunwaySpec s;
    s.designator = r->name;
    s.threshold_l = local(thresholdOf(*r));
    s.end_l = local(endOf(*r));
    s.width_m = r->width_m;
    done.push_back(r->name);
    for (const auto& q : aerodrome.runways)
      if (q.name != r->name && (local(thresholdOf(q)) - s.end_l).norm() < 50.0 &&
          (local(endOf(q)) - s.threshold_l).norm() < 50.0) {
        s.reverse_designator = q.name;
        done.push_back(q.name);
        break;
      }
    spec.runways.push_back(s);
  }

  // Synthetic taxiways: midway between parallel runways closer than 600 m,
  // else 180 m to the left; connectors every 600 m and at both ends.
  const render::RunwaySpec& main = spec.runways.front();
  const Eigen::Vector3d along = main.direction(), right = main.right();
  auto lateral = [&](const Eigen::Vector3d& p) { return (p - main.threshold_l).dot(right); };
  double taxi_offset = -180.0;
  const render::RunwaySpec* parallel = nullptr;
  for (std::size_t i = 1; i < spec.runways.size(); ++i) {
    const double l = lateral(spec.runways[i].threshold_l);
    if (std::abs(spec.runways[i].direction().dot(along)) > 0.99 && std::abs(l) < 600.0) {
      taxi_offset = 0.5 * l;
      parallel = &spec.runways[i];
    }
  }
  const double length = main.length_m();
  auto onMain = [&](double s, double l) { return main.threshold_l + s * along + l * right; };
  render::TaxiwaySpec taxiway;
  taxiway.name = "parallel taxiway";
  taxiway.centreline_l = {onMain(-60.0, taxi_offset), onMain(length + 60.0, taxi_offset)};
  spec.taxiways.push_back(taxiway);
  for (double s = 0.0; s <= length + 1.0; s += std::max(1.0, length / std::round(length / 600.0))) {
    render::TaxiwaySpec link;
    link.name = "link";
    link.width_m = 18.0;
    // Links stop short of the runway edges: pavements of one layer must not overlap.
    const double side = taxi_offset < 0.0 ? -1.0 : 1.0;
    const double edge = side * (0.5 * main.width_m + 0.5 * link.width_m + 1.0);
    link.centreline_l = {onMain(s, edge), onMain(s, taxi_offset)};
    spec.taxiways.push_back(link);
    if (parallel) {
      const double l_other =
          lateral(parallel->threshold_l) - side * (0.5 * parallel->width_m + 0.5 * link.width_m + 1.0);
      const double s_other = (parallel->threshold_l - main.threshold_l).dot(along);
      link.centreline_l = {onMain(s + 150.0, taxi_offset), onMain(s + 150.0, l_other)};
      if (s + 150.0 > s_other + 30.0 && s + 150.0 < s_other + parallel->length_m() - 30.0)
        spec.taxiways.push_back(link);
    }
  }
  // Apron and terminal buildings beyond the outermost runway on the taxiway side.
  double outer = taxi_offset;
  for (const auto& r : spec.runways) {
    const double l = lateral(r.threshold_l);
    if ((taxi_offset < 0.0) == (l < 0.0) && std::abs(l) > std::abs(outer)) outer = l;
  }
  const double side = taxi_offset < 0.0 ? -1.0 : 1.0;
  const double apron_in = outer + side * 180.0, apron_out = outer + side * 420.0;
  const double s0 = 0.30 * length, s1 = 0.70 * length;
  spec.aprons.push_back(
      {"apron", {onMain(s0, apron_in), onMain(s1, apron_in), onMain(s1, apron_out), onMain(s0, apron_out)}});
  render::TaxiwaySpec apron_link;
  apron_link.name = "apron link";
  apron_link.centreline_l = {onMain(0.5 * length, outer), onMain(0.5 * length, apron_in)};
  spec.taxiways.push_back(apron_link);
  const double heading = std::atan2(along.y(), along.x());
  for (int k = 0; k < 6; ++k) {
    render::BuildingSpec b;
    const double s = s0 + (s1 - s0) * (k + 0.5) / 6.0;
    b.base_centre_l = onMain(s, apron_out + side * 45.0);
    b.length_m = (s1 - s0) / 6.0 - 20.0;
    b.width_m = 50.0;
    b.height_m = k % 3 == 1 ? 22.0 : 14.0;
    b.heading_rad = heading;
    spec.buildings.push_back(b);
  }
  for (int k = 0; k < 5; ++k) {  // hangars near the landing threshold
    render::BuildingSpec b;
    b.base_centre_l = onMain(-250.0 + 90.0 * k, apron_in - side * 20.0);
    b.length_m = 70.0;
    b.width_m = 60.0;
    b.height_m = 18.0;
    b.heading_rad = heading;
    spec.buildings.push_back(b);
  }
  render::addSyntheticSurroundings(spec);
  return spec;
}

LocalFrame::LocalFrame(const geometry::Runway& landing)
    : origin(thresholdOf(landing)), C_e2l(earth::C_n2e(origin.lat_rad, origin.lon_rad).transpose()) {}

Eigen::Vector3d LocalFrame::toLocal(const earth::Geodetic& p) const { return earth::nedOffset(origin, p); }

std::vector<render::Landmark> groundTruthLandmarks(const render::AirportSpec& airport,
                                                   const geometry::Aerodrome& aerodrome, const LocalFrame& frame) {
  std::vector<render::Landmark> landmarks = render::thresholdCorners(airport.runways.front());
  for (const auto& l : aerodrome.landmarks) landmarks.push_back({l.name, frame.toLocal({l.lat_rad, l.lon_rad, l.h_m})});
  return landmarks;
}

geometry::CameraPose cameraPose(const fusion::TrajectoryState& state, const LocalFrame& frame,
                                const geometry::CameraMount& mount) {
  const Eigen::Vector3d position_l = frame.toLocal(state.position);
  const Eigen::Matrix3d C_b2l = frame.C_e2l * earth::C_n2e(state.position.lat_rad, state.position.lon_rad) * state.C_b2n;
  return geometry::CameraPose::fromBody(position_l, C_b2l, mount);
}

double cameraHeightAbove(const fusion::TrajectoryState& state, const geometry::CameraMount& mount, double ground_h_m) {
  return state.position.h_m - (state.C_b2n * mount.lever_arm_b).z() - ground_h_m;
}

std::string framesCsvRow(long frame, double t_s, const std::string& file, const geometry::CameraPose& pose,
                         double height_m) {
  using fusion::csvNumber;
  return std::to_string(frame) + "," + csvNumber(t_s) + "," + file + "," + csvNumber(pose.position_l.x(), 3) + "," +
         csvNumber(pose.position_l.y(), 3) + "," + csvNumber(pose.position_l.z(), 3) + "," + csvNumber(height_m, 3) +
         "," + csvNumber(pose.position_l.head<2>().norm(), 3) + "\n";
}

std::string groundTruthCsvRows(long frame, double t_s, const std::vector<render::LandmarkProjection>& projections) {
  using fusion::csvNumber;
  std::string rows;
  for (const auto& p : projections)
    rows += std::to_string(frame) + "," + csvNumber(t_s) + "," + p.name + "," + csvNumber(p.uv.x()) + "," +
            csvNumber(p.uv.y()) + "," + (p.visible ? "1" : "0") + "," + csvNumber(p.range_m, 3) + "\n";
  return rows;
}

}  // namespace hybridnav::pipeline

#include "hybridnav/fusion/gnss_ephemeris.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion::gnss {
namespace {

using geometry::kDegToRad;

// Days from 1970-01-01 to a proleptic Gregorian date (era-based civil calendar arithmetic).
long daysFromCivil(long year, long month, long day) {
  year -= month <= 2 ? 1 : 0;
  const long era = (year >= 0 ? year : year - 399) / 400;
  const long year_of_era = year - era * 400;
  const long day_of_year = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const long day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
  return era * 146097 + day_of_era - 719468;
}

constexpr long kGpsEpochDays = 3657;  // 1980-01-06 in days from 1970-01-01

int daysInMonth(int year, int month) {
  static constexpr std::array<int, 12> kDays{31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  return month == 2 && leap ? 29 : kDays[static_cast<std::size_t>(month - 1)];
}

// Eccentric anomaly from the mean anomaly (Kepler's equation, Newton iterations).
double eccentricAnomaly(double mean_anomaly, double e) {
  double ecc = e < 0.8 ? mean_anomaly : M_PI;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const double step = (ecc - e * std::sin(ecc) - mean_anomaly) / (1.0 - e * std::cos(ecc));
    ecc -= step;
    if (std::abs(step) < 1e-15) break;
  }
  return ecc;
}

// Rotation of ECEF coordinates by the earth's turn during theta = omega_e * tau:
// a point fixed in inertial space at coordinates r at t - tau has coordinates
// R3(theta) r at t (frame rotation about z).
Eigen::Matrix3d earthRotation(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d r;
  r << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  return r;
}

// Secular J2 regression of the node of a circular orbit, rad/s.
double nodalRegression(double a_m, double inclination_rad, double gm) {
  const double n = std::sqrt(gm / (a_m * a_m * a_m));
  const double ratio = kEquatorialRadius_m / a_m;
  return -1.5 * n * kJ2 * ratio * ratio * std::cos(inclination_rad);
}

// A circular nominal orbit in broadcast form: node longitude `node_lon_rad` and
// argument of latitude `arg_lat_rad` at `epoch`.
KeplerEphemeris circularOrbit(SatelliteId id, const GpsTime& epoch, double a_m, double inclination_rad,
                              double node_lon_rad, double arg_lat_rad, double gm) {
  KeplerEphemeris eph;
  eph.id = id;
  eph.week = epoch.week;
  eph.toe_s = epoch.sow;
  eph.toc = epoch;
  eph.sqrt_a = std::sqrt(a_m);
  eph.i0 = inclination_rad;
  eph.omega_dot = nodalRegression(a_m, inclination_rad, gm);
  // Omega_k = Omega0 + (OmegaDot - omega_e) tk - omega_e toe equals the node
  // longitude at tk = 0 when Omega0 = node + omega_e toe.
  eph.omega0 = geometry::wrapPi(node_lon_rad + kEarthRateIcd_radps * epoch.sow);
  eph.m0 = geometry::wrapPi(arg_lat_rad);  // e = 0, omega = 0: mean anomaly = argument of latitude
  eph.gm_m3ps2 = gm;
  eph.accuracy_m = 0.0;
  return eph;
}

std::string formatValue(double value) {
  std::ostringstream out;
  out.precision(12);
  out << value;
  return out.str();
}

}  // namespace

GpsTime GpsTime::fromCalendar(int year, int month, int day, int hour, int minute, double second) {
  const bool valid = year >= 1980 && year <= 2200 && month >= 1 && month <= 12 && day >= 1 &&
                     day <= daysInMonth(year, month) && hour >= 0 && hour <= 23 && minute >= 0 && minute <= 59 &&
                     second >= 0.0 && second < 61.0;
  if (!valid) {
    std::ostringstream out;
    out << "calendar time " << year << "-" << month << "-" << day << " " << hour << ":" << minute << ":" << second
        << " is not a valid date and time";
    throw std::invalid_argument(out.str());
  }
  const long days = daysFromCivil(year, month, day) - kGpsEpochDays;
  if (days < 0) throw std::invalid_argument("calendar time before the GPS epoch 1980-01-06");
  GpsTime t;
  t.week = days / 7;
  t.sow = static_cast<double>(days % 7) * 86400.0 + hour * 3600.0 + minute * 60.0 + second;
  return t;
}

GpsTime GpsTime::normalized() const {
  if (!std::isfinite(sow)) return *this;  // left for the callers' finiteness checks
  const double weeks = std::floor(sow / kSecondsPerWeek);
  GpsTime t{week + static_cast<long>(weeks), sow - weeks * kSecondsPerWeek};
  if (t.sow >= kSecondsPerWeek) {  // rounding of sow just below a week boundary
    t.sow -= kSecondsPerWeek;
    ++t.week;
  }
  return t;
}

GpsTime GpsTime::plus(double dt_s) const {
  return GpsTime{week, sow + dt_s}.normalized();
}

bool GpsTime::finite() const {
  return std::isfinite(sow);
}

double secondsBetween(const GpsTime& a, const GpsTime& b) {
  return static_cast<double>(a.week - b.week) * kSecondsPerWeek + (a.sow - b.sow);
}

char systemLetter(System system) {
  return system == System::Gps ? 'G' : 'E';
}

std::string SatelliteId::str() const {
  char text[8];
  std::snprintf(text, sizeof text, "%c%02d", systemLetter(system), prn);
  return text;
}

const std::vector<EphemerisFieldRange>& ephemerisFieldRanges() {
  constexpr double kTwoPi = 2.0 * M_PI;
  static const std::vector<EphemerisFieldRange> kRanges{
      // sqrt(A) from 2000 to 8000 m^0.5: semi-major axes of 4000 to 64000 km
      // (GPS 26560 km, Galileo 29600 km, GEO 42164 km).
      {"sqrt_a", 2000.0, 8000.0, "m^0.5"},
      {"e", 0.0, 0.25, ""},
      {"i0", 0.0, M_PI, "rad"},
      {"omega0", -kTwoPi, kTwoPi, "rad"},
      {"omega", -kTwoPi, kTwoPi, "rad"},
      {"m0", -kTwoPi, kTwoPi, "rad"},
      {"delta_n", -1e-7, 1e-7, "rad/s"},
      {"idot", -1e-7, 1e-7, "rad/s"},
      {"omega_dot", -1e-5, 1e-5, "rad/s"},
      {"cuc", -1e-3, 1e-3, "rad"},
      {"cus", -1e-3, 1e-3, "rad"},
      {"cic", -1e-3, 1e-3, "rad"},
      {"cis", -1e-3, 1e-3, "rad"},
      {"crc", -5000.0, 5000.0, "m"},
      {"crs", -5000.0, 5000.0, "m"},
      {"af0", -0.1, 0.1, "s"},
      {"af1", -1e-6, 1e-6, "s/s"},
      {"af2", -1e-12, 1e-12, "s/s^2"},
      {"toe", 0.0, kSecondsPerWeek, "s of week"},
      {"week", 0.0, 9999.0, "weeks"},
      {"toc", 0.0, kSecondsPerWeek, "s of week"},
      {"accuracy", -1.0, 1e5, "m (negative: unknown)"},
      {"fit_interval", 1.0, 1e300, "s (half of it around toe)"},
  };
  return kRanges;
}

void KeplerEphemeris::validate() const {
  const std::map<std::string, double> values{
      {"sqrt_a", sqrt_a}, {"e", e},       {"i0", i0},
      {"omega0", omega0}, {"omega", omega}, {"m0", m0},
      {"delta_n", delta_n}, {"idot", idot}, {"omega_dot", omega_dot},
      {"cuc", cuc},       {"cus", cus},   {"cic", cic},
      {"cis", cis},       {"crc", crc},   {"crs", crs},
      {"af0", af0_s},     {"af1", af1},   {"af2", af2_per_s},
      {"toe", toe_s},     {"week", static_cast<double>(week)}, {"toc", toc.sow},
      {"accuracy", accuracy_m}, {"fit_interval", fit_half_interval_s}};
  for (const EphemerisFieldRange& range : ephemerisFieldRanges()) {
    const double value = values.at(range.field);
    // toe and toc are seconds of week: the week's end is excluded.
    const bool end_open = std::string(range.field) == "toe" || std::string(range.field) == "toc";
    const bool inside = value >= range.lo && (end_open ? value < range.hi : value <= range.hi);
    if (std::isfinite(value) && inside) continue;
    std::ostringstream out;
    out << "ephemeris field '" << range.field << "' of " << id.str() << " = " << formatValue(value) << ": accepted "
        << (std::isfinite(value) ? "" : "a finite value in ") << "[" << formatValue(range.lo) << ", "
        << formatValue(range.hi) << (end_open ? ")" : "]") << (range.unit[0] != '\0' ? " " : "") << range.unit;
    throw EphemerisFieldError(range.field, out.str());
  }
  if (health < 0) {
    throw EphemerisFieldError("health", "ephemeris field 'health' of " + id.str() + " = " + std::to_string(health) +
                                            ": accepted an integer >= 0");
  }
  // The clock epoch goes with the orbit's: a week number off by one or more
  // (a 1024-week era, a BeiDou week) shows up here.
  const double toc_from_toe = secondsBetween(toc, toeTime());
  if (!(std::abs(toc_from_toe) <= 0.5 * kSecondsPerWeek)) {
    throw EphemerisFieldError("week", "ephemeris of " + id.str() + ": the clock epoch toc is " +
                                          formatValue(toc_from_toe) + " s from toe (week " + std::to_string(week) +
                                          "): accepted within half a week (check the week number)");
  }
}

SatelliteState satelliteState(const KeplerEphemeris& eph, const GpsTime& t) {
  // IS-GPS-200 Table 20-IV, step by step.
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double n0 = std::sqrt(eph.gm_m3ps2 / (a * a * a));
  const double tk = secondsBetween(t, eph.toeTime());
  const double n = n0 + eph.delta_n;
  const double mean_anomaly = eph.m0 + n * tk;
  const double ecc = eccentricAnomaly(std::remainder(mean_anomaly, 2.0 * M_PI), eph.e);
  const double sin_e = std::sin(ecc), cos_e = std::cos(ecc);
  const double one_minus_ecos = 1.0 - eph.e * cos_e;
  const double root = std::sqrt(1.0 - eph.e * eph.e);
  const double true_anomaly = std::atan2(root * sin_e, cos_e - eph.e);
  const double phi = true_anomaly + eph.omega;  // argument of latitude
  const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  const double u = phi + eph.cus * s2 + eph.cuc * c2;
  const double r = a * one_minus_ecos + eph.crs * s2 + eph.crc * c2;
  const double inc = eph.i0 + eph.idot * tk + eph.cis * s2 + eph.cic * c2;
  const double node = eph.omega0 + (eph.omega_dot - kEarthRateIcd_radps) * tk - kEarthRateIcd_radps * eph.toe_s;

  // Time derivatives of the same quantities.
  const double ecc_dot = n / one_minus_ecos;
  const double phi_dot = ecc_dot * root / one_minus_ecos;
  const double u_dot = phi_dot * (1.0 + 2.0 * (eph.cus * c2 - eph.cuc * s2));
  const double r_dot = a * eph.e * sin_e * ecc_dot + 2.0 * phi_dot * (eph.crs * c2 - eph.crc * s2);
  const double inc_dot = eph.idot + 2.0 * phi_dot * (eph.cis * c2 - eph.cic * s2);
  const double node_dot = eph.omega_dot - kEarthRateIcd_radps;

  const double cu = std::cos(u), su = std::sin(u);
  const double x_orb = r * cu, y_orb = r * su;  // position in the orbital plane
  const double x_orb_dot = r_dot * cu - r * u_dot * su;
  const double y_orb_dot = r_dot * su + r * u_dot * cu;
  const double cn = std::cos(node), sn = std::sin(node);
  const double ci = std::cos(inc), si = std::sin(inc);

  SatelliteState s;
  s.r_e << x_orb * cn - y_orb * ci * sn, x_orb * sn + y_orb * ci * cn, y_orb * si;
  s.v_e << x_orb_dot * cn - y_orb_dot * ci * sn + y_orb * si * sn * inc_dot - s.r_e.y() * node_dot,
      x_orb_dot * sn + y_orb_dot * ci * cn - y_orb * si * cn * inc_dot + s.r_e.x() * node_dot,
      y_orb_dot * si + y_orb * ci * inc_dot;
  return s;
}

double satelliteClockOffset_s(const KeplerEphemeris& eph, const GpsTime& t) {
  const double dt = secondsBetween(t, eph.toc);
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double n = std::sqrt(eph.gm_m3ps2 / (a * a * a)) + eph.delta_n;
  const double mean_anomaly = eph.m0 + n * secondsBetween(t, eph.toeTime());
  const double ecc = eccentricAnomaly(std::remainder(mean_anomaly, 2.0 * M_PI), eph.e);
  // F = -2 sqrt(GM) / c^2 (IS-GPS-200 20.3.3.3.3.1).
  const double f = -2.0 * std::sqrt(eph.gm_m3ps2) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
  return eph.af0_s + eph.af1 * dt + eph.af2_per_s * dt * dt + f * eph.e * eph.sqrt_a * std::sin(ecc);
}

ElevationAzimuth elevationAzimuth(const Eigen::Vector3d& los_e, double lat_rad, double lon_rad) {
  const Eigen::Vector3d los_n = earth::C_n2e(lat_rad, lon_rad).transpose() * los_e;
  return {std::asin(std::clamp(-los_n.z(), -1.0, 1.0)), std::atan2(los_n.y(), los_n.x())};
}

SatelliteGeometry receiveGeometry(const KeplerEphemeris& eph, const GpsTime& t_rx, const Eigen::Vector3d& r_rx_e) {
  if (!t_rx.finite() || !r_rx_e.allFinite()) {
    std::ostringstream out;
    out << "receiveGeometry: receive time (week " << t_rx.week << ", sow " << t_rx.sow << ") or receiver position ("
        << r_rx_e.transpose() << ") is not finite";
    throw std::invalid_argument(out.str());
  }
  SatelliteGeometry g;
  g.id = eph.id;
  double tau = 0.075;  // typical MEO travel time, s; converges in 3-4 iterations
  SatelliteState at_transmit;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  for (int iteration = 0; iteration < 10; ++iteration) {
    at_transmit = satelliteState(eph, t_rx.plus(-tau));
    rotation = earthRotation(kEarthRateIcd_radps * tau);
    const double range = (rotation * at_transmit.r_e - r_rx_e).norm();
    const double next_tau = range / kSpeedOfLight_mps;
    const bool converged = std::abs(next_tau - tau) < 1e-12;
    tau = next_tau;
    if (converged) break;
  }
  rotation = earthRotation(kEarthRateIcd_radps * tau);
  at_transmit = satelliteState(eph, t_rx.plus(-tau));
  g.travel_time_s = tau;
  g.transmit_time = t_rx.plus(-tau);
  g.r_sat_e = rotation * at_transmit.r_e;
  g.v_sat_e = rotation * at_transmit.v_e;
  const Eigen::Vector3d d = g.r_sat_e - r_rx_e;
  g.range_m = d.norm();
  g.sagnac_m = g.range_m - (at_transmit.r_e - r_rx_e).norm();
  g.los_e = d / g.range_m;
  const earth::Geodetic rx = earth::ecefToGeodetic(r_rx_e);
  const ElevationAzimuth ea = elevationAzimuth(g.los_e, rx.lat_rad, rx.lon_rad);
  g.elevation_rad = ea.elevation_rad;
  g.azimuth_rad = ea.azimuth_rad;
  return g;
}

std::optional<KeplerEphemeris> selectEphemeris(const std::vector<KeplerEphemeris>& ephemerides, const SatelliteId& id,
                                               const GpsTime& t) {
  const KeplerEphemeris* best = nullptr;
  double best_age = 0.0;
  for (const KeplerEphemeris& eph : ephemerides) {
    if (eph.id != id || eph.health != 0) continue;
    const double age = std::abs(secondsBetween(t, eph.toeTime()));
    if (age > eph.fit_half_interval_s) continue;
    if (best == nullptr || age < best_age) {
      best = &eph;
      best_age = age;
    }
  }
  if (best == nullptr) return std::nullopt;
  return *best;
}

UsableSpan usableSpan(const std::vector<KeplerEphemeris>& ephemerides, bool galileo, const GpsTime& reference) {
  UsableSpan span;
  for (const KeplerEphemeris& eph : ephemerides) {
    if (eph.health != 0 || (eph.id.system == System::Galileo && !galileo)) continue;
    const double toe_s = secondsBetween(eph.toeTime(), reference);
    span.first_s = std::min(span.first_s, toe_s - eph.fit_half_interval_s);
    span.last_s = std::max(span.last_s, toe_s + eph.fit_half_interval_s);
  }
  return span;
}

int usableSatellites(const std::vector<KeplerEphemeris>& ephemerides, bool galileo, const GpsTime& t) {
  std::map<SatelliteId, std::vector<KeplerEphemeris>> by_id;
  for (const KeplerEphemeris& eph : ephemerides)
    if (eph.id.system == System::Gps || galileo) by_id[eph.id].push_back(eph);
  int count = 0;
  for (const auto& [id, records] : by_id) count += selectEphemeris(records, id, t) ? 1 : 0;
  return count;
}

std::vector<SatelliteGeometry> visibleSatellites(const std::vector<KeplerEphemeris>& ephemerides, const GpsTime& t_rx,
                                                 const Eigen::Vector3d& r_rx_e, double elevation_mask_rad) {
  std::map<SatelliteId, std::vector<KeplerEphemeris>> by_id;
  for (const KeplerEphemeris& eph : ephemerides) by_id[eph.id].push_back(eph);
  std::vector<SatelliteGeometry> visible;
  for (const auto& [id, records] : by_id) {
    const std::optional<KeplerEphemeris> eph = selectEphemeris(records, id, t_rx);
    if (!eph) continue;
    SatelliteGeometry g = receiveGeometry(*eph, t_rx, r_rx_e);
    if (g.elevation_rad >= elevation_mask_rad) visible.push_back(g);
  }
  return visible;
}

GpsTime gpsNominalEpoch() {
  return GpsTime::fromCalendar(1993, 7, 1, 0, 0, 9.0);
}

std::vector<KeplerEphemeris> gpsNominalConstellation() {
  // GPS SPS Performance Standard, reference orbit slot assignments: per plane
  // the RAAN (deg) and per slot the argument of latitude (deg) at the epoch.
  struct Plane {
    double raan_deg;
    std::array<double, 4> arg_lat_deg;
  };
  static constexpr std::array<Plane, 6> kPlanes{{
      {272.847, {268.126, 161.786, 11.676, 41.806}},    // A1..A4
      {332.847, {80.956, 173.336, 309.976, 204.376}},   // B1..B4
      {32.847, {111.876, 11.796, 339.666, 241.556}},    // C1..C4
      {92.847, {135.226, 265.446, 35.156, 167.356}},    // D1..D4
      {152.847, {197.046, 302.596, 66.066, 333.686}},   // E1..E4
      {212.847, {238.886, 345.226, 105.206, 135.346}},  // F1..F4
  }};
  // Greenwich hour angle at the epoch, 18h36m14.4s: node longitude = RAAN - GHA.
  constexpr double kGhaDeg = (18.0 + 36.0 / 60.0 + 14.4 / 3600.0) * 15.0;
  const GpsTime epoch = gpsNominalEpoch();
  std::vector<KeplerEphemeris> satellites;
  int prn = 1;
  for (const Plane& plane : kPlanes) {
    for (double arg_lat_deg : plane.arg_lat_deg) {
      satellites.push_back(circularOrbit({System::Gps, prn++}, epoch, 26559.7e3, 55.0 * kDegToRad,
                                         (plane.raan_deg - kGhaDeg) * kDegToRad, arg_lat_deg * kDegToRad,
                                         kGmGps_m3ps2));
    }
  }
  return satellites;
}

std::vector<KeplerEphemeris> galileoNominalConstellation() {
  constexpr int kPlanes = 3, kPerPlane = 8, kPhasing = 1, kTotal = kPlanes * kPerPlane;
  const GpsTime epoch = GpsTime::fromCalendar(2020, 1, 1, 0, 0, 0.0);
  std::vector<KeplerEphemeris> satellites;
  for (int plane = 0; plane < kPlanes; ++plane) {
    for (int slot = 0; slot < kPerPlane; ++slot) {
      const double node_deg = 360.0 / kPlanes * plane;
      const double arg_lat_deg = 360.0 / kPerPlane * slot + 360.0 * kPhasing / kTotal * plane;
      satellites.push_back(circularOrbit({System::Galileo, plane * kPerPlane + slot + 1}, epoch, 29600e3,
                                         56.0 * kDegToRad, node_deg * kDegToRad, arg_lat_deg * kDegToRad,
                                         kGmGalileo_m3ps2));
    }
  }
  return satellites;
}

}  // namespace hybridnav::fusion::gnss

#pragma once
/// \file
/// GNSS time, satellite orbits and receive-time geometry.
///
/// - GpsTime: GPS week and seconds of week (Galileo system time is treated as
///   GPS time: the two are steered to within tens of nanoseconds, and RINEX 3
///   counts Galileo weeks continuous with GPS weeks).
/// - KeplerEphemeris: the IS-GPS-200 broadcast orbit model (Table 20-IV), also
///   used by Galileo (OS SIS ICD 5.1.1); almanacs (YUMA) and the nominal
///   constellations are written into the same struct with the harmonic terms zero.
/// - gpsNominalConstellation / galileoNominalConstellation: the published GPS
///   24-slot plan and the Galileo Walker 24/3/1.
/// - receiveGeometry: satellite position at transmit time, signal travel time and
///   earth rotation during the travel (Sagnac), in ONE function that the
///   pseudorange simulator and the filter both call, so they cannot disagree.
///
/// Frames: e = ECEF (WGS84), n = local NED. SI units and radians everywhere.
#include <Eigen/Core>
#include <compare>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hybridnav::fusion::gnss {

/// Speed of light in vacuum, m/s (exact).
inline constexpr double kSpeedOfLight_mps = 299792458.0;
/// Earth rotation rate of the GPS and Galileo ICDs, rad/s. It differs from the
/// WGS84 value of earth.hpp (7.292115e-5) in the 8th digit; the orbit model and
/// the Sagnac rotation must use the ICD value the ephemerides were fitted with.
inline constexpr double kEarthRateIcd_radps = 7.2921151467e-5;
/// GM of the GPS ICD (IS-GPS-200) and of the Galileo ICD, m^3/s^2.
inline constexpr double kGmGps_m3ps2 = 3.986005e14;
inline constexpr double kGmGalileo_m3ps2 = 3.986004418e14;
/// Second zonal harmonic and equatorial radius used for the secular nodal
/// regression of the nominal constellations (WGS84 values).
inline constexpr double kJ2 = 1.08262982e-3;
inline constexpr double kEquatorialRadius_m = 6378137.0;
inline constexpr double kSecondsPerWeek = 604800.0;

/// Seconds since the GPS epoch (1980-01-06 00:00:00) split into week and
/// seconds of week. Arithmetic keeps the two parts separate so that
/// differences are exact to double precision of the seconds of week.
struct GpsTime {
  long week = 0;     ///< full week number (no 1024 rollover)
  double sow = 0.0;  ///< seconds of week, [0, 604800)

  /// Calendar date and time on the GPS time scale (no leap seconds applied).
  /// Throws std::invalid_argument for an out-of-range field or a date before 1980-01-06.
  static GpsTime fromCalendar(int year, int month, int day, int hour, int minute, double second);
  /// Brings sow into [0, 604800) by carrying whole weeks.
  GpsTime normalized() const;
  /// This time plus dt seconds.
  GpsTime plus(double dt_s) const;
  bool finite() const;
};
/// a - b in seconds.
double secondsBetween(const GpsTime& a, const GpsTime& b);

enum class System { Gps, Galileo };
/// RINEX letter: 'G' or 'E'.
char systemLetter(System system);

struct SatelliteId {
  System system = System::Gps;
  int prn = 0;
  /// "G05", "E11".
  std::string str() const;
  auto operator<=>(const SatelliteId&) const = default;
};

/// One satellite's orbit and clock parameters, IS-GPS-200 broadcast form
/// (radians, metres, seconds; RINEX and YUMA angles are already radians).
struct KeplerEphemeris {
  SatelliteId id;
  long week = 0;                ///< full week of toe
  double toe_s = 0.0;           ///< time of ephemeris, seconds of `week`
  double sqrt_a = 0.0;          ///< sqrt of the semi-major axis, m^0.5
  double e = 0.0;               ///< eccentricity
  double i0 = 0.0;              ///< inclination at toe, rad
  double omega0 = 0.0;          ///< longitude of the ascending node at the start of `week`, rad
  double omega = 0.0;           ///< argument of perigee, rad
  double m0 = 0.0;              ///< mean anomaly at toe, rad
  double delta_n = 0.0;         ///< mean motion correction, rad/s
  double idot = 0.0;            ///< inclination rate, rad/s
  double omega_dot = 0.0;       ///< rate of right ascension, rad/s
  double cuc = 0.0, cus = 0.0;  ///< argument of latitude harmonic corrections, rad
  double crc = 0.0, crs = 0.0;  ///< orbit radius harmonic corrections, m
  double cic = 0.0, cis = 0.0;  ///< inclination harmonic corrections, rad
  // Satellite clock polynomial (RINEX/YUMA af0..af2 at toc).
  GpsTime toc;
  double af0_s = 0.0, af1 = 0.0, af2_per_s = 0.0;
  double gm_m3ps2 = kGmGps_m3ps2;  ///< GM of the system's ICD
  int health = 0;                  ///< 0 = healthy
  double accuracy_m = -1.0;        ///< broadcast URA/SISA, negative when unknown
  /// Half the interval around toe in which the orbit may be used, s
  /// (infinite for almanacs and nominal constellations).
  double fit_half_interval_s = 1e300;

  GpsTime toeTime() const { return {week, toe_s}; }
  /// Throws EphemerisFieldError naming the first field that is not finite or
  /// lies outside the range the broadcast messages can carry (kEphemerisRanges:
  /// the ICDs' field ranges with margin, wide enough for the GEO, IGSO and MEO
  /// orbits of every GNSS and for the eccentric Galileo E14/E18 orbits).
  void validate() const;
};

/// The field of a KeplerEphemeris that validate() rejected, so that a file
/// reader can name the line it came from.
class EphemerisFieldError : public std::invalid_argument {
 public:
  EphemerisFieldError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}
  /// The field's name as in kEphemerisRanges ("sqrt_a", "e", "toe", ...).
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Accepted range of one ephemeris field, in the struct's SI units.
struct EphemerisFieldRange {
  const char* field;
  double lo;
  double hi;
  const char* unit;
};
/// Every range validate() checks. The broadcast limits (IS-GPS-200 Table
/// 20-III, Galileo OS SIS ICD Table 60) are, for example, |Crs| < 1024 m,
/// |Cuc| < 6.2e-5 rad, |delta n| < 1.2e-8 rad/s, |af0| < 1e-3 s (GPS) and
/// 0.0625 s (Galileo); the ranges below are a few times wider.
const std::vector<EphemerisFieldRange>& ephemerisFieldRanges();

/// Half the interval around its time of applicability in which a YUMA almanac
/// orbit is used: one week (almanacs are published about weekly; one several
/// weeks old no longer says where the satellites are, and a wrong 1024-week
/// era would put them thousands of kilometres off).
inline constexpr double kAlmanacHalfInterval_s = 604800.0;

/// ECEF position (m) and velocity (m/s, relative to the rotating ECEF frame)
/// of a satellite, both expressed in the ECEF frame of the epoch they are for.
struct SatelliteState {
  Eigen::Vector3d r_e = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_e = Eigen::Vector3d::Zero();
};

/// Satellite position and velocity at GPS time t (IS-GPS-200 Table 20-IV; the
/// velocity is the analytic time derivative of the same equations). The time
/// from toe uses full weeks, so a nominal constellation can be propagated over
/// years; broadcast orbits should stay within fit_half_interval_s of toe.
SatelliteState satelliteState(const KeplerEphemeris& ephemeris, const GpsTime& t);

/// Satellite clock offset (s) at t: af0 + af1 dt + af2 dt^2 plus the
/// relativistic eccentricity term F e sqrt(A) sin(E) (IS-GPS-200 20.3.3.3.3.1).
/// Group delays (TGD/BGD) are not applied.
double satelliteClockOffset_s(const KeplerEphemeris& ephemeris, const GpsTime& t);

/// The geometry of one satellite as seen by a receiver at receive time.
struct SatelliteGeometry {
  SatelliteId id;
  GpsTime transmit_time;
  double travel_time_s = 0.0;
  /// Satellite position at transmit time, rotated into the ECEF frame of the
  /// receive time (the earth turned by omega_e * travel time meanwhile), m.
  Eigen::Vector3d r_sat_e = Eigen::Vector3d::Zero();
  /// Satellite velocity relative to ECEF, same frame, m/s.
  Eigen::Vector3d v_sat_e = Eigen::Vector3d::Zero();
  /// Geometric range |r_sat_e - r_rx_e| (rho of thesis eq. 3.32), m.
  double range_m = 0.0;
  /// Earth-rotation (Sagnac) part of range_m: range_m minus the range computed
  /// without rotating the satellite position, m (up to about +-40 m).
  double sagnac_m = 0.0;
  /// Unit line of sight from the receiver to the satellite, ECEF.
  Eigen::Vector3d los_e = Eigen::Vector3d::UnitX();
  double elevation_rad = 0.0;
  double azimuth_rad = 0.0;  ///< from north, clockwise (east positive), (-pi, pi]
};

/// Signal travel time, satellite position at transmit time and the receive-time
/// geometry for a receiver at r_rx_e (ECEF, m) at true GPS receive time t_rx.
/// Iterates tau = |R3(omega_e tau) r_sat(t_rx - tau) - r_rx| / c to below 1 ps.
/// The simulator calls it with the true position and time; a filter calls it
/// with its estimated position and its receive time corrected by the estimated
/// clock bias (an error of 1 us in t_rx moves the satellite by about 4 mm).
/// d(range_m)/d(r_rx_e) = -los_e^T up to the travel-time change (~1e-5 relative).
/// Throws std::invalid_argument if r_rx_e or t_rx is not finite.
SatelliteGeometry receiveGeometry(const KeplerEphemeris& ephemeris, const GpsTime& t_rx, const Eigen::Vector3d& r_rx_e);

/// Elevation and azimuth (rad) of the unit line of sight los_e seen from a
/// receiver at geodetic latitude/longitude (rad).
struct ElevationAzimuth {
  double elevation_rad = 0.0;
  double azimuth_rad = 0.0;
};
ElevationAzimuth elevationAzimuth(const Eigen::Vector3d& los_e, double lat_rad, double lon_rad);

/// The geometry of every satellite of `ephemerides` usable at t_rx (healthy,
/// within its fit interval; the nearest toe when a satellite has several) and
/// at or above the elevation mask (rad), sorted by satellite id.
std::vector<SatelliteGeometry> visibleSatellites(const std::vector<KeplerEphemeris>& ephemerides, const GpsTime& t_rx,
                                                 const Eigen::Vector3d& r_rx_e, double elevation_mask_rad);

/// The ephemeris of `id` to use at t: healthy, |t - toe| within its fit
/// interval, nearest toe; std::nullopt if there is none.
std::optional<KeplerEphemeris> selectEphemeris(const std::vector<KeplerEphemeris>& ephemerides, const SatelliteId& id,
                                               const GpsTime& t);

/// Seconds, relative to a reference epoch, from the first to the last instant
/// at which some satellite has a usable orbit (healthy, within its fit
/// interval); -inf/+inf for orbits without a fit interval (almanacs' limits
/// are finite, nominal constellations are not).
struct UsableSpan {
  double first_s = std::numeric_limits<double>::infinity();
  double last_s = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(first_s <= last_s); }
};
/// The usable span of the GPS records of `ephemerides` (and of the Galileo
/// ones when `galileo`), relative to `reference`; empty when no record is healthy.
UsableSpan usableSpan(const std::vector<KeplerEphemeris>& ephemerides, bool galileo, const GpsTime& reference);
/// Number of satellites (GPS, and Galileo when `galileo`) with a usable orbit at t.
int usableSatellites(const std::vector<KeplerEphemeris>& ephemerides, bool galileo, const GpsTime& t);

/// Reference epoch of the GPS slot table: 1993-07-01 00:00 UTC, i.e. 00:00:09
/// GPS time (GPS - UTC was 9 s after the leap second of 30 June 1993).
GpsTime gpsNominalEpoch();
/// Nominal GPS 24-slot constellation (GPS SPS Performance Standard, baseline
/// slot table: six planes A..F, RAAN 272.847 + 60 k deg, argument of latitude
/// per slot at the reference epoch, Greenwich hour angle 18h36m14.4s at that
/// epoch; circular, i = 55 deg, a = 26559.7 km). PRN 1..24 are given to slots
/// A1..A4, B1..B4, ..., F1..F4 in that order. The nodes precess at the secular
/// J2 rate; other perturbations are ignored (the constellation is maintained
/// against them).
std::vector<KeplerEphemeris> gpsNominalConstellation();
/// Nominal Galileo constellation: Walker 24/3/1, i = 56 deg, a = 29600 km,
/// circular; planes 120 deg apart, 8 satellites 45 deg apart in each plane, the
/// next plane phased +15 deg (360 f / T). The absolute orientation (plane 1's
/// node at longitude 0 and its first satellite at the node at 2020-01-01 00:00
/// GPS time) is a choice of ours, not a published value. PRN E01..E24, plane by plane.
std::vector<KeplerEphemeris> galileoNominalConstellation();

}  // namespace hybridnav::fusion::gnss

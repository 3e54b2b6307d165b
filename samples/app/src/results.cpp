#include "hybridnav/app/results.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "hybridnav/app/config.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::app {
namespace fs = std::filesystem;
using geometry::kRadToDeg;

namespace {
/// Marker of a DIR.partial folder that hybridnav made: only such a folder is
/// ever removed (a user's own `victim.partial` is not hybridnav's to delete).
constexpr const char* kPartialMarker = ".hybridnav-partial";
/// Longest file name component (NAME_MAX of Linux file systems), less ".partial".
constexpr std::size_t kMaxOutName = 255 - 8;
}  // namespace

ResultDir::ResultDir(const std::string& path, bool resume) {
  if (path.empty()) throw ConfigError("--out: a result folder path is required");
  fs::path p = fs::path(path).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  final_ = p.string();
  if (p.empty() || p == "." || p == "..")
    throw ConfigError("--out '" + path + "': accepted a folder name (not '.', '..' or empty)");
  for (const auto& part : p) {
    if (part.string().size() > kMaxOutName)
      throw ConfigError("--out: the name '" + part.string().substr(0, 40) + "...' has " +
                        std::to_string(part.string().size()) + " characters: accepted at most " +
                        std::to_string(kMaxOutName) + " per folder name");
  }
  std::error_code ec;
  const auto status = fs::symlink_status(p, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw ConfigError("--out " + final_ + ": cannot be used (" + ec.message() + ")");
  if (fs::exists(status) && !(fs::is_directory(status) && (fs::is_empty(p, ec) || fs::exists(p / "hybridnav.json", ec))))
    throw ConfigError("--out " + final_ + ": exists and is not a hybridnav result folder; choose another path");
  partial_ = final_ + ".partial";
  const fs::path partial(partial_);
  if (fs::exists(fs::symlink_status(partial, ec))) {
    if (!fs::is_directory(fs::symlink_status(partial, ec)) || !fs::exists(partial / kPartialMarker, ec))
      throw ConfigError("--out " + final_ + ": " + partial_ +
                        " exists and was not made by hybridnav (no " + kPartialMarker +
                        " in it); move or remove it, or choose another --out");
    if (resume) {  // a campaign's finished runs, kept
      owned_ = true;
      return;
    }
    fs::remove_all(partial, ec);
    if (ec) throw ConfigError("--out " + final_ + ": cannot remove the unfinished " + partial_ + " (" + ec.message() + ")");
  }
  if (!fs::create_directories(partial, ec) || ec)
    throw ConfigError("--out " + final_ + ": cannot create the folder " + partial_ + " (" +
                      (ec ? ec.message() : std::string("it appeared meanwhile")) + ")");
  owned_ = true;
  writeTextFile(file(kPartialMarker), "hybridnav result being written; removed when complete\n");
}

ResultDir::~ResultDir() {
  if (owned_ && !committed_ && !keep_unfinished_) {
    std::error_code ec;
    fs::remove_all(partial_, ec);
  }
}

std::string ResultDir::file(const std::string& name) const { return (fs::path(partial_) / name).string(); }

void ResultDir::commit(const std::string& command) {
  writeTextFile(file("hybridnav.json"), "{\"tool\": \"hybridnav\", \"command\": \"" + jsonEscape(command) + "\"" +
                                         extra_json_ + "}\n");
  std::error_code ec;
  fs::remove(file(kPartialMarker), ec);
  if (fs::exists(final_)) fs::remove_all(final_, ec);
  fs::rename(partial_, final_, ec);
  if (ec) throw std::runtime_error("cannot move " + partial_ + " to " + final_ + ": " + ec.message());
  committed_ = true;
}

CsvWriter::CsvWriter(const std::string& path, const std::string& header) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error(path + ": cannot open for writing");
  std::fputs(header.c_str(), file_);
  std::fputc('\n', file_);
}

CsvWriter::~CsvWriter() {
  if (file_) std::fclose(file_);
}

void CsvWriter::row(const std::vector<double>& values, int digits) {
  char buffer[64];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) std::fputc(',', file_);
    if (std::isfinite(values[i])) {
      std::snprintf(buffer, sizeof buffer, "%.*g", digits, values[i]);
      std::fputs(buffer, file_);
    } else {
      std::fputs("nan", file_);
    }
  }
  std::fputc('\n', file_);
}

void CsvWriter::close() {
  if (file_ && (std::fflush(file_) != 0 || std::ferror(file_))) throw std::runtime_error(path_ + ": write error");
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

void writeNavCsv(const std::string& path, const std::vector<fusion::NavSample>& samples, bool with_sigma,
                 const std::vector<fusion::NavSigma>& sigma) {
  std::string header = "t_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg";
  if (with_sigma)
    header +=
        ",sigma_n_m,sigma_e_m,sigma_h_m,sigma_vn_mps,sigma_ve_mps,sigma_vd_mps,sigma_roll_deg,sigma_pitch_deg,"
        "sigma_yaw_deg";
  CsvWriter csv(path, header);
  const double nan = std::nan("");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const fusion::NavSample& s = samples[i];
    std::vector<double> row = {s.t_s,      s.position.lat_rad * kRadToDeg, s.position.lon_rad * kRadToDeg,
                               s.position.h_m, s.v_n.x(), s.v_n.y(), s.v_n.z(),
                               s.euler_rad.x() * kRadToDeg, s.euler_rad.y() * kRadToDeg, s.euler_rad.z() * kRadToDeg};
    if (with_sigma && i < sigma.size()) {
      const fusion::NavSigma& g = sigma[i];
      for (int k = 0; k < 3; ++k) row.push_back(g.position_n_m[k]);
      for (int k = 0; k < 3; ++k) row.push_back(g.velocity_n_mps[k]);
      for (int k = 0; k < 3; ++k) row.push_back(g.euler_rad[k] * kRadToDeg);
    } else if (with_sigma) {
      row.insert(row.end(), 9, nan);
    }
    csv.row(row, 13);
  }
  csv.close();
}

void writeErrorsCsv(const std::string& path, const std::vector<fusion::NavSample>& truth,
                    const std::vector<fusion::NavSample>& nav) {
  CsvWriter csv(path,
                "t_s,north_m,east_m,down_m,horizontal_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg");
  for (std::size_t i = 0; i < truth.size() && i < nav.size(); ++i) {
    const fusion::NavError e = fusion::navError(nav[i], truth[i]);
    csv.row({e.t_s, e.position_n_m.x(), e.position_n_m.y(), e.position_n_m.z(), e.position_n_m.head<2>().norm(),
             e.velocity_n_mps.x(), e.velocity_n_mps.y(), e.velocity_n_mps.z(), e.euler_rad.x() * kRadToDeg,
             e.euler_rad.y() * kRadToDeg, e.euler_rad.z() * kRadToDeg},
            8);
  }
  csv.close();
}

void writeImuCsv(const std::string& path, const std::vector<fusion::ImuIncrement>& imu) {
  CsvWriter csv(path, "t_s,dt_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps");
  for (const auto& m : imu)
    csv.row({m.t_s, m.dt_s, m.dtheta_b.x(), m.dtheta_b.y(), m.dtheta_b.z(), m.dv_b.x(), m.dv_b.y(), m.dv_b.z()}, 15);
  csv.close();
}

void writeGnssCsv(const std::string& path, const std::vector<fusion::gnss::GnssEpoch>& epochs) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  std::fputs(
      "t_s,gps_week,sat,pseudorange_m,sigma_m,elevation_deg,azimuth_deg,cn0_dbhz,range_m,clock_bias_m,"
      "err_sat_eph_m,err_iono_m,err_tropo_m,err_multipath_m,err_noise_m\n",
      f);
  for (const auto& e : epochs)
    for (const auto& m : e.measurements)
      std::fprintf(f, "%.3f,%ld,%s,%.4f,%.4f,%.4f,%.4f,%.2f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", e.time.sow,
                   e.time.week, m.id.str().c_str(), m.pseudorange_m, m.sigma_m,
                   m.geometry.elevation_rad * kRadToDeg, m.geometry.azimuth_rad * kRadToDeg, m.cn0_dbhz,
                   m.geometry.range_m, e.clock_bias_m, m.errors.sat_eph_m, m.errors.iono_m, m.errors.tropo_m,
                   m.errors.multipath_m, m.errors.noise_m);
  const bool bad = std::fflush(f) != 0 || std::ferror(f);
  std::fclose(f);
  if (bad) throw std::runtime_error(path + ": write error");
}

void writeBaroCsv(const std::string& path, const std::vector<double>& t_s, const std::vector<double>& h_m) {
  CsvWriter csv(path, "t_s,h_baro_m");
  for (std::size_t i = 0; i < t_s.size(); ++i) csv.row({t_s[i], h_m[i]}, 12);
  csv.close();
}

void writeConfigUsed(const std::string& path, const std::map<std::string, std::string>& used,
                     const std::string& comment) {
  std::string text =
      "# Every scenario key used by this run with its value, defaults included\n"
      "# (units as in the key names; see assets/scenarios/lfbo_approach.yaml).\n";
  for (const auto& [k, v] : used) text += k + ": " + (v.empty() ? "\"\"" : v) + "\n";
  text += comment;
  writeTextFile(path, text);
}

void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path + ": write error");
}

std::string jsonEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (c == '\n') out += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) out += ' ';
    else out += c;
  }
  return out;
}

std::string jsonNumber(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

}  // namespace hybridnav::app

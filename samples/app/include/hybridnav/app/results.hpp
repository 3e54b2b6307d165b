#pragma once
/// \file
/// Result folders and the files in them (formats in shared DESIGN.md).
/// A result folder is written as DIR.partial and renamed to DIR only when
/// complete, so a failed or interrupted run never leaves a folder that looks
/// complete.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "hybridnav/fusion/evaluation.hpp"
#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::app {

class ResultDir {
 public:
  /// Refuses (ConfigError) if `path` exists and is not an earlier hybridnav
  /// result folder (one holding `hybridnav.json`), if `path`.partial exists
  /// and is not an unfinished hybridnav folder (one holding
  /// `.hybridnav-partial`), or if a folder name is longer than 247 characters.
  /// With `resume`, an existing unfinished DIR.partial is kept as it is (a
  /// campaign's finished runs) instead of being replaced.
  explicit ResultDir(const std::string& path, bool resume = false);
  ~ResultDir();
  ResultDir(const ResultDir&) = delete;
  ResultDir& operator=(const ResultDir&) = delete;
  /// Path of a file inside the folder being written.
  std::string file(const std::string& name) const;
  /// Writes the marker, replaces any earlier result and renames into place.
  void commit(const std::string& command);
  const std::string& finalPath() const { return final_; }
  /// Members added to hybridnav.json after "command" (`, "key": value` text).
  void addJson(const std::string& members) { extra_json_ += members; }
  /// Keeps DIR.partial if the folder is never committed (a failed or
  /// interrupted campaign keeps its finished runs for --resume).
  void keepUnfinished() { keep_unfinished_ = true; }

 private:
  std::string final_;
  std::string partial_;
  std::string extra_json_;
  bool owned_ = false;
  bool committed_ = false;
  bool keep_unfinished_ = false;
};

/// A buffered CSV writer with one header line; throws on I/O errors.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::string& header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  /// Appends one row of numbers printed with %.*g (`digits` significant).
  void row(const std::vector<double>& values, int digits = 12);
  void close();

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// truth.csv / nav.csv (DESIGN.md columns); nav adds the one-sigma columns,
/// `nan` when no filter estimates them.
void writeNavCsv(const std::string& path, const std::vector<fusion::NavSample>& samples, bool with_sigma,
                 const std::vector<fusion::NavSigma>& sigma = {});
/// errors.csv: nav minus truth, NED metres, m/s and degrees.
void writeErrorsCsv(const std::string& path, const std::vector<fusion::NavSample>& truth,
                    const std::vector<fusion::NavSample>& nav);
void writeImuCsv(const std::string& path, const std::vector<fusion::ImuIncrement>& imu);
/// gnss.csv: one row per satellite and epoch. t_s here is seconds of the GPS
/// week (DESIGN.md), with the week in gps_week; errors are the simulated truth.
void writeGnssCsv(const std::string& path, const std::vector<fusion::gnss::GnssEpoch>& epochs);
void writeBaroCsv(const std::string& path, const std::vector<double>& t_s, const std::vector<double>& h_m);
/// config_used.yaml: every key used, one `dotted.key: value` a line, then `comment` (# lines).
void writeConfigUsed(const std::string& path, const std::map<std::string, std::string>& used,
                     const std::string& comment = "");
void writeTextFile(const std::string& path, const std::string& text);

/// JSON string escaping.
std::string jsonEscape(const std::string& s);
/// A number for JSON (null if not finite).
std::string jsonNumber(double v, int digits = 6);

}  // namespace hybridnav::app

#pragma once
/// \file
/// What a result folder records of its own runs, so that any run can be
/// repeated exactly from the folder (`hybridnav run --replay DIR`): the
/// command's arguments, the sensors, and per run the seed and the GNSS start
/// epoch it drew (hybridnav.json), every scenario key with a value that reads
/// back bit-identical (config_used.yaml).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::app {

struct ReplayRecord {
  std::string dir;
  std::string sensors;  ///< as given to --sensors (empty for simulate)
  /// Per run: the seed and the drawn GNSS time at t = 0.
  std::vector<std::pair<std::uint64_t, fusion::gnss::GpsTime>> starts;
};

/// Reads DIR/hybridnav.json; ConfigError naming the file when DIR is not a
/// result folder that records its runs.
ReplayRecord readReplayRecord(const std::string& dir);

/// Throws std::runtime_error (an internal failure) if a run of a seed the
/// record holds drew another GNSS start epoch than recorded.
void checkReplay(const ReplayRecord& record, const std::vector<std::uint64_t>& seeds,
                 const std::vector<fusion::RunResult>& runs);

/// `, "args": [...], "sensors": "...", "runs": [{"seed": S, "gnss_start": {"week": W, "sow": X}}, ...]`
/// for hybridnav.json (sow with 17 significant digits: exact).
std::string runRecordJson(const std::vector<std::string>& args, const std::string& sensors,
                          const std::vector<std::uint64_t>& seeds, const std::vector<fusion::RunResult>& runs);

/// Comment lines for config_used.yaml naming each run's seed and drawn GNSS start.
std::string drawsComment(const std::vector<std::uint64_t>& seeds, const std::vector<fusion::RunResult>& runs);

}  // namespace hybridnav::app

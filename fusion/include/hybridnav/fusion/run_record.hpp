#pragma once
/// \file
/// The record of one run of a Monte Carlo campaign: what the run contributes
/// to the pooled statistics (montecarlo.hpp), as a file written when the run
/// finishes. The records hold the run's numbers bit for bit, so pooling the
/// records of seeds S .. S+N-1 in seed order gives the same figures whichever
/// process, thread or machine produced them, and whenever.
///
/// Kept from the RunResult: the output-rate truth and navigation samples and
/// the filter's one-sigma (the window, epoch, outage and final-error
/// statistics read them), the NEES samples, the update statistics per
/// sensor, each source's metrics and files (only the first run has files)
/// and the run's scalars. Left out: the raw sensor logs of `simulate` (IMU
/// increments, GNSS epochs, baro samples) and the NEES split by block.
///
/// File layout, numbers in the host's byte order (checked when read):
///   "HNAVRUN1", u32 layout version, u32 byte-order mark 0x01020304,
///   u64 payload size, u64 FNV-1a 64 of the payload, payload.
/// A truncated file, another layout or a wrong checksum is not a record.
#include <cstdint>
#include <string>
#include <string_view>

#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::fusion {

struct RunRecord {
  /// The campaign it belongs to: its configuration and the program version
  /// (the app's campaign key); a record of another campaign is not reused.
  std::string campaign;
  std::uint64_t seed = 0;
  /// Empty when the run finished (`result` holds it); otherwise why it failed.
  std::string error;
  RunResult result;
  bool finished() const { return error.empty(); }
};

/// The record of a finished run: the parts of `result` listed above.
RunRecord finishedRecord(const std::string& campaign, std::uint64_t seed, RunResult result);
/// The record of a run that threw `error`.
RunRecord failedRecord(const std::string& campaign, std::uint64_t seed, const std::string& error);

std::string encodeRunRecord(const RunRecord& record);
/// Throws std::runtime_error saying what is wrong when `bytes` is not a whole record.
RunRecord decodeRunRecord(const std::string& bytes);

/// Writes the record atomically: to a temporary file beside `path`, flushed
/// to the disk, then renamed, so that a process killed at any instant leaves
/// either no record or a whole one. Throws std::runtime_error on I/O errors.
void writeRunRecord(const std::string& path, const RunRecord& record);
/// Throws std::runtime_error "<path>: <why>" when the file is missing or not a record.
RunRecord readRunRecord(const std::string& path);

/// FNV-1a, 64 bits: a checksum that is the same on every machine and build.
std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace hybridnav::fusion

#include "hybridnav/fusion/run_record.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>

namespace hybridnav::fusion {
namespace {

constexpr char kMagic[8] = {'H', 'N', 'A', 'V', 'R', 'U', 'N', '1'};
constexpr std::uint32_t kLayout = 1;
constexpr std::uint32_t kByteOrder = 0x01020304;
constexpr std::size_t kHeaderBytes = sizeof kMagic + 2 * sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t);

/// Appends numbers as their bytes (doubles bit for bit, NaN payloads included).
class Writer {
 public:
  template <typename T>
  requires std::is_arithmetic_v<T>
  void put(T value) { bytes_.append(reinterpret_cast<const char*>(&value), sizeof value); }
  void put(const std::string& text) {
    put<std::uint64_t>(text.size());
    bytes_ += text;
  }
  template <int N>
  void put(const Eigen::Matrix<double, N, 1>& v) {
    for (int i = 0; i < N; ++i) put(v[i]);
  }
  void put(const NavSample& s) {
    put(s.t_s), put(s.position.lat_rad), put(s.position.lon_rad), put(s.position.h_m);
    put(s.v_n), put(s.euler_rad);
  }
  void put(const NavSigma& s) { put(s.position_n_m), put(s.velocity_n_mps), put(s.euler_rad); }
  void put(const SensorStatistics& s) {
    put(s.accepted), put(s.rejected_gate), put(s.rejected_invalid), put(s.rejected_singular);
    put(s.rejected_late), put(s.nis_sum), put(s.dof_sum), put(s.nis_above_95);
  }
  void put(const SourceOutputs& s) {
    putMap(s.files);
    putMap(s.metrics);
  }
  template <typename T>
  void putVector(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    for (const T& v : values) put(v);
  }
  template <typename V>
  void putMap(const std::map<std::string, V>& values) {
    put<std::uint64_t>(values.size());
    for (const auto& [key, v] : values) put(key), put(v);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads what Writer wrote; throws on reading past the end.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  requires std::is_arithmetic_v<T> T get() {
    T value;
    std::memcpy(&value, take(sizeof value), sizeof value);
    return value;
  }
  std::string getString() {
    const std::uint64_t n = count(1);
    return std::string(take(n), n);
  }
  template <int N>
  void get(Eigen::Matrix<double, N, 1>& v) {
    for (int i = 0; i < N; ++i) v[i] = get<double>();
  }
  void get(NavSample& s) {
    s.t_s = get<double>(), s.position.lat_rad = get<double>(), s.position.lon_rad = get<double>();
    s.position.h_m = get<double>();
    get(s.v_n), get(s.euler_rad);
  }
  void get(NavSigma& s) { get(s.position_n_m), get(s.velocity_n_mps), get(s.euler_rad); }
  void get(double& v) { v = get<double>(); }
  void get(std::string& v) { v = getString(); }
  void get(SensorStatistics& s) {
    s.accepted = get<std::uint64_t>(), s.rejected_gate = get<std::uint64_t>();
    s.rejected_invalid = get<std::uint64_t>(), s.rejected_singular = get<std::uint64_t>();
    s.rejected_late = get<std::uint64_t>(), s.nis_sum = get<double>(), s.dof_sum = get<std::uint64_t>();
    s.nis_above_95 = get<std::uint64_t>();
  }
  void get(SourceOutputs& s) {
    getMap(s.files);
    getMap(s.metrics);
  }
  template <typename T>
  void getVector(std::vector<T>& values, std::size_t min_bytes_each) {
    values.resize(count(min_bytes_each));
    for (T& v : values) get(v);
  }
  template <typename V>
  void getMap(std::map<std::string, V>& values) {
    const std::uint64_t n = count(2 * sizeof(std::uint64_t));
    for (std::uint64_t i = 0; i < n; ++i) {
      std::string key = getString();
      get(values[key]);
    }
  }
  bool atEnd() const { return at_ == bytes_.size(); }

 private:
  /// A count of items of at least `min_bytes` each, refused if they cannot fit.
  std::uint64_t count(std::size_t min_bytes) {
    const auto n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / min_bytes) throw std::runtime_error("truncated (a count runs past the end)");
    return n;
  }
  const char* take(std::size_t n) {
    if (n > bytes_.size() - at_) throw std::runtime_error("truncated");
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
};

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

RunRecord finishedRecord(const std::string& campaign, std::uint64_t seed, RunResult result) {
  RunRecord r;
  r.campaign = campaign;
  r.seed = seed;
  r.result = std::move(result);
  // What the pooled statistics do not read.
  r.result.baro_t_s.clear();
  r.result.baro_h_m.clear();
  r.result.imu.clear();
  r.result.gnss.clear();
  r.result.nees_parts.clear();
  return r;
}

RunRecord failedRecord(const std::string& campaign, std::uint64_t seed, const std::string& error) {
  RunRecord r;
  r.campaign = campaign;
  r.seed = seed;
  r.error = error.empty() ? "failed (no message)" : error;
  return r;
}

std::string encodeRunRecord(const RunRecord& record) {
  Writer payload;
  payload.put(record.campaign);
  payload.put(record.seed);
  payload.put(record.error);
  if (record.finished()) {
    const RunResult& r = record.result;
    payload.putVector(r.truth);
    payload.putVector(r.nav);
    payload.putVector(r.sigma);
    payload.putVector(r.nees_t_s);
    payload.putVector(r.nees);
    payload.putMap(r.statistics);
    payload.putMap(r.source_outputs);
    payload.put(static_cast<std::int64_t>(r.gnss_start.week));
    payload.put(r.gnss_start.sow);
    payload.put(r.fusion_delay_s);
    payload.put(r.touchdown_t_s);
    payload.put(r.filter_wall_s);
  }
  Writer file;
  file.bytes().append(kMagic, sizeof kMagic);
  file.put(kLayout);
  file.put(kByteOrder);
  file.put<std::uint64_t>(payload.bytes().size());
  file.put(fnv1a64(payload.bytes()));
  file.bytes() += payload.bytes();
  return std::move(file.bytes());
}

RunRecord decodeRunRecord(const std::string& bytes) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("not a hybridnav run record");
  Reader header(std::string_view(bytes).substr(sizeof kMagic, kHeaderBytes - sizeof kMagic));
  const auto layout = header.get<std::uint32_t>();
  if (layout != kLayout)
    throw std::runtime_error("record layout " + std::to_string(layout) + " (this program reads layout " +
                             std::to_string(kLayout) + ")");
  if (header.get<std::uint32_t>() != kByteOrder) throw std::runtime_error("written on a machine of another byte order");
  const auto size = header.get<std::uint64_t>();
  const auto checksum = header.get<std::uint64_t>();
  const std::string_view payload = std::string_view(bytes).substr(kHeaderBytes);
  if (payload.size() != size)
    throw std::runtime_error("truncated (" + std::to_string(payload.size()) + " of " + std::to_string(size) +
                             " bytes)");
  if (fnv1a64(payload) != checksum) throw std::runtime_error("checksum mismatch (the file is damaged)");
  Reader in(payload);
  RunRecord record;
  record.campaign = in.getString();
  record.seed = in.get<std::uint64_t>();
  record.error = in.getString();
  if (record.finished()) {
    RunResult& r = record.result;
    in.getVector(r.truth, 10 * sizeof(double));
    in.getVector(r.nav, 10 * sizeof(double));
    in.getVector(r.sigma, 9 * sizeof(double));
    in.getVector(r.nees_t_s, sizeof(double));
    in.getVector(r.nees, sizeof(double));
    in.getMap(r.statistics);
    in.getMap(r.source_outputs);
    r.gnss_start.week = static_cast<long>(in.get<std::int64_t>());
    r.gnss_start.sow = in.get<double>();
    r.fusion_delay_s = in.get<double>();
    r.touchdown_t_s = in.get<double>();
    r.filter_wall_s = in.get<double>();
  }
  if (!in.atEnd()) throw std::runtime_error("trailing bytes after the record");
  return record;
}

void writeRunRecord(const std::string& path, const RunRecord& record) {
  const std::string bytes = encodeRunRecord(record);
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(temporary.c_str(), "wb");
  if (!f) throw std::runtime_error(temporary + ": cannot open for writing (" + std::strerror(errno) + ")");
  const bool written =
      std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int error = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    std::remove(temporary.c_str());
    throw std::runtime_error(temporary + ": write error (" + std::strerror(error) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot rename the record into place (" + ec.message() + ")");
  }
}

RunRecord readRunRecord(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(path + ": cannot open");
  // One read into a buffer of the file's size: records are about 1 MB and rank 0 reads every one.
  std::string bytes(static_cast<std::size_t>(in.tellg()), '\0');
  in.seekg(0);
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())))
    throw std::runtime_error(path + ": read error");
  try {
    return decodeRunRecord(bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace hybridnav::fusion

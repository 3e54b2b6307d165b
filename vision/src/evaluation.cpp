#include "hybridnav/vision/evaluation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace hybridnav::vision {
namespace fs = std::filesystem;
using geometry::kRunwayCornerCount;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

/// A CSV file read line by line; every error names the file and the line.
class CsvReader {
 public:
  CsvReader(const std::string& path, const std::vector<std::string>& columns) : path_(path), in_(path) {
    if (!in_) throw std::runtime_error(path + ": cannot open the file");
    std::string header;
    if (!std::getline(in_, header)) throw std::runtime_error(path + ":1: empty file (expected a header line)");
    line_ = 1;
    strip(header);
    const std::vector<std::string> names = splitCsv(header);
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (i >= names.size() || names[i] != columns[i]) {
        std::string expected;
        for (const auto& c : columns) expected += (expected.empty() ? "" : ",") + c;
        throw std::runtime_error(path + ":1: unexpected header (expected the columns " + expected + ")");
      }
    columns_ = columns.size();
  }

  /// The next data row (empty lines skipped); false at the end.
  bool next(std::vector<std::string>& fields) {
    std::string text;
    while (std::getline(in_, text)) {
      ++line_;
      strip(text);
      if (text.empty()) continue;
      fields = splitCsv(text);
      if (fields.size() < columns_)
        fail("truncated row (" + std::to_string(fields.size()) + " fields, expected " + std::to_string(columns_) + ")");
      return true;
    }
    return false;
  }

  double number(const std::string& field, const char* column) const {
    std::size_t used = 0;
    double value = kNaN;
    try {
      value = std::stod(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (field.empty() || used != field.size())
      fail(std::string("column ") + column + ": '" + field + "' is not a number");
    return value;
  }

  long integer(const std::string& field, const char* column) const {
    const double v = number(field, column);
    if (!(std::isfinite(v) && v == std::floor(v) && v >= 0.0 && v < 1e15))
      fail(std::string("column ") + column + ": '" + field + "' is not a non-negative integer");
    return static_cast<long>(v);
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path_ + ":" + std::to_string(line_) + ": " + what);
  }
  long line() const { return line_; }

 private:
  static void strip(std::string& s) {
    while (!s.empty() && (s.back() == '\r' || s.back() == '\n' || s.back() == ' ')) s.pop_back();
  }
  std::string path_;
  std::ifstream in_;
  long line_ = 0;
  std::size_t columns_ = 0;
};

/// render.visibility from config_used.yaml ("clear" when the key is absent:
/// the renderer's default). A tiny line scan: vision knows no YAML library,
/// and config_used.yaml is the renderer's flat "key: value" echo.
std::string readVisibility(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  std::string line;
  const std::string key = "render.visibility:";
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    std::string value = line.substr(key.size());
    const auto comment = value.find('#');
    if (comment != std::string::npos) value.resize(comment);
    value.erase(0, value.find_first_not_of(" \t\"'"));
    while (!value.empty() &&
           (value.back() == ' ' || value.back() == '\r' || value.back() == '"' || value.back() == '\''))
      value.pop_back();
    return value.empty() ? "clear" : value;
  }
  return "clear";
}

double hypot2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - b).norm();
}

/// Accumulates the figures of one set of corners.
struct Accumulator {
  long eligible = 0, detected = 0, false_positives = 0;
  std::vector<double> errors;  ///< matched corners
  std::vector<double> nees;    ///< matched corners (nan when the covariance is singular)

  void add(const Accumulator& o) {
    eligible += o.eligible;
    detected += o.detected;
    false_positives += o.false_positives;
    errors.insert(errors.end(), o.errors.begin(), o.errors.end());
    nees.insert(nees.end(), o.nees.begin(), o.nees.end());
  }

  ErrorStats stats(double gross_px) const {
    ErrorStats s;
    s.eligible = eligible;
    s.detected = detected;
    s.matched = static_cast<long>(errors.size());
    s.false_positives = false_positives;
    long gross = false_positives;
    double sum2 = 0.0, sum2_in = 0.0, nees_in = 0.0, nees_all = 0.0;
    long in = 0, nees_in_n = 0, nees_all_n = 0;
    for (std::size_t i = 0; i < errors.size(); ++i) {
      const double e = errors[i];
      sum2 += e * e;
      const bool is_gross = e > gross_px;
      if (is_gross)
        ++gross;
      else
        sum2_in += e * e, ++in;
      if (std::isfinite(nees[i])) {
        nees_all += nees[i], ++nees_all_n;
        if (!is_gross) nees_in += nees[i], ++nees_in_n;
      }
    }
    s.gross = gross;
    if (eligible > 0) s.detection_rate = static_cast<double>(detected) / static_cast<double>(eligible);
    if (!errors.empty()) {
      s.rms_px = std::sqrt(sum2 / static_cast<double>(errors.size()));
      s.p95_px = quantile(errors, 0.95);
      s.max_px = *std::max_element(errors.begin(), errors.end());
    }
    if (in > 0) s.rms_inliers_px = std::sqrt(sum2_in / static_cast<double>(in));
    const long reported = s.matched + false_positives;
    if (reported > 0) s.gross_rate = static_cast<double>(gross) / static_cast<double>(reported);
    if (nees_in_n > 0) {
      s.nees_mean = nees_in / static_cast<double>(nees_in_n);
      s.nees_per_dof = 0.5 * s.nees_mean;
    }
    if (nees_all_n > 0) s.nees_per_dof_all = 0.5 * nees_all / static_cast<double>(nees_all_n);
    return s;
  }
};

double neesOf(const Eigen::Vector2d& e, const Eigen::Matrix2d& cov) {
  const double det = cov.determinant();
  if (!(det > 0.0) || !std::isfinite(det)) return kNaN;
  return e.dot(cov.inverse() * e);
}

}  // namespace

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double position = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double f = position - static_cast<double>(below);
  return values[below] + f * (values[above] - values[below]);
}

int rangeBin(double range_m) {
  if (!(range_m < 8000.0)) return 4;
  if (range_m < 1000.0) return 0;
  if (range_m < 2000.0) return 1;
  if (range_m < 4000.0) return 2;
  return 3;
}

double runwayWidth_px(const std::array<TruthCorner, kRunwayCornerCount>& truth) {
  auto width = [&](RunwayCorner a, RunwayCorner b) {
    const TruthCorner& l = truth[static_cast<int>(a)];
    const TruthCorner& r = truth[static_cast<int>(b)];
    if (!l.present || !r.present || !l.uv.allFinite() || !r.uv.allFinite()) return kNaN;
    return hypot2(l.uv, r.uv);
  };
  const double near = width(RunwayCorner::NearLeft, RunwayCorner::NearRight);
  const double far = width(RunwayCorner::FarLeft, RunwayCorner::FarRight);
  if (std::isnan(near)) return far;
  if (std::isnan(far)) return near;
  return std::max(near, far);
}

bool pastThreshold(const std::array<TruthCorner, kRunwayCornerCount>& truth) {
  const TruthCorner& l = truth[static_cast<int>(RunwayCorner::NearLeft)];
  return !l.present || !l.uv.allFinite();
}

Sequence loadSequence(const std::string& dir) {
  Sequence sequence;
  sequence.dir = dir;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder (expected a `hybridnav render` result)");
  const fs::path root(dir);
  const std::string config = (root / "config_used.yaml").string();
  if (!fs::exists(config)) throw std::runtime_error(config + ": file not found");
  sequence.visibility = readVisibility(config);

  std::map<long, std::size_t> index;  // frame number -> position in frames
  {
    const std::string path = (root / "frames.csv").string();
    if (!fs::exists(path)) throw std::runtime_error(path + ": file not found");
    CsvReader csv(path, {"frame", "t_s", "file", "x_l_m", "y_l_m", "z_l_m", "height_m", "distance_to_threshold_m"});
    std::vector<std::string> f;
    while (csv.next(f)) {
      SequenceFrame frame;
      frame.frame = csv.integer(f[0], "frame");
      frame.t_s = csv.number(f[1], "t_s");
      if (f[2].empty()) csv.fail("column file: empty");
      frame.image_path = (root / f[2]).string();
      frame.height_m = csv.number(f[6], "height_m");
      frame.distance_to_threshold_m = csv.number(f[7], "distance_to_threshold_m");
      if (!fs::exists(frame.image_path)) csv.fail("image " + frame.image_path + " not found");
      if (!index.emplace(frame.frame, sequence.frames.size()).second)
        csv.fail("frame " + std::to_string(frame.frame) + " listed twice");
      sequence.frames.push_back(std::move(frame));
    }
    if (sequence.frames.empty()) throw std::runtime_error(path + ": no frame");
  }
  const std::string path = (root / "groundtruth.csv").string();
  if (!fs::exists(path)) throw std::runtime_error(path + ": file not found");
  {
    CsvReader csv(path, {"frame", "t_s", "corner", "u_px", "v_px", "visible", "range_m"});
    std::vector<std::string> f;
    while (csv.next(f)) {
      const long frame = csv.integer(f[0], "frame");
      const auto it = index.find(frame);
      if (it == index.end()) csv.fail("frame " + std::to_string(frame) + " is not in frames.csv");
      RunwayCorner corner{};
      if (!geometry::parseCornerName(f[2], corner)) continue;  // another landmark of the asset
      TruthCorner& t = sequence.frames[it->second].truth[static_cast<int>(corner)];
      if (t.present) csv.fail("corner " + f[2] + " of frame " + std::to_string(frame) + " listed twice");
      t.present = true;
      t.uv = {csv.number(f[3], "u_px"), csv.number(f[4], "v_px")};
      const long visible = csv.integer(f[5], "visible");
      if (visible > 1) csv.fail("column visible: '" + f[5] + "' (accepted 0 or 1)");
      t.visible = visible == 1;
      t.range_m = csv.number(f[6], "range_m");
      if (t.visible && !t.uv.allFinite()) csv.fail("a visible corner without finite u_px, v_px");
    }
  }
  for (const SequenceFrame& frame : sequence.frames)
    for (int c = 0; c < kRunwayCornerCount; ++c)
      if (!frame.truth[c].present)
        throw std::runtime_error(path + ": frame " + std::to_string(frame.frame) + " has no " +
                                 geometry::cornerName(static_cast<RunwayCorner>(c)) +
                                 " row (truncated or incomplete file?)");
  return sequence;
}

std::vector<EvaluatedFrame> evaluatedFrames(const Sequence& sequence, const std::vector<FrameResult>& results) {
  if (results.size() != sequence.frames.size())
    throw std::invalid_argument("evaluatedFrames: " + std::to_string(results.size()) + " results for " +
                                std::to_string(sequence.frames.size()) + " frames");
  std::vector<EvaluatedFrame> out(results.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    out[i].frame = sequence.frames[i].frame;
    out[i].t_s = sequence.frames[i].t_s;
    out[i].truth = sequence.frames[i].truth;
    out[i].result = results[i];
  }
  return out;
}

namespace {

std::uint32_t bigEndian(const std::vector<unsigned char>& b, std::size_t at, int bytes) {
  std::uint32_t value = 0;
  for (int k = 0; k < bytes; ++k) value = (value << 8) | b[at + static_cast<std::size_t>(k)];
  return value;
}

struct HeaderSize {
  std::uint32_t width = 0, height = 0;
};

/// PNG (ISO/IEC 15948): signature, IHDR first (width, height), IEND last.
HeaderSize pngSize(const std::vector<unsigned char>& b, const std::string& name) {
  if (b.size() < 33 || std::string(b.begin() + 12, b.begin() + 16) != "IHDR")
    throw ImageFileError(name + ": not a complete PNG image (no IHDR header)");
  static const std::string kEnd = "IEND";
  if (std::search(b.begin() + 33, b.end(), kEnd.begin(), kEnd.end()) == b.end())
    throw ImageFileError(name + ": PNG image ends early (no IEND chunk: truncated file?)");
  return {bigEndian(b, 16, 4), bigEndian(b, 20, 4)};
}

/// JPEG (ITU-T T.81 B.1): markers up to the first start of scan; the frame
/// header (SOFn) holds the size; an end-of-image marker must follow the scan
/// (entropy-coded data never contain FF D9: an FF there is stuffed with 00).
HeaderSize jpegSize(const std::vector<unsigned char>& b, const std::string& name) {
  std::size_t at = 2;
  std::optional<HeaderSize> size;
  std::size_t scan = 0;
  while (at + 4 <= b.size()) {
    if (b[at] != 0xFF) throw ImageFileError(name + ": not a valid JPEG image (bad marker structure)");
    const unsigned char marker = b[at + 1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // markers without a length
      at += 2;
      continue;
    }
    const std::size_t length = bigEndian(b, at + 2, 2);
    if (length < 2 || at + 2 + length > b.size())
      throw ImageFileError(name + ": JPEG image ends early (a header segment is cut: truncated file?)");
    const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame && length >= 7) size = HeaderSize{bigEndian(b, at + 7, 2), bigEndian(b, at + 5, 2)};
    if (marker == 0xDA) {
      scan = at + 2 + length;
      break;
    }
    at += 2 + length;
  }
  if (!size || scan == 0) throw ImageFileError(name + ": JPEG image ends early (no frame header or scan)");
  bool end_of_image = false;
  for (std::size_t k = b.size() - 1; k > scan && !end_of_image; --k) end_of_image = b[k - 1] == 0xFF && b[k] == 0xD9;
  if (!end_of_image) throw ImageFileError(name + ": JPEG image ends early (no end-of-image marker: truncated file?)");
  return *size;
}

}  // namespace

cv::Mat decodeImage(const std::vector<unsigned char>& bytes, const std::string& name) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  HeaderSize size;
  if (bytes.size() >= 8 && std::equal(kPng, kPng + 8, bytes.begin())) {
    size = pngSize(bytes, name);
  } else if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
    size = jpegSize(bytes, name);
  } else {
    throw ImageFileError(name + ": not a PNG or JPEG image");
  }
  if (size.width == 0 || size.height == 0 || size.width > kMaxImageSide_px || size.height > kMaxImageSide_px)
    throw ImageFileError(name + ": " + std::to_string(size.width) + " x " + std::to_string(size.height) +
                             " px: accepted 1 to " + std::to_string(kMaxImageSide_px) + " px on each side");
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty() || image.cols != static_cast<int>(size.width) || image.rows != static_cast<int>(size.height))
    throw ImageFileError(name + ": not a readable PNG or JPEG image");
  return image;
}

cv::Mat readImage(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ImageFileError(path + ": image file not found");
  if (fs::is_directory(path, ec)) throw ImageFileError(path + ": is a folder, not an image");
  // An 8192 x 8192 PNG compresses random pixels to about 200 MB.
  constexpr std::uintmax_t kMaxFileBytes = 512u << 20;
  const std::uintmax_t file_bytes = fs::file_size(path, ec);
  if (ec || file_bytes > kMaxFileBytes)
    throw ImageFileError(path + ": " + (ec ? "cannot read the file size" : std::to_string(file_bytes) + " bytes") +
                             ": accepted an image file of at most 512 MiB");
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(file_bytes));
  if (!in || !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size())))
    throw ImageFileError(path + ": cannot read the file");
  return decodeImage(bytes, path);
}

CornerPrior priorFromDetection(const CornerDetection& detection, double min_sigma_px) {
  CornerPrior prior;
  prior.corner = detection.corner;
  prior.uv = detection.uv;
  const double floor = min_sigma_px * min_sigma_px;
  Eigen::Matrix2d cov = 0.5 * (detection.cov_px2 + detection.cov_px2.transpose());
  if (!cov.allFinite()) cov = Eigen::Matrix2d::Identity() * floor;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d values = eig.eigenvalues().cwiseMax(floor);
  prior.cov_px2 = eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
  return prior;
}

std::vector<std::vector<FrameResult>> runDetectors(const Sequence& sequence,
                                                   const std::vector<RunwayDetector>& detectors,
                                                   const RunOptions& options) {
  const std::size_t n = sequence.frames.size();
  std::vector<std::vector<FrameResult>> results(detectors.size(), std::vector<FrameResult>(n));
  auto detectOne = [&](std::size_t d, const cv::Mat& image, const std::vector<CornerPrior>& priors) {
    const auto t0 = std::chrono::steady_clock::now();
    Detection detection = detectors[d].detect(image, priors);
    FrameResult r;
    r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.corners = std::move(detection.corners);
    r.tracking = detection.tracking;
    r.reason = std::move(detection.reason);
    return r;
  };
  if (options.mode == EvaluationMode::Track) {
    // Sequential: frame k's prior is frame k-1's detection, per detector.
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Mat image = readImage(sequence.frames[i].image_path);
      for (std::size_t d = 0; d < detectors.size(); ++d) {
        std::vector<CornerPrior> priors;
        if (i > 0)
          for (const CornerDetection& c : results[d][i - 1].corners)
            priors.push_back(priorFromDetection(c, options.track_sigma_px));
        results[d][i] = detectOne(d, image, priors);
        // Re-acquisition: when tracking loses a corner it had (or finds
        // nothing), a cold start on the same frame; the result with more
        // corners is kept, the time is the sum.
        if (!priors.empty() && results[d][i].corners.size() < priors.size()) {
          FrameResult cold = detectOne(d, image, {});
          cold.time_ms += results[d][i].time_ms;
          if (cold.corners.size() > results[d][i].corners.size()) {
            cold.tracking = true;
            results[d][i] = std::move(cold);
          } else {
            results[d][i].time_ms = cold.time_ms;
          }
        }
      }
      if (options.progress) options.progress(static_cast<double>(i + 1) / static_cast<double>(n));
    }
    return results;
  }
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, static_cast<int>(std::max<std::size_t>(n, 1)));
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;  // guards error and progress
  std::string error;
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        const cv::Mat image = readImage(sequence.frames[i].image_path);
        for (std::size_t d = 0; d < detectors.size(); ++d) results[d][i] = detectOne(d, image, {});
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (error.empty()) error = e.what();
        next = n;
        return;
      }
      const std::size_t finished = done.fetch_add(1) + 1;
      if (options.progress) {
        const std::lock_guard<std::mutex> lock(mutex);
        options.progress(static_cast<double>(finished) / static_cast<double>(n));
      }
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (!error.empty()) throw std::runtime_error(error);
  return results;
}

std::vector<FrameResult> runDetector(const Sequence& sequence, const RunwayDetector& detector,
                                     const RunOptions& options) {
  return runDetectors(sequence, {detector}, options).front();
}

std::vector<MatchedCorner> matchedCorners(const std::vector<EvaluatedFrame>& frames, const StatsOptions& options) {
  std::vector<MatchedCorner> out;
  for (const EvaluatedFrame& f : frames) {
    const bool wide = runwayWidth_px(f.truth) >= options.min_width_px;
    for (const CornerDetection& d : f.result.corners) {
      MatchedCorner m;
      m.frame = f.frame;
      m.t_s = f.t_s;
      m.detection = d;
      m.truth = f.truth[static_cast<int>(d.corner)];
      if (m.truth.visible) {
        const Eigen::Vector2d e = d.uv - m.truth.uv;
        m.error_px = e.norm();
        m.nees = neesOf(e, d.cov_px2);
        m.eligible = wide;
      }
      out.push_back(m);
    }
  }
  return out;
}

EvaluationSummary summarize(const std::vector<EvaluatedFrame>& frames, const StatsOptions& options) {
  EvaluationSummary s;
  s.options = options;
  s.frames = static_cast<long>(frames.size());
  Accumulator all_visible;
  std::array<Accumulator, kRangeBinCount> bins;
  std::array<Accumulator, kRunwayCornerCount> corners;
  Accumulator approach, past;
  std::vector<double> times;
  for (const EvaluatedFrame& f : frames) {
    times.push_back(f.result.time_ms);
    if (f.result.tracking) ++s.tracking_frames;
    const bool wide = runwayWidth_px(f.truth) >= options.min_width_px;
    std::array<const CornerDetection*, kRunwayCornerCount> reported{};
    for (const CornerDetection& d : f.result.corners) {
      const int c = static_cast<int>(d.corner);
      if (c < 0 || c >= kRunwayCornerCount) continue;
      if (!reported[c]) reported[c] = &d;  // a corner reported twice: the first counts
    }
    bool any_visible = false, any_eligible = false;
    for (int c = 0; c < kRunwayCornerCount; ++c) {
      const TruthCorner& t = f.truth[c];
      const CornerDetection* d = reported[c];
      any_visible = any_visible || t.visible;
      Accumulator one;
      if (t.visible) {
        ++s.corners_visible;
        one.eligible = 1;
        if (d) {
          one.detected = 1;
          const Eigen::Vector2d e = d->uv - t.uv;
          one.errors.push_back(e.norm());
          one.nees.push_back(neesOf(e, d->cov_px2));
        }
        all_visible.add(one);
        if (!wide) continue;
        ++s.corners_eligible;
        any_eligible = true;
      } else {
        if (!d) continue;
        one.false_positives = 1;  // counted in every set it would belong to
        all_visible.add(one);
      }
      bins[rangeBin(t.range_m)].add(one);
      corners[c].add(one);
      (pastThreshold(f.truth) ? past : approach).add(one);
    }
    if (any_eligible && f.result.corners.empty())
      ++s.missed_by_reason[f.result.reason.empty() ? std::string("no reason given") : f.result.reason];
    if (!any_visible) {
      ++s.frames_without_runway;
      if (!f.result.corners.empty()) ++s.false_detection_frames;
    }
    // All four visible (the far end in view, the near one not yet under the nose).
    const bool far_visible =
        std::all_of(f.truth.begin(), f.truth.end(), [](const TruthCorner& t) { return t.visible; });
    if (far_visible && wide) {
      ++s.four_corner_frames;
      if (std::all_of(reported.begin(), reported.end(), [](const CornerDetection* d) { return d != nullptr; }))
        ++s.four_corner_detected;
    }
  }
  Accumulator overall, below;
  for (int b = 0; b < kRangeBinCount; ++b) {
    s.by_range[b] = bins[b].stats(options.gross_px);
    overall.add(bins[b]);
    if (b < 3) below.add(bins[b]);
  }
  for (int c = 0; c < kRunwayCornerCount; ++c) s.by_corner[c] = corners[c].stats(options.gross_px);
  s.overall = overall.stats(options.gross_px);
  s.below_4km = below.stats(options.gross_px);
  s.all_visible = all_visible.stats(options.gross_px);
  s.approach = approach.stats(options.gross_px);
  s.past_threshold = past.stats(options.gross_px);
  if (s.four_corner_frames > 0)
    s.four_corner_rate = static_cast<double>(s.four_corner_detected) / static_cast<double>(s.four_corner_frames);
  if (!times.empty()) {
    double sum = 0.0;
    for (double t : times) sum += t;
    s.time_ms_mean = sum / static_cast<double>(times.size());
    s.time_ms_p95 = quantile(times, 0.95);
    s.time_ms_max = *std::max_element(times.begin(), times.end());
  }
  return s;
}

}  // namespace hybridnav::vision

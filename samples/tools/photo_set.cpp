// hybridnav_photo_set: a labelled photograph set from a rendered sequence,
// for `hybridnav eval-detector --images`: every Nth frame as a JPEG, with its
// ground-truth corners as LabelMe JSON (one file per image) and as a LARD CSV,
// both from the top-left pixel's corner (x = u + 0.5).
// Frames with all four corners visible get the runway polygon; frames with
// none visible a LabelMe file without one (an image without a runway);
// frames with some visible are left out (a labelled polygon is whole).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "hybridnav/vision/evaluation.hpp"

namespace fs = std::filesystem;
using namespace hybridnav;

namespace {

const char* kUsage =
    "usage: hybridnav_photo_set --frames DIR --out DIR2 [--every N] [--quality Q]\n"
    "  (--quality 0: PNG, lossless, the rendered pixels themselves)\n"
    "  --frames DIR   a `hybridnav render` folder\n"
    "  --out DIR2     writes DIR2/images/NNNNNN.jpg, DIR2/labelme/NNNNNN.json, DIR2/lard.csv (must not exist)\n"
    "  --every N      one frame in N (default 10)\n"
    "  --quality Q    JPEG quality 1-100, or 0: PNG (default 85)\n";

int fail(const std::string& message) {
  std::cerr << "hybridnav_photo_set: " << message << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string frames, out;
  long every = 10, quality = 85;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (i + 1 >= argc) return fail(a + ": expected a value (see --help)");
    const std::string v = argv[++i];
    char* end = nullptr;
    if (a == "--frames") frames = v;
    else if (a == "--out") out = v;
    else if (a == "--every" || a == "--quality") {
      const long n = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end || (a == "--every" && n < 1) || (a == "--quality" && (n < 0 || n > 100)))
        return fail(a + " '" + v + "': accepted an integer " + (a == "--every" ? ">= 1" : "0 to 100"));
      (a == "--every" ? every : quality) = n;
    } else {
      return fail(a + ": unknown option (see --help)");
    }
  }
  if (frames.empty() || out.empty()) return fail("--frames DIR and --out DIR2 are required (see --help)");
  if (fs::exists(out)) return fail(out + ": exists; accepted a new folder");
  vision::Sequence seq;
  try {
    seq = vision::loadSequence(frames);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  fs::create_directories(fs::path(out) / "images");
  fs::create_directories(fs::path(out) / "labelme");
  std::ofstream lard(fs::path(out) / "lard.csv");
  lard << "image;height;width;type;x_A;y_A;x_B;y_B;x_C;y_C;x_D;y_D\n";
  lard.precision(10);
  long written = 0, runway = 0;
  for (std::size_t k = 0; k < seq.frames.size(); k += static_cast<std::size_t>(every)) {
    const auto& f = seq.frames[k];
    int visible = 0;
    for (const auto& t : f.truth) visible += t.visible ? 1 : 0;
    if (visible != 0 && visible != 4) continue;
    char name[32];
    std::snprintf(name, sizeof name, "%06ld", f.frame);
    const cv::Mat image = vision::readImage(f.image_path);
    const std::string jpeg = std::string(name) + (quality > 0 ? ".jpg" : ".png");
    const std::vector<int> options = {cv::IMWRITE_JPEG_QUALITY, static_cast<int>(quality)};
    if (!cv::imwrite((fs::path(out) / "images" / jpeg).string(), image, quality > 0 ? options : std::vector<int>{}))
      return fail(jpeg + ": cannot write");
    std::ofstream json(fs::path(out) / "labelme" / (std::string(name) + ".json"));
    json.precision(10);
    json << "{\"version\": \"5.2.1\", \"flags\": {}, \"shapes\": [";
    if (visible == 4) {
      ++runway;
      // Round the outline: near left, near right, far right, far left.
      json << "{\"label\": \"runway\", \"points\": [";
      const int order[4] = {0, 1, 3, 2};
      for (int i = 0; i < 4; ++i)
        json << (i ? ", " : "") << "[" << f.truth[order[i]].uv.x() + 0.5 << ", " << f.truth[order[i]].uv.y() + 0.5 << "]";
      json << "], \"group_id\": null, \"shape_type\": \"polygon\", \"flags\": {}}";
      // LARD: the corners in reading order (by rows, then columns).
      std::vector<Eigen::Vector2d> p;
      for (const auto& t : f.truth) p.push_back(t.uv);
      std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
        return a.y() < b.y() || (a.y() == b.y() && a.x() < b.x());
      });
      lard << jpeg << ";" << image.rows << ";" << image.cols << ";hybridnav";
      for (const auto& q : p) lard << ";" << q.x() + 0.5 << ";" << q.y() + 0.5;
      lard << "\n";
    }
    json << "], \"imagePath\": \"../images/" << jpeg << "\", \"imageData\": null, \"imageHeight\": " << image.rows
         << ", \"imageWidth\": " << image.cols << "}\n";
    ++written;
  }
  std::cerr << "hybridnav_photo_set: " << written << " images (" << runway << " with the runway) in " << out << "\n";
  return 0;
}

// Writes small PNG and JPEG seeds for fuzz_image: each input frame scaled to
// 160 x 128 px and its lower-middle quarter, as PNG and JPEG (quality 60).
//   fuzz_image_seeds OUT_DIR FRAME.png...
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_image_seeds OUT_DIR FRAME.png...\n");
    return 2;
  }
  const std::string out = argv[1];
  for (int i = 2; i < argc; ++i) {
    const cv::Mat frame = cv::imread(argv[i], cv::IMREAD_COLOR);
    if (frame.empty()) {
      std::fprintf(stderr, "fuzz_image_seeds: cannot read %s\n", argv[i]);
      return 1;
    }
    cv::Mat small, crop;
    cv::resize(frame, small, {160, 128}, 0.0, 0.0, cv::INTER_AREA);
    cv::resize(frame(cv::Rect(frame.cols / 4, frame.rows / 2, frame.cols / 2, frame.rows / 2)), crop, {128, 96}, 0.0,
               0.0, cv::INTER_AREA);
    const std::string stem = out + "/seed" + std::to_string(i - 1);
    const bool ok = cv::imwrite(stem + "_small.png", small) && cv::imwrite(stem + "_crop.png", crop) &&
                    cv::imwrite(stem + "_small.jpg", small, {cv::IMWRITE_JPEG_QUALITY, 60}) &&
                    cv::imwrite(stem + "_crop.jpg", crop, {cv::IMWRITE_JPEG_QUALITY, 60});
    if (!ok) {
      std::fprintf(stderr, "fuzz_image_seeds: cannot write %s_*\n", stem.c_str());
      return 1;
    }
  }
  return 0;
}

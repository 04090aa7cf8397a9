// Writes the seed corpus of fuzz_image (corpus/image/): small images of a few disks in the
// formats lbdem reads, each preceded by the two option bytes of fuzz_image.cpp. Not built by
// CMake; to remake the seeds:
//   g++ -std=c++17 -I/usr/include/opencv4 make_image_seeds.cpp -lopencv_imgcodecs -lopencv_imgproc
//   \
//       -lopencv_core -o /tmp/make_image_seeds && /tmp/make_image_seeds corpus/image

#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace {

void write(const std::string& dir, const std::string& name, unsigned char flags,
           unsigned char threshold, const cv::Mat& img, const std::string& ext) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(ext, img, bytes)) {
    std::fprintf(stderr, "cannot encode %s\n", name.c_str());
    return;
  }
  std::ofstream out(dir + "/" + name, std::ios::binary);
  out.put(static_cast<char>(flags));
  out.put(static_cast<char>(threshold));
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  std::printf("%s: %zu bytes\n", name.c_str(), bytes.size() + 2);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  cv::Mat u8(40, 48, CV_8U, cv::Scalar(0));
  cv::circle(u8, cv::Point(12, 12), 8, cv::Scalar(255), cv::FILLED, cv::LINE_AA);
  cv::circle(u8, cv::Point(32, 14), 9, cv::Scalar(255), cv::FILLED, cv::LINE_AA);
  cv::circle(u8, cv::Point(22, 30), 7, cv::Scalar(200), cv::FILLED, cv::LINE_AA);
  write(dir, "disks_distance.png", 0, 0, u8, ".png");
  write(dir, "disks_hough.png", 2, 0, u8, ".png");
  write(dir, "disks_threshold.png", 4, 128, u8, ".png");
  cv::Mat dark = 255 - u8;
  write(dir, "dark_disks.png", 1, 0, dark, ".png");
  write(dir, "dark_disks_hough_threshold.pgm", 7, 100, dark, ".pgm");
  cv::Mat u16;
  u8.convertTo(u16, CV_16U, 257.0);
  write(dir, "disks16.png", 0, 0, u16, ".png");
  write(dir, "disks16.tif", 2, 0, u16, ".tif");
  cv::Mat f32;
  u8.convertTo(f32, CV_32F, 1.0 / 255);
  write(dir, "disks_float.tif", 0, 0, f32, ".tif");
  cv::Mat bgr;
  cv::cvtColor(u8, bgr, cv::COLOR_GRAY2BGR);
  write(dir, "disks_colour.png", 0, 0, bgr, ".png");
  cv::Mat binary = u8 > 127;
  write(dir, "binary.pgm", 0, 0, binary, ".pgm");
  return 0;
}

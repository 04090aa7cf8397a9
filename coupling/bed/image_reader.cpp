// Reading an image of a section (image_packing.cpp, steps 1-2): the file's bytes, the grey image
// decoded from them and Otsu's level.

#include "image_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "case_config.h"

namespace lbdem::coupling::detail {

namespace {

[[noreturn]] void refuse(const std::string& file, const std::string& key,
                         const std::string& message) {
  throw InputError(file, key, message);
}

}  // namespace

// The bytes of an image file.
std::string readImageFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) refuse(path, "image", "cannot be read: no such file");
  if (std::filesystem::is_directory(path, ec))
    refuse(path, "image", "cannot be read: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(path, "image", "cannot be read: the file cannot be opened (is it readable?)");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// Grey image in [0, 1] of the full scale (CV_32F), decoded from the bytes of the file `path`.
cv::Mat decodeGrey(const std::string& bytes, const std::string& path) {
  if (bytes.empty()) refuse(path, "image", "cannot be read: the file is empty");
  cv::Mat img;
  try {
    const cv::Mat buffer(1, static_cast<int>(std::min<std::size_t>(bytes.size(), INT_MAX)), CV_8U,
                         const_cast<char*>(bytes.data()));
    img = cv::imdecode(buffer, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    refuse(path, "image", fmt::format("cannot be read as an image: {}", e.what()));
  }
  if (img.data == nullptr) {
    refuse(path, "image",
           "cannot be read as an image (PNG, TIFF or PGM expected; is the file complete?)");
  }
  if (img.rows == 0 || img.cols == 0) refuse(path, "image", "empty image (no pixels)");
  if (img.channels() == 3) {
    cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
  } else if (img.channels() == 4) {
    cv::cvtColor(img, img, cv::COLOR_BGRA2GRAY);
  } else if (img.channels() != 1) {
    cv::extractChannel(img, img, 0);
  }
  double scale = 1;
  switch (img.depth()) {
    case CV_8U:
      scale = 1.0 / 255;
      break;
    case CV_16U:
      scale = 1.0 / 65535;
      break;
    case CV_32F:
    case CV_64F: {
      if (!cv::checkRange(img))
        refuse(path, "image", "a floating-point image with NaN or infinite grey levels");
      double lo = 0, hi = 0;
      cv::minMaxLoc(img, &lo, &hi);
      if (!(lo >= 0 && hi <= 1)) {
        refuse(path, "image",
               fmt::format("a floating-point image must have its grey levels in [0, 1]; "
                           "this one spans [{}, {}]",
                           lo, hi));
      }
      break;
    }
    default:
      refuse(path, "image",
             "unsupported pixel type: 8 or 16 bit unsigned (or float in [0, 1]) expected");
  }
  cv::Mat grey;
  img.convertTo(grey, CV_32F, scale);
  return grey;
}

// Otsu's level for the solid-bright image s (CV_32F): the middle of the stretch of grey levels
// between Otsu's two classes (on the image stretched to 8 bits).
double otsuLevel(const cv::Mat& s, double lo, double hi) {
  cv::Mat u8, tmp;
  s.convertTo(u8, CV_8U, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  const double t = cv::threshold(u8, tmp, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  int below = -1, above = 256;  // the largest level of the lower class, the smallest of the upper
  for (int j = 0; j < u8.rows; ++j) {
    const uchar* row = u8.ptr<uchar>(j);
    for (int i = 0; i < u8.cols; ++i) {
      const int g = row[i];
      if (g <= t)
        below = std::max(below, g);
      else
        above = std::min(above, g);
    }
  }
  if (below < 0) below = static_cast<int>(t);
  if (above > 255) above = static_cast<int>(t) + 1;
  return lo + 0.5 * (below + above) / 255.0 * (hi - lo);
}

}  // namespace lbdem::coupling::detail

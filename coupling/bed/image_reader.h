#pragma once
// Reading an image of a section for the image packing (image_packing.cpp, steps 1-2). Internal
// to lbdem_bed: OpenCV stays out of image_packing.h. Errors are InputError (case_config.h)
// naming the image and the key "image".

#include <opencv2/core.hpp>
#include <string>

namespace lbdem::coupling::detail {

// The bytes of the image file path; refuses a missing file, a directory, an unreadable file.
std::string readImageFile(const std::string& path);

// Grey image in [0, 1] of the full scale (CV_32F), decoded from the bytes of the file path
// (which only names it in messages): 8 or 16 bit unsigned, or floating point in [0, 1]; colour
// is converted to grey. Refuses empty bytes, what OpenCV cannot decode, an image without
// pixels, an unsupported pixel type, a floating-point image with levels outside [0, 1] (or NaN
// or infinite ones).
cv::Mat decodeGrey(const std::string& bytes, const std::string& path);

// Otsu's level for the solid-bright image s (CV_32F) with levels in [lo, hi], lo < hi: the
// middle of the stretch of grey levels between Otsu's two classes (on the image stretched to
// 8 bits), so that a two-level image splits half-way.
double otsuLevel(const cv::Mat& s, double lo, double hi);

}  // namespace lbdem::coupling::detail

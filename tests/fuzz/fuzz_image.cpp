// Fuzz target: the image reader and disk finder (coupling/image_packing.h, packingFromImageData:
// cv::imdecode, binarisation, distance transform or Hough circles, sub-pixel fit).
// Input: two option bytes, then the bytes of an image file (PNG, TIFF, PGM, ...):
//   byte 0: bit 0 solid_is_dark, bit 1 method "hough" (else "distance"), bit 2 a threshold given;
//   byte 1: the threshold, byte / 255.
// Seeds: small PNG/PGM/TIFF files made by make_image_seeds.cpp, with these two bytes in front.
// The decoder is limited to 2^18 pixels (OPENCV_IO_MAX_IMAGE_PIXELS, set by re-executing the
// target once), so that a header claiming a huge image is refused instead of filling memory.
// Every disk of an accepted image lies inside the image, with a positive radius.

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <string>

#include "fuzz_common.h"
#include "image_packing.h"

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  (void)argc;
  // OpenCV reads its decoder limits once, when it is loaded: set them and start again.
  if (std::getenv("OPENCV_IO_MAX_IMAGE_PIXELS") == nullptr) {
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "262144", 1);
    setenv("OPENCV_LOG_LEVEL", "ERROR", 0);
    execv("/proc/self/exe", *argv);
    std::perror("fuzz_image: execv /proc/self/exe");  // runs on without the limit
  }
  cv::setNumThreads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lbdem::coupling;
  if (size < 2) return 0;
  ImagePackingOptions o;
  o.image = "/fuzz/image.png";
  o.pixelSize = 1e-4;
  o.solidIsDark = data[0] & 1;
  o.method = (data[0] & 2) ? ImageMethod::Hough : ImageMethod::Distance;
  if (data[0] & 4) o.threshold = data[1] / 255.0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 2, size - 2);
  lbdem::fuzz::expectRefusalOnly("fuzz_image", [&] {
    const ImagePacking p = packingFromImageData(bytes, o);
    lbdem::fuzz::require(!p.particles.empty(), "fuzz_image", "accepted an image with no disks");
    const double w = p.width * o.pixelSize, h = p.height * o.pixelSize;
    for (const Particle& q : p.particles) {
      lbdem::fuzz::require(
          std::isfinite(q.x) && std::isfinite(q.y) && q.radius > 0 && std::isfinite(q.radius),
          "fuzz_image", "a disk with a non-finite centre or a bad radius");
      lbdem::fuzz::require(q.x >= 0 && q.x <= w && q.y >= 0 && q.y <= h, "fuzz_image",
                           "a disk centred outside the image: disk " + std::to_string(q.id) +
                               " at (" + std::to_string(q.x / o.pixelSize) + ", " +
                               std::to_string(q.y / o.pixelSize) + ") px, radius " +
                               std::to_string(q.radius / o.pixelSize) + " px, image " +
                               std::to_string(p.width) + " x " + std::to_string(p.height));
    }
    lbdem::fuzz::require(p.solidFraction > 0 && p.solidFraction < 1, "fuzz_image",
                         "solid fraction not in (0, 1)");
  });
  return 0;
}

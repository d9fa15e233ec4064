// Synthetic camera photos of a drawing sheet, made by code with known ground truth.
//
// A sheet image (150 dpi, BGR sRGB) is placed in 3D, seen by a pinhole camera (tilt, in-plane
// rotation, distance), rendered 2x supersampled onto a textured darker background, lit by a
// coloured light with a shadow ramp and vignetting, with flare, lens blur and sensor noise.
// All light arithmetic is in linear light. The exact sheet -> photo homography is returned.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <optional>

#include "pipeline/capture/template_sheet.h"

namespace cs::capture::testing {

struct PhotoSpec {
  cv::Size photo_size{1600, 1200};
  double sheet_fraction = 0.78;  // projected sheet width / photo width, frontal
  double rotation_deg = 0;       // in-plane rotation of the sheet
  double tilt_x_deg = 0;         // sheet tilted about its horizontal axis
  double tilt_y_deg = 0;         // and about its vertical axis
  cv::Point2d offset{0, 0};      // of the sheet centre from the photo centre, photo pixels
  double exposure = 0.9;         // linear gain
  cv::Vec3d light_bgr{1, 1, 1};  // colour of the light
  double shadow = 0;             // strength of a linear shadow ramp, 0..1
  double shadow_angle_deg = 30;
  double vignetting = 0.1;
  double flare = 0;                   // linear light added everywhere
  double blur_sigma = 0.5;            // photo pixels
  double noise_sigma = 1.0;           // 8-bit levels, after encoding
  std::optional<int> covered_corner;  // a finger over this sheet corner (0 TL .. 3 BR..)
  std::optional<int> second_covered_corner;
  double finger_scale = 1.0;  // 2: a whole hand
  int jpeg_quality = 0;       // > 0: the photo goes through JPEG at this quality
  bool light_table = false;   // a light grey table instead of dark wood: no paper edge
  unsigned seed = 1;
};

struct SyntheticPhoto {
  cv::Mat photo;                         // CV_8UC3
  cv::Matx33d sheet_to_photo;            // sheet pixels -> photo pixels
  std::array<cv::Point2f, 4> corners{};  // sheet corners in the photo, TL TR BR BL
};

SyntheticPhoto make_photo(const cv::Mat& sheet_bgr8, const PhotoSpec& spec);

// A textured dark background only (a table with nothing on it).
cv::Mat make_background(cv::Size size, unsigned seed);

// Colour patches drawn on the test sheet, with their original sRGB colours.
struct Patch {
  cv::Rect rect;
  cv::Vec3b bgr;
};

// A test drawing: a creature (coloured body with black outline, a face with two eyes) and a row
// of colour patches. `markers`: on the template (with corner markers) or on plain paper.
struct TestDrawing {
  cv::Mat sheet;                      // CV_8UC3, sheet_pixels(paper)
  cv::Mat character_mask;             // CV_8U, the creature including its outline
  std::array<cv::Point2d, 2> eyes{};  // eye centres, annotation coordinates
  std::vector<Patch> patches;
};
TestDrawing make_test_drawing(PaperSize paper, bool markers, bool with_creature = true);

// Maps p by a homography.
cv::Point2d apply(const cv::Matx33d& h, const cv::Point2d& p);

}  // namespace cs::capture::testing

// Colour conversions and colour difference used by capture and its tests.
//
// In: 8-bit sRGB (OpenCV BGR channel order) or linear-light float images, values in [0, 1].
// Out: the same pixels in the other encoding; CIELAB (D65 white) values; colour differences in
// CIEDE2000 units (Sharma, Wu and Dalal 2005) and CIE76 units.
#pragma once

#include <opencv2/core.hpp>

namespace cs::capture {

// sRGB transfer function on one value in [0, 1] and its inverse.
double srgb_to_linear(double encoded);
double linear_to_srgb(double linear);

// 8-bit BGR sRGB -> CV_32FC3 linear BGR in [0, 1], and back (clamped, rounded).
cv::Mat srgb8_to_linear(const cv::Mat& bgr8);
cv::Mat linear_to_srgb8(const cv::Mat& linear_bgr);

// CIELAB of an 8-bit sRGB colour (D65), L in [0, 100].
cv::Vec3d lab_from_srgb8(const cv::Vec3b& bgr);
// CV_32FC3 Lab image (L in [0, 100]) of an 8-bit BGR sRGB image.
cv::Mat lab_image(const cv::Mat& bgr8);

// CIEDE2000 colour difference between two CIELAB colours (kL = kC = kH = 1).
double delta_e_2000(const cv::Vec3d& lab1, const cv::Vec3d& lab2);
// CIE76: Euclidean distance in CIELAB.
double delta_e_76(const cv::Vec3d& lab1, const cv::Vec3d& lab2);

}  // namespace cs::capture

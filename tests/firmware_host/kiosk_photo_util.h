// Fixtures for the kiosk's capture and build-volume tests. Camera photos, made by code: a drawing
// pasted onto the A4 template sheet (pixel for pixel, at a known offset), seen by the synthetic
// camera of tests/pipeline/capture (homography, light, blur, noise, a background around the sheet).
// The capture stage rectifies the sheet back to 1754 x 1240, so a drawing's annotations
// move by the same offset.
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace cs::testing {

// The offset that centres a drawing of `size` on the A4 sheet.
cv::Point centred_on_sheet(cv::Size size);

// drawing_png -> the sheet -> photo_png. `tilt_deg`, `rotation_deg`: how the sheet is held.
bool write_template_photo(const std::string& drawing_png, const std::string& photo_png,
                          cv::Point offset, double rotation_deg, double tilt_deg,
                          std::string* error);

// A photo of a table with no sheet on it.
bool write_empty_table_photo(const std::string& photo_png);

// The annotations of a drawing, moved by `offset` onto the rectified sheet (image size set
// to the sheet's), checked with parse_annotations and written.
bool write_annotations_on_sheet(const std::string& in, const std::string& out, cv::Point offset,
                                std::string* error);

// An axis-aligned box of x * y * z mm (12 outward triangles, millimetres) as a 3MF, the
// stand-in build's model for the build-volume tests.
bool write_box_3mf(const std::string& path, double x_mm, double y_mm, double z_mm);

}  // namespace cs::testing

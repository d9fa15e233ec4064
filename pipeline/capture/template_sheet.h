// The printable template sheet: paper sizes, the four corner ArUco markers and their layout.
//
// Everything is in pixels of the rectified sheet at 150 dpi, landscape, OpenCV convention
// (pixel centres at integer coordinates, so the sheet spans [-0.5, W - 0.5] x [-0.5, H - 0.5]).
// A4 sheets carry markers 0..3 and US Letter sheets 4..7 (DICT_4X4_50), clockwise from the
// top-left corner, so the marker ids alone tell the paper size and which way is up.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string_view>

namespace cs::capture {

enum class PaperSize { kA4, kLetter };

inline constexpr double kSheetDpi = 150.0;

// Output size of the rectified sheet: A4 1754 x 1240, Letter 1650 x 1275 (landscape).
cv::Size sheet_pixels(PaperSize paper);
// Width / height of the physical sheet (A4 297/210, Letter 11/8.5).
double sheet_aspect(PaperSize paper);
std::string_view paper_name(PaperSize paper);
// Paper whose 150 dpi size is exactly `size`, if any.
std::optional<PaperSize> paper_of_size(cv::Size size);

struct TemplateLayout {
  int marker_pixels = 144;  // 6 x 6 cells of 24 px (24.4 mm)
  int margin_pixels = 48;   // paper edge to the marker's outer edge (8.1 mm)
};

enum class SheetCorner { kTopLeft = 0, kTopRight = 1, kBottomRight = 2, kBottomLeft = 3 };

// ArUco id of the marker at a corner of a sheet of this paper size.
int marker_id(PaperSize paper, SheetCorner corner);
// Paper size and corner of a marker id; nullopt for ids not on any template.
std::optional<std::pair<PaperSize, SheetCorner>> marker_role(int id);

// The four corners of a marker in rectified-sheet pixels, in ArUco order (clockwise from the
// marker's own top-left), as the marker is printed upright.
std::array<cv::Point2f, 4> marker_corners(PaperSize paper, SheetCorner corner,
                                          const TemplateLayout& layout = {});
// Axis-aligned rectangle covering the marker, grown by `pad` pixels on every side.
cv::Rect marker_rect(PaperSize paper, SheetCorner corner, int pad = 0,
                     const TemplateLayout& layout = {});

// Sheet corners TL, TR, BR, BL in rectified-sheet pixels (the outer edges of the border pixels).
std::array<cv::Point2f, 4> sheet_corners(PaperSize paper);

// The template as printed: white paper, four black markers. CV_8UC3 BGR at 150 dpi.
cv::Mat render_template_sheet(PaperSize paper, const TemplateLayout& layout = {});

}  // namespace cs::capture

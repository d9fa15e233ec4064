#include "pipeline/capture/capture.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "pipeline/capture/colour.h"
#include "pipeline/capture/sheet_rectification.h"

namespace cs::capture {

std::string_view refusal_message(Refusal r) {
  switch (r) {
    case Refusal::kNone:
      return "";
    case Refusal::kUnreadable:
      return "Let's take the picture again";
    case Refusal::kTooDark:
      return "Move your drawing into the light";
    case Refusal::kNoSheet:
      return "Hold your drawing under the camera";
    case Refusal::kSheetCutOff:
      return "Hold the whole page inside the frame";
    case Refusal::kCornerCovered:
      return "Keep your fingers off the corners of the page";
    case Refusal::kTooFar:
      return "Bring your drawing closer to the camera";
    case Refusal::kTooBlurred:
      return "Hold the page still";
    case Refusal::kBlank:
      return "No drawing found: draw your creature on the page";
    case Refusal::kHandOnDrawing:
      return "Keep your hands off the drawing";
  }
  return "Let's take the picture again";
}

std::string_view refusal_name(Refusal r) {
  switch (r) {
    case Refusal::kNone:
      return "none";
    case Refusal::kUnreadable:
      return "unreadable";
    case Refusal::kTooDark:
      return "too_dark";
    case Refusal::kNoSheet:
      return "no_sheet";
    case Refusal::kSheetCutOff:
      return "sheet_cut_off";
    case Refusal::kCornerCovered:
      return "corner_covered";
    case Refusal::kTooFar:
      return "too_far";
    case Refusal::kTooBlurred:
      return "too_blurred";
    case Refusal::kBlank:
      return "blank";
    case Refusal::kHandOnDrawing:
      return "hand_on_drawing";
  }
  return "unknown";
}

std::optional<double> estimate_edge_blur(const cv::Mat& bgr8, const cv::Mat& ignore) {
  cv::Mat gray;
  cv::cvtColor(bgr8, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(gray, CV_32F, 1.0 / 255.0);
  // A light pre-blur keeps noise from looking like sharp edges; it is taken out below.
  constexpr double kPre = 1.0;
  cv::GaussianBlur(gray, gray, cv::Size(0, 0), kPre);
  cv::Mat gx, gy, mag;
  cv::Sobel(gray, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(gray, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  cv::magnitude(gx, gy, mag);
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(25, 25));
  cv::Mat hi, lo;
  cv::dilate(gray, hi, k);
  cv::erode(gray, lo, k);
  const cv::Mat contrast = hi - lo;
  std::vector<float> ratio;
  for (int y = 1; y < gray.rows - 1; ++y) {
    const float* m = mag.ptr<float>(y);
    const float* c = contrast.ptr<float>(y);
    const uchar* ig = ignore.empty() ? nullptr : ignore.ptr<uchar>(y);
    for (int x = 1; x < gray.cols - 1; ++x) {
      if (ig && ig[x]) continue;
      if (c[x] > 0.25f) ratio.push_back(m[x] / c[x]);
    }
  }
  if (ratio.size() < 200) return std::nullopt;
  const auto at = ratio.begin() + static_cast<long>(0.99 * static_cast<double>(ratio.size()));
  std::nth_element(ratio.begin(), at, ratio.end());
  const double r = *at;
  if (!(r > 0)) return std::nullopt;
  // A step of contrast C blurred by sigma peaks at C / (sqrt(2 pi) sigma).
  const double sigma = 1.0 / (std::sqrt(2 * std::numbers::pi) * r);
  return std::sqrt(std::max(0.0, sigma * sigma - kPre * kPre));
}

double occluder_reach(const cv::Mat& photo, const cv::Matx33d& photo_to_sheet, const cv::Mat& ink) {
  const int W = ink.cols, H = ink.rows;
  const cv::Matx33d to_photo = photo_to_sheet.inv();
  auto photo_lab = [&](cv::Point2d sheet_pt) -> std::optional<cv::Vec3d> {
    const cv::Vec3d q = to_photo * cv::Vec3d(sheet_pt.x, sheet_pt.y, 1);
    const int x = cvRound(q[0] / q[2]), y = cvRound(q[1] / q[2]);
    if (x < 0 || y < 0 || x >= photo.cols || y >= photo.rows) return std::nullopt;
    return lab_from_srgb8(photo.at<cv::Vec3b>(y, x));
  };
  // Samples along the four sides: 18 px inside the sheet and 12 px outside it.
  struct Sample {
    cv::Point inside;
    std::optional<cv::Vec3d> in_lab, out_lab;
  };
  std::vector<Sample> samples;
  const int step = 6, in_d = 18, out_d = 12;
  for (int x = in_d; x < W - in_d; x += step) {
    samples.push_back(
        {{x, in_d}, photo_lab({double(x), double(in_d)}), photo_lab({double(x), -out_d - 0.5})});
    samples.push_back({{x, H - 1 - in_d},
                       photo_lab({double(x), double(H - 1 - in_d)}),
                       photo_lab({double(x), H - 0.5 + out_d})});
  }
  for (int y = in_d; y < H - in_d; y += step) {
    samples.push_back(
        {{in_d, y}, photo_lab({double(in_d), double(y)}), photo_lab({-out_d - 0.5, double(y)})});
    samples.push_back({{W - 1 - in_d, y},
                       photo_lab({double(W - 1 - in_d), double(y)}),
                       photo_lab({W - 0.5 + out_d, double(y)})});
  }
  // What the table around the sheet looks like: the median outside colour.
  std::vector<double> ch[3];
  for (const auto& sm : samples)
    if (sm.out_lab)
      for (int c = 0; c < 3; ++c) ch[c].push_back((*sm.out_lab)[c]);
  if (ch[0].size() < 20) return 0;
  cv::Vec3d table;
  for (int c = 0; c < 3; ++c) {
    auto mid = ch[c].begin() + static_cast<long>(ch[c].size() / 2);
    std::nth_element(ch[c].begin(), mid, ch[c].end());
    table[c] = *mid;
  }
  // Crossing: ink inside, the same colour just outside, and that is not the table.
  cv::Mat seeds = cv::Mat::zeros(ink.size(), CV_8U);
  int crossings = 0;
  for (const auto& sm : samples) {
    if (!sm.in_lab || !sm.out_lab || !ink.at<uchar>(sm.inside)) continue;
    if (delta_e_76(*sm.in_lab, *sm.out_lab) > 22 || delta_e_76(*sm.out_lab, table) < 25) continue;
    seeds.at<uchar>(sm.inside) = 255;
    ++crossings;
  }
  if (crossings < 3) return 0;  // a stray pixel is not a hand
  // The ink connected to the crossings, and how deep it reaches.
  cv::Mat labels;
  cv::connectedComponents(ink, labels, 8, CV_32S);
  std::vector<int> hit;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (seeds.at<uchar>(y, x)) hit.push_back(labels.at<int>(y, x));
  std::sort(hit.begin(), hit.end());
  hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
  double reach = 0;
  for (int y = 0; y < H; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < W; ++x)
      if (l[x] > 0 && std::binary_search(hit.begin(), hit.end(), l[x]))
        reach = std::max(reach, static_cast<double>(std::min({x, y, W - 1 - x, H - 1 - y})));
  }
  return reach;
}

namespace {

Refusal refusal_of(SheetStatus s) {
  switch (s) {
    case SheetStatus::kFound:
      return Refusal::kNone;
    case SheetStatus::kNoSheet:
      return Refusal::kNoSheet;
    case SheetStatus::kCutOff:
      return Refusal::kSheetCutOff;
    case SheetStatus::kCornerCovered:
      return Refusal::kCornerCovered;
  }
  return Refusal::kNoSheet;
}

double bright_level(const cv::Mat& bgr8) {
  cv::Mat gray;
  cv::cvtColor(bgr8, gray, cv::COLOR_BGR2GRAY);
  int hist[256] = {0};
  for (int y = 0; y < gray.rows; y += 2) {
    const uchar* p = gray.ptr<uchar>(y);
    for (int x = 0; x < gray.cols; x += 2) ++hist[p[x]];
  }
  long total = 0;
  for (int v : hist) total += v;
  long acc = 0;
  for (int v = 255; v >= 0; --v) {
    acc += hist[v];
    if (acc >= total / 100) return srgb_to_linear(v / 255.0);
  }
  return 0;
}

CaptureResult capture_impl(const cv::Mat& photo_in, const CaptureOptions& o) {
  CaptureResult r;
  if (photo_in.empty() || photo_in.type() != CV_8UC3) {
    r.refusal = Refusal::kUnreadable;
    r.detail = "not an 8-bit colour image";
    return r;
  }
  const cv::Mat photo = o.calibration ? undistort_photo(photo_in, *o.calibration) : photo_in;

  const double brightest = bright_level(photo);
  const SheetDetection det = detect_sheet(photo, o.detection);
  r.markers_found = det.markers_found;
  if (det.status != SheetStatus::kFound) {
    // In the dark nothing is found; say what would help.
    r.refusal = brightest < o.min_photo_brightness ? Refusal::kTooDark : refusal_of(det.status);
    r.detail = det.detail;
    return r;
  }
  r.paper = det.paper;
  r.method = det.method;
  r.photo_corners = det.corners;
  r.photo_to_sheet = det.photo_to_sheet;

  const double scale = sheet_scale(det.photo_to_sheet, det.paper);
  if (scale > 1.0 / o.min_sheet_scale) {
    r.refusal = Refusal::kTooFar;
    r.detail = "the sheet is " + std::to_string(1.0 / scale) + " photo pixels per output pixel";
    return r;
  }
  const cv::Mat rectified = rectify_sheet(photo, det.photo_to_sheet, det.paper);
  const std::optional<PaperSize> markers =
      det.method == SheetMethod::kMarkers ? std::optional(det.paper) : std::nullopt;
  const PaperNormalisation norm = normalise_against_paper(rectified, markers, o.normalisation);
  const cv::Vec3d& p = norm.paper_linear;
  const cv::Vec3d& b = norm.black_linear;
  r.paper_level = 0.2126 * (p[2] - b[2]) + 0.7152 * (p[1] - b[1]) + 0.0722 * (p[0] - b[0]);
  if (r.paper_level < o.min_paper_level) {
    r.refusal = Refusal::kTooDark;
    r.detail = "paper level " + std::to_string(r.paper_level);
    return r;
  }
  if (norm.paper_fraction < 0.05) {
    r.refusal = Refusal::kNoSheet;  // what was found has no paper on it
    r.detail = "only " + std::to_string(100 * norm.paper_fraction) + " % of the sheet is paper";
    return r;
  }

  const auto sigma = estimate_edge_blur(norm.image);
  r.blur_sigma_px = sigma.value_or(0.0);
  if (sigma && *sigma > o.max_blur_sigma_px) {
    r.refusal = Refusal::kTooBlurred;
    r.detail = "edge blur sigma " + std::to_string(*sigma) + " px";
    return r;
  }

  InkMaskOptions ink_options = o.ink;
  ink_options.normalise = false;  // already done
  const cv::Mat ink = ink_mask(norm.image, ink_options);
  r.ink_fraction = static_cast<double>(cv::countNonZero(ink)) / static_cast<double>(ink.total());
  if (r.ink_fraction < o.min_ink_fraction) {
    r.refusal = Refusal::kBlank;
    r.detail = "ink covers " + std::to_string(100 * r.ink_fraction) + " % of the sheet";
    return r;
  }
  r.occluder_reach_px = occluder_reach(photo, det.photo_to_sheet, ink);
  if (r.occluder_reach_px > o.max_occluder_reach_px) {
    r.refusal = Refusal::kHandOnDrawing;
    r.detail =
        "something reaches " + std::to_string(r.occluder_reach_px) + " px in over the sheet edge";
    return r;
  }
  r.drawing = norm.image;
  r.detail = det.detail;
  return r;
}

}  // namespace

CaptureResult capture_drawing(const cv::Mat& photo, const CaptureOptions& options) {
  try {
    return capture_impl(photo, options);
  } catch (const std::exception& e) {
    CaptureResult r;
    r.internal_error = std::string("capture failed: ") + e.what();
    return r;
  }
}

}  // namespace cs::capture

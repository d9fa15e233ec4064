#include "tests/pipeline/capture/synthetic_photo.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "pipeline/capture/colour.h"

namespace cs::capture::testing {

cv::Point2d apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

cv::Mat make_background(cv::Size size, unsigned seed) {
  // Wood-like: stripes plus noise at two scales, sRGB around 45..110, brownish.
  cv::RNG rng(seed);
  cv::Mat coarse(size.height / 16 + 1, size.width / 16 + 1, CV_32F), fine(size, CV_32F);
  rng.fill(coarse, cv::RNG::NORMAL, 0, 1);
  rng.fill(fine, cv::RNG::NORMAL, 0, 1);
  cv::resize(coarse, coarse, size, 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.5);
  cv::Mat bg(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double stripe = std::sin(0.045 * y + 0.8 * std::sin(0.004 * x)) * 0.5 + 0.5;
      const double v = 70 + 22 * stripe + 10 * coarse.at<float>(y, x) + 8 * fine.at<float>(y, x);
      bg.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(0.55 * v), cv::saturate_cast<uchar>(0.8 * v),
                    cv::saturate_cast<uchar>(1.05 * v));
    }
  return bg;
}

TestDrawing make_test_drawing(PaperSize paper, bool markers, bool with_creature) {
  TestDrawing d;
  const cv::Size size = sheet_pixels(paper);
  d.sheet = markers ? render_template_sheet(paper) : cv::Mat(size, CV_8UC3, cv::Scalar::all(255));
  d.character_mask = cv::Mat::zeros(size, CV_8U);
  const int W = size.width, H = size.height;
  if (with_creature) {
    const cv::Point body(W / 2 - 120, H / 2 + 90), head(W / 2 - 120, H / 2 - 230);
    const cv::Size body_axes(330, 230);
    const int head_r = 190;
    auto draw = [&](cv::Mat& img, const cv::Scalar& fill, const cv::Scalar& line, bool mask) {
      cv::ellipse(img, body, body_axes, 0, 0, 360, fill, cv::FILLED, cv::LINE_AA);
      cv::circle(img, head, head_r, fill, cv::FILLED, cv::LINE_AA);
      // Legs.
      for (int k = 0; k < 4; ++k) {
        const cv::Point top(body.x - 240 + 160 * k, body.y + 150);
        cv::rectangle(img, cv::Rect(top.x - 35, top.y, 70, 200), fill, cv::FILLED, cv::LINE_AA);
      }
      if (!mask) {
        cv::ellipse(img, body, body_axes, 0, 0, 360, line, 8, cv::LINE_AA);
        cv::circle(img, head, head_r, line, 8, cv::LINE_AA);
      }
    };
    draw(d.sheet, cv::Scalar(60, 150, 245), cv::Scalar(20, 20, 20), false);
    draw(d.character_mask, cv::Scalar(255), cv::Scalar(255), true);
    cv::ellipse(d.character_mask, body, body_axes + cv::Size(4, 4), 0, 0, 360, cv::Scalar(255),
                cv::FILLED);
    cv::circle(d.character_mask, head, head_r + 4, cv::Scalar(255), cv::FILLED);
    // Eyes: white eyeballs with black pupils; a mouth.
    const cv::Point le(head.x - 70, head.y - 30), re(head.x + 70, head.y - 30);
    for (const auto& e : {le, re}) {
      cv::circle(d.sheet, e, 34, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
      cv::circle(d.sheet, e, 34, cv::Scalar(20, 20, 20), 4, cv::LINE_AA);
      cv::circle(d.sheet, e, 15, cv::Scalar(20, 20, 20), cv::FILLED, cv::LINE_AA);
    }
    cv::ellipse(d.sheet, cv::Point(head.x, head.y + 70), cv::Size(80, 40), 0, 20, 160,
                cv::Scalar(40, 30, 160), 7, cv::LINE_AA);
    d.eyes = {cv::Point2d(le.x + 0.5, le.y + 0.5), cv::Point2d(re.x + 0.5, re.y + 0.5)};
  }
  if (!with_creature) return d;  // a blank sheet
  // Colour patches at the right: red, green, blue, yellow, purple, light pink, grey.
  const cv::Vec3b colours[] = {{40, 40, 210},  {60, 170, 40},   {190, 80, 30},  {40, 210, 240},
                               {150, 50, 120}, {200, 190, 250}, {128, 128, 128}};
  int y = 180;
  for (const auto& c : colours) {
    const cv::Rect r(W - 330, y, 110, 110);
    if (y + 110 > H - 200) break;
    d.sheet(r).setTo(cv::Scalar(c[0], c[1], c[2]));
    d.patches.push_back({r, c});
    y += 130;
  }
  return d;
}

SyntheticPhoto make_photo(const cv::Mat& sheet, const PhotoSpec& s) {
  using std::cos, std::sin;
  const double deg = std::numbers::pi / 180.0;
  const int pw = s.photo_size.width, ph = s.photo_size.height;
  const double f = 1.1 * pw;
  const double W = sheet.cols, H = sheet.rows;
  // Sheet centred at the origin of its plane, in sheet pixels; camera at distance D.
  const double D = f * W / (s.sheet_fraction * pw);
  const cv::Matx33d Rz(cos(s.rotation_deg * deg), -sin(s.rotation_deg * deg), 0,
                       sin(s.rotation_deg * deg), cos(s.rotation_deg * deg), 0, 0, 0, 1);
  const double ax = s.tilt_x_deg * deg, ay = s.tilt_y_deg * deg;
  const cv::Matx33d Rx(1, 0, 0, 0, cos(ax), -sin(ax), 0, sin(ax), cos(ax));
  const cv::Matx33d Ry(cos(ay), 0, sin(ay), 0, 1, 0, -sin(ay), 0, cos(ay));
  const cv::Matx33d R = Rx * Ry * Rz;
  const cv::Matx33d K(f, 0, (pw - 1) / 2.0 + s.offset.x, 0, f, (ph - 1) / 2.0 + s.offset.y, 0, 0,
                      1);
  const cv::Matx33d Rt(R(0, 0), R(0, 1), 0, R(1, 0), R(1, 1), 0, R(2, 0), R(2, 1), D);
  const cv::Matx33d C(1, 0, -(W - 1) / 2.0, 0, 1, -(H - 1) / 2.0, 0, 0, 1);
  cv::Matx33d Hm = K * Rt * C;
  Hm = Hm * (1.0 / Hm(2, 2));

  SyntheticPhoto out;
  out.sheet_to_photo = Hm;
  const auto sc = sheet_corners(sheet.cols == 1754 ? PaperSize::kA4 : PaperSize::kLetter);
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d p = apply(Hm, cv::Point2d(sc[i].x, sc[i].y));
    out.corners[i] = cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y));
  }

  // Render at 2x: hi-res coordinate q = 2 p + 0.5.
  const cv::Matx33d S2(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1);
  const cv::Size hi(2 * pw, 2 * ph);
  const cv::Mat sheet_lin = srgb8_to_linear(sheet);
  cv::Mat warped, cover;
  // Colour replicated past the edge: `cover` alone says how much of a pixel is sheet.
  cv::warpPerspective(sheet_lin, warped, cv::Mat(S2 * Hm), hi, cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  cv::Mat ones(sheet.size(), CV_32F, cv::Scalar(1.0f));
  cv::warpPerspective(ones, cover, cv::Mat(S2 * Hm), hi, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::resize(warped, warped, s.photo_size, 0, 0, cv::INTER_AREA);
  cv::resize(cover, cover, s.photo_size, 0, 0, cv::INTER_AREA);
  const cv::Mat bg = srgb8_to_linear(make_background(s.photo_size, s.seed));

  cv::Mat lin(s.photo_size, CV_32FC3);
  const double sa = cos(s.shadow_angle_deg * deg), sb = sin(s.shadow_angle_deg * deg);
  const double half = 0.5 * (std::abs(sa) * pw + std::abs(sb) * ph);
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      const float a = std::clamp(cover.at<float>(y, x), 0.0f, 1.0f);
      const cv::Vec3f sp = warped.at<cv::Vec3f>(y, x), bp = bg.at<cv::Vec3f>(y, x);
      const double dx = x - pw / 2.0, dy = y - ph / 2.0;
      const double ramp = std::clamp(0.5 + (sa * dx + sb * dy) / (2 * half), 0.0, 1.0);
      const double r2 = (dx * dx + dy * dy) / (0.25 * (pw * pw + ph * ph));
      const double g = s.exposure * (1.0 - s.shadow * ramp) * (1.0 - s.vignetting * r2);
      for (int c = 0; c < 3; ++c) {
        const double table = s.light_table ? 0.72 + 0.5 * (bp[c] - 0.08) : bp[c];
        const double refl = a * sp[c] + (1 - a) * table;
        lin.at<cv::Vec3f>(y, x)[c] = static_cast<float>(g * s.light_bgr[c] * refl + s.flare);
      }
    }
  // Fingers: skin-coloured ellipses reaching over the corner from outside the sheet.
  for (const auto& corner : {s.covered_corner, s.second_covered_corner}) {
    if (!corner) continue;
    const cv::Point2f c = out.corners[*corner];
    cv::Point2f centre(0, 0);
    for (const auto& p : out.corners) centre += p * 0.25f;
    const cv::Point2f dir = (c - centre) * (1.0f / static_cast<float>(cv::norm(c - centre)));
    const cv::Point2f tip = c - dir * static_cast<float>(70.0 * s.finger_scale);
    const cv::Point2f mid = tip + dir * static_cast<float>(160.0 * s.finger_scale);
    const double angle = std::atan2(dir.y, dir.x) / deg;
    const cv::Scalar skin(0.25 * s.exposure, 0.33 * s.exposure, 0.55 * s.exposure);
    cv::ellipse(lin, cv::Point(cvRound(mid.x), cvRound(mid.y)),
                cv::Size(cvRound(180 * s.finger_scale), cvRound(60 * s.finger_scale)), angle, 0,
                360, skin, cv::FILLED, cv::LINE_AA);
  }
  if (s.blur_sigma > 0) cv::GaussianBlur(lin, lin, cv::Size(0, 0), s.blur_sigma);
  cv::Mat photo = linear_to_srgb8(lin);
  if (s.noise_sigma > 0) {
    cv::Mat noise(photo.size(), CV_32FC3);
    cv::RNG rng(s.seed * 7919u + 1u);
    rng.fill(noise, cv::RNG::NORMAL, 0, s.noise_sigma);
    cv::Mat pf;
    photo.convertTo(pf, CV_32FC3);
    pf += noise;
    pf.convertTo(photo, CV_8UC3);
  }
  if (s.jpeg_quality > 0) {
    std::vector<uchar> buf;
    cv::imencode(".jpg", photo, buf, {cv::IMWRITE_JPEG_QUALITY, s.jpeg_quality});
    photo = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
  out.photo = photo;
  return out;
}

}  // namespace cs::capture::testing

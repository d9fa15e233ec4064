#include "pipeline/capture/colour.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace cs::capture {

double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

namespace {
const std::array<float, 256>& decode_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = static_cast<float>(srgb_to_linear(i / 255.0));
    return t;
  }();
  return table;
}

// 4096-entry encode table over [0, 1]; finer steps near black are interpolated.
constexpr int kEncodeSteps = 4096;
const std::array<float, kEncodeSteps + 1>& encode_table() {
  static const std::array<float, kEncodeSteps + 1> table = [] {
    std::array<float, kEncodeSteps + 1> t{};
    for (int i = 0; i <= kEncodeSteps; ++i)
      t[i] = static_cast<float>(255.0 * linear_to_srgb(static_cast<double>(i) / kEncodeSteps));
    return t;
  }();
  return table;
}
}  // namespace

cv::Mat srgb8_to_linear(const cv::Mat& bgr8) {
  CV_Assert(bgr8.type() == CV_8UC3);
  const auto& t = decode_table();
  cv::Mat out(bgr8.size(), CV_32FC3);
  for (int y = 0; y < bgr8.rows; ++y) {
    const auto* src = bgr8.ptr<cv::Vec3b>(y);
    auto* dst = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < bgr8.cols; ++x)
      dst[x] = cv::Vec3f(t[src[x][0]], t[src[x][1]], t[src[x][2]]);
  }
  return out;
}

cv::Mat linear_to_srgb8(const cv::Mat& linear_bgr) {
  CV_Assert(linear_bgr.type() == CV_32FC3);
  const auto& t = encode_table();
  cv::Mat out(linear_bgr.size(), CV_8UC3);
  for (int y = 0; y < linear_bgr.rows; ++y) {
    const auto* src = linear_bgr.ptr<cv::Vec3f>(y);
    auto* dst = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < linear_bgr.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        float v = src[x][c];
        if (!(v > 0.0f)) v = 0.0f;  // also maps NaN to black
        if (v > 1.0f) v = 1.0f;
        const float pos = v * kEncodeSteps;
        const int i = std::min(static_cast<int>(pos), kEncodeSteps - 1);
        const float f = pos - static_cast<float>(i);
        const float e = t[i] + f * (t[i + 1] - t[i]);
        dst[x][c] = static_cast<uchar>(std::lround(e));
      }
    }
  }
  return out;
}

cv::Vec3d lab_from_srgb8(const cv::Vec3b& bgr) {
  const double r = srgb_to_linear(bgr[2] / 255.0);
  const double g = srgb_to_linear(bgr[1] / 255.0);
  const double b = srgb_to_linear(bgr[0] / 255.0);
  // sRGB (D65) -> XYZ, normalised by the D65 white.
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
  const double y = (0.2126729 * r + 0.7151522 * g + 0.0721750 * b);
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
  auto f = [](double t) {
    constexpr double d = 6.0 / 29.0;
    return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
  };
  const double fx = f(x), fy = f(y), fz = f(z);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

cv::Mat lab_image(const cv::Mat& bgr8) {
  CV_Assert(bgr8.type() == CV_8UC3);
  cv::Mat f;
  bgr8.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::Mat lab;
  cv::cvtColor(f, lab, cv::COLOR_BGR2Lab);  // float input: L in [0, 100], sRGB gamma handled
  return lab;
}

double delta_e_76(const cv::Vec3d& a, const cv::Vec3d& b) { return cv::norm(a - b); }

double delta_e_2000(const cv::Vec3d& lab1, const cv::Vec3d& lab2) {
  using std::atan2, std::cos, std::exp, std::pow, std::sin, std::sqrt, std::abs;
  constexpr double pi = std::numbers::pi;
  auto deg = [](double rad) { return rad * 180.0 / pi; };
  auto rad = [](double d) { return d * pi / 180.0; };
  const double L1 = lab1[0], a1 = lab1[1], b1 = lab1[2];
  const double L2 = lab2[0], a2 = lab2[1], b2 = lab2[2];
  const double C1 = sqrt(a1 * a1 + b1 * b1), C2 = sqrt(a2 * a2 + b2 * b2);
  const double Cbar = 0.5 * (C1 + C2);
  const double Cbar7 = pow(Cbar, 7);
  const double G = 0.5 * (1 - sqrt(Cbar7 / (Cbar7 + pow(25.0, 7))));
  const double a1p = (1 + G) * a1, a2p = (1 + G) * a2;
  const double C1p = sqrt(a1p * a1p + b1 * b1), C2p = sqrt(a2p * a2p + b2 * b2);
  auto hue = [&](double ap, double bb) {
    if (ap == 0 && bb == 0) return 0.0;
    double h = deg(atan2(bb, ap));
    return h < 0 ? h + 360.0 : h;
  };
  const double h1p = hue(a1p, b1), h2p = hue(a2p, b2);
  const double dLp = L2 - L1, dCp = C2p - C1p;
  double dhp = 0;
  if (C1p * C2p != 0) {
    dhp = h2p - h1p;
    if (dhp > 180) dhp -= 360;
    if (dhp < -180) dhp += 360;
  }
  const double dHp = 2 * sqrt(C1p * C2p) * sin(rad(dhp / 2));
  const double Lbarp = 0.5 * (L1 + L2), Cbarp = 0.5 * (C1p + C2p);
  double hbarp = h1p + h2p;
  if (C1p * C2p != 0) {
    if (abs(h1p - h2p) <= 180) {
      hbarp = 0.5 * (h1p + h2p);
    } else {
      hbarp = (h1p + h2p < 360) ? 0.5 * (h1p + h2p + 360) : 0.5 * (h1p + h2p - 360);
    }
  }
  const double T = 1 - 0.17 * cos(rad(hbarp - 30)) + 0.24 * cos(rad(2 * hbarp)) +
                   0.32 * cos(rad(3 * hbarp + 6)) - 0.20 * cos(rad(4 * hbarp - 63));
  const double dtheta = 30 * exp(-pow((hbarp - 275) / 25, 2));
  const double Cbarp7 = pow(Cbarp, 7);
  const double RC = 2 * sqrt(Cbarp7 / (Cbarp7 + pow(25.0, 7)));
  const double SL = 1 + 0.015 * pow(Lbarp - 50, 2) / sqrt(20 + pow(Lbarp - 50, 2));
  const double SC = 1 + 0.045 * Cbarp;
  const double SH = 1 + 0.015 * Cbarp * T;
  const double RT = -sin(rad(2 * dtheta)) * RC;
  const double tl = dLp / SL, tc = dCp / SC, th = dHp / SH;
  return sqrt(tl * tl + tc * tc + th * th + RT * tc * th);
}

}  // namespace cs::capture

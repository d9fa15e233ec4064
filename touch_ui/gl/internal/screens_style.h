// The screens' palette and small helpers, shared by screens.cpp (the session screens) and
// screens_panels.cpp (the print, ticket and staff panels and the overlays). Private to them.
#pragma once

#include <cstddef>
#include <iterator>
#include <string>
#include <utility>

#include "touch_ui/gl/icons.h"
#include "touch_ui/gl/painter.h"

namespace cs::touch_ui {

// A bright, friendly palette on a warm background.
inline constexpr Color kBackground = rgb(0xFFF4E0);
inline constexpr Color kInk = rgb(0x2B2540);
inline constexpr Color kSoftInk = rgb(0x6B6480);
inline constexpr Color kWhite = rgb(0xFFFFFF);
inline constexpr Color kOrange = rgb(0xFF8A1F);
inline constexpr Color kGreen = rgb(0x27B15E);
inline constexpr Color kBlue = rgb(0x3B7BFF);
inline constexpr Color kPurple = rgb(0x8B5CF6);
inline constexpr Color kRed = rgb(0xF2545B);
inline constexpr Color kYellow = rgb(0xFFC93C);
inline constexpr Color kPanel = rgb(0xFFFFFF);
inline constexpr Color kPartColours[] = {rgb(0xFF5E7E), rgb(0x3B7BFF), rgb(0x27B15E), rgb(0xFF8A1F),
                                         rgb(0x8B5CF6), rgb(0x00B8C4), rgb(0xE0A800)};
inline Color part_colour(int i) {
  return kPartColours[static_cast<size_t>(i) % std::size(kPartColours)];
}

inline Icon icon_named(const std::string& name) {
  static const std::pair<const char*, Icon> kIcons[] = {
      {"close", Icon::kClose},       {"cross", Icon::kClose},         {"camera", Icon::kCamera},
      {"pencil", Icon::kPencil},     {"printer", Icon::kPrint},       {"check", Icon::kCheck},
      {"repeat", Icon::kUndo},       {"exit", Icon::kArrowLeft},      {"outline", Icon::kOutline},
      {"plane", Icon::kPlane},       {"landmarks", Icon::kLandmarks}, {"midline", Icon::kMidline},
      {"undo", Icon::kUndo},         {"plus", Icon::kPlus},           {"twin", Icon::kTwin},
      {"depth_minus", Icon::kDepth}, {"depth_plus", Icon::kDepth},    {"magic", Icon::kStar},
      {"hand", Icon::kStar},         {"backspace", Icon::kBack},
  };
  for (const auto& [n, icon] : kIcons) {
    if (name == n) return icon;
  }
  return Icon::kNone;
}

inline bool starts_with(const std::string& s, const char* prefix) {
  return s.rfind(prefix, 0) == 0;
}

}  // namespace cs::touch_ui

#include "session/session_ui.h"

#include <iterator>

namespace cs::kiosk {

namespace {
struct ActionName {
  UiAction action;
  const char* name;
};
constexpr ActionName kActionNames[] = {
    {UiAction::kNone, "none"},          {UiAction::kEnd, "end"},
    {UiAction::kTouch, "touch"},        {UiAction::kShutter, "shutter"},
    {UiAction::kRetake, "retake"},      {UiAction::kMakeIt, "make_it"},
    {UiAction::kChange, "change"},      {UiAction::kPrint, "print"},
    {UiAction::kDone, "done"},          {UiAction::kCancel, "cancel"},
    {UiAction::kStaffPin, "staff_pin"}, {UiAction::kStaffCommand, "staff_command"},
};

bool inside(int x, int y, int width, int height, double x0, double y0, double x1, double y1) {
  return x >= x0 * width && x < x1 * width && y >= y0 * height && y < y1 * height;
}
}  // namespace

const char* to_string(UiAction action) {
  for (const auto& a : kActionNames)
    if (a.action == action) return a.name;
  return "unknown";
}

UiAction parse_ui_action(const std::string& name) {
  for (const auto& a : kActionNames)
    if (name == a.name && a.action != UiAction::kEnd) return a.action;
  return UiAction::kNone;
}

UiAction screen_button_at(SessionState state, int x, int y, int width, int height) {
  if (x < 0 || y < 0 || x >= width || y >= height) return UiAction::kNone;
  // Bottom bar: the lowest fifth of the screen, split in a left, centre and right button.
  const bool left = inside(x, y, width, height, 0.0, 0.8, 0.25, 1.0);
  const bool centre = inside(x, y, width, height, 0.375, 0.8, 0.625, 1.0);
  const bool right = inside(x, y, width, height, 0.75, 0.8, 1.0, 1.0);
  const bool corner = inside(x, y, width, height, 0.0, 0.0, 0.15, 0.15);  // top-left "x"
  switch (state) {
    case SessionState::kAttract:
      return UiAction::kTouch;
    case SessionState::kCapture:
      return corner ? UiAction::kCancel : centre ? UiAction::kShutter : UiAction::kNone;
    case SessionState::kAnnotate:
      return corner  ? UiAction::kCancel
             : left  ? UiAction::kRetake
             : right ? UiAction::kMakeIt
                     : UiAction::kNone;
    case SessionState::kPreview:
      return left ? UiAction::kChange : right ? UiAction::kPrint : UiAction::kNone;
    case SessionState::kTicket:
      return centre ? UiAction::kDone : UiAction::kNone;
    case SessionState::kBuild:
    case SessionState::kPrint:
    case SessionState::kStaff:
      return UiAction::kNone;
  }
  static_assert(std::size(kActionNames) == 12);
  return UiAction::kNone;
}

}  // namespace cs::kiosk

#include "firmware_host/touch_ui_options.h"

namespace cs::kiosk {

touch_ui::TouchUiOptions touch_ui_options(const KioskConfig& config, const std::string& display,
                                          const std::string& input) {
  touch_ui::TouchUiOptions o;
  o.display = display;
  o.input = input;
  o.display_options.width = config.screen_width_px;
  o.display_options.height = config.screen_height_px;
  o.screen.width_px = config.screen_width_px;
  o.screen.height_px = config.screen_height_px;
  o.screen.width_mm = config.screen_width_mm;
  o.screen.height_mm = config.screen_height_mm;
  o.idle_timeout_s = config.idle_timeout_s;
  o.ticket_timeout_s = config.ticket_timeout_s;
  o.input_options.screen_width = config.screen_width_px;
  o.input_options.screen_height = config.screen_height_px;
  o.input_options.wait_timeout = std::chrono::seconds(2 * config.idle_timeout_s);
  return o;
}

}  // namespace cs::kiosk

// The touch UI's options from the kiosk's configuration: the daemon maps its own settings onto
// the UI, so that the UI never reads the daemon's configuration.
#pragma once

#include <string>

#include "firmware_host/kiosk_config.h"
#include "touch_ui/gl/touch_ui.h"

namespace cs::kiosk {

// Screen size and mm, idle and ticket timeouts from `config`, with the named display ("kms" on
// the kiosk) and input ("libinput") backends.
touch_ui::TouchUiOptions touch_ui_options(const KioskConfig& config,
                                          const std::string& display = "kms",
                                          const std::string& input = "libinput");

}  // namespace cs::kiosk

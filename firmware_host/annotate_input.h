// The touch UI's annotate controller (touch_ui/annotate_controller.h, `uilogic`) as the
// ScriptedUi's annotate screen: --simulate replays a script's fingers through it, so its
// strokes, drags and taps become annotations exactly as on the kiosk's screen.
#pragma once

#include <memory>

#include "firmware_host/kiosk_config.h"
#include "session/touch_script.h"

namespace cs::kiosk {

// The screen is the kiosk's (screen.* keys). The controller starts from the view's
// annotations (resume) or with one empty part. A UI that changed nothing makes no
// annotations (the daemon then uses --annotations), and then "make it" is reported as the
// button it is even though the controller's own (empty) annotations are not valid.
std::unique_ptr<AnnotateInput> make_controller_annotate_input(const KioskConfig& config);

}  // namespace cs::kiosk

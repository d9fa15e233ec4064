// kiosk-demo-photo DRAWING.png ANNOTATIONS.json PHOTO.png SHEET_ANNOTATIONS.json
// The demo's camera still (scripts/kiosk-demo.sh): the drawing pasted centred onto the A4
// template sheet and photographed by the capture tests' synthetic camera (turned 12 degrees,
// tilted 14), and its annotations moved onto the rectified sheet.
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tests/firmware_host/kiosk_photo_util.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr,
                 "usage: kiosk-demo-photo DRAWING.png ANNOTATIONS.json PHOTO.png "
                 "SHEET_ANNOTATIONS.json\n");
    return 2;
  }
  const cv::Mat drawing = cv::imread(argv[1], cv::IMREAD_COLOR);
  if (drawing.empty()) {
    std::fprintf(stderr, "kiosk-demo-photo: cannot read %s\n", argv[1]);
    return 1;
  }
  const cv::Point offset = cs::testing::centred_on_sheet(drawing.size());
  std::string error;
  if (!cs::testing::write_template_photo(argv[1], argv[3], offset, 12, 14, &error) ||
      !cs::testing::write_annotations_on_sheet(argv[2], argv[4], offset, &error)) {
    std::fprintf(stderr, "kiosk-demo-photo: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

// The build-volume check: a model's extent read back from its 3MF, and the print height that
// makes it fit the printer's volume (or the refusal below the minimum height).
#include "firmware_host/print_fit.h"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/firmware_host/kiosk_photo_util.h"
#include "tests/firmware_host/kiosk_test_util.h"
#include "tests/printer_link/ipp_test_printer.h"

namespace cs::kiosk {
namespace {

TEST(PrintFit, ExtentIsReadFromThe3mf) {
  std::string error;
  const auto cube = read_model_extent(cs::testing::kiosk_data("cube.3mf"), &error);
  ASSERT_TRUE(cube) << error;
  EXPECT_DOUBLE_EQ(cube->size_mm[0], 20.0);
  EXPECT_DOUBLE_EQ(cube->size_mm[1], 20.0);
  EXPECT_DOUBLE_EQ(cube->size_mm[2], 20.0);
  const std::string dir = cs::testing::make_temp_dir("fit");
  ASSERT_TRUE(cs::testing::write_box_3mf(dir + "/box.3mf", 120, 40, 80));
  const auto box = read_model_extent(dir + "/box.3mf", &error);
  ASSERT_TRUE(box) << error;
  EXPECT_NEAR(box->size_mm[0], 120.0, 1e-4);
  EXPECT_NEAR(box->size_mm[1], 40.0, 1e-4);
  EXPECT_NEAR(box->size_mm[2], 80.0, 1e-4);
  // Not a 3MF: a message, no crash.
  std::ofstream(dir + "/bad.3mf") << "not a zip";
  EXPECT_FALSE(read_model_extent(dir + "/bad.3mf", &error));
  EXPECT_NE(error.find("bad.3mf"), std::string::npos) << error;
  EXPECT_FALSE(read_model_extent(dir + "/missing.3mf", &error));
  cs::testing::remove_tree(dir);
}

TEST(PrintFit, ScalesDownToTheTightestAxisOrRefusesBelowTheMinimum) {
  const ModelExtent box{{120, 40, 80}};  // printed at 80 mm
  // Fits as it is: the requested height.
  PrintFit fit = fit_print_height(box, 80, {220, 220, 250}, 30);
  EXPECT_TRUE(fit.fits);
  EXPECT_FALSE(fit.scaled);
  EXPECT_DOUBLE_EQ(fit.height_mm, 80);
  // x is the tightest axis: 100 / 120 of 80 mm = 66.67, rounded down to 66.6.
  fit = fit_print_height(box, 80, {100, 100, 100}, 30);
  EXPECT_TRUE(fit.fits);
  EXPECT_TRUE(fit.scaled);
  EXPECT_DOUBLE_EQ(fit.height_mm, 66.6);
  // z is the tightest: 50 mm of height.
  fit = fit_print_height(box, 80, {200, 200, 50}, 30);
  EXPECT_TRUE(fit.scaled);
  EXPECT_DOUBLE_EQ(fit.height_mm, 50);
  // 30 / 120 of 80 mm = 20 mm, below the 30 mm minimum: refused, with the numbers for staff.
  fit = fit_print_height(box, 80, {30, 30, 30}, 30);
  EXPECT_FALSE(fit.fits);
  EXPECT_NE(fit.staff_reason.find("120.0 x 40.0 x 80.0 mm"), std::string::npos) << fit.staff_reason;
  EXPECT_NE(fit.staff_reason.find("only at 20.0 mm"), std::string::npos) << fit.staff_reason;
  // An unknown volume (a zero) checks nothing.
  fit = fit_print_height(box, 80, {0, 0, 0}, 30);
  EXPECT_TRUE(fit.fits);
  EXPECT_DOUBLE_EQ(fit.height_mm, 80);
}

}  // namespace
}  // namespace cs::kiosk

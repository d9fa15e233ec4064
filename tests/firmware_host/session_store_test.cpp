#include <gtest/gtest.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/session_store.h"
#include "tests/firmware_host/kiosk_test_util.h"
#include "tests/printer_link/ipp_test_printer.h"

#include <png.h>
#include <qrencode.h>

using namespace cs::kiosk;
namespace fs = std::filesystem;

namespace {

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = cs::testing::make_temp_dir("store"); }
  void TearDown() override { cs::testing::remove_tree(dir_); }
  std::string dir_;
};

TEST_F(StoreTest, SessionIdsAreRandom128Bit) {
  std::set<std::string> ids;
  for (int i = 0; i < 1000; ++i) {
    const std::string id = new_session_id();
    ASSERT_EQ(id.size(), 32u);
    EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos);
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 1000u);
}

TEST_F(StoreTest, AutosaveRoundTripsAndFindsTheUnfinishedSession) {
  SessionRecord a{new_session_id(), SessionState::kTicket, 100, 200, "AAA-AAA", 3};
  SessionRecord b{new_session_id(), SessionState::kPreview, 100, 300, "", 0};
  SessionRecord c{new_session_id(), SessionState::kAnnotate, 100, 250, "", 0};
  for (const auto& r : {a, b, c}) ASSERT_TRUE(save_session(dir_, r, nullptr));
  auto loaded = load_session(dir_, a.id);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->state, SessionState::kTicket);
  EXPECT_EQ(loaded->claim_code, "AAA-AAA");
  EXPECT_EQ(loaded->job_id, 3);
  auto unfinished = find_unfinished_session(dir_);
  ASSERT_TRUE(unfinished);
  EXPECT_EQ(unfinished->id, b.id);  // newest of preview/annotate; ticket is finished
  // No temporary files are left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_EQ(e.path().extension(), e.is_directory() ? "" : ".json") << e.path();
  std::ofstream(session_dir(dir_, c.id) + "/autosave.json") << "{ garbage";
  EXPECT_FALSE(load_session(dir_, c.id));
}

TEST_F(StoreTest, RetentionDeletesWholeExpiredSessions) {
  const int64_t now = 1'800'000'000;
  SessionRecord old_one{new_session_id(), SessionState::kTicket, 0, now - 73 * 3600, "", 0};
  SessionRecord fresh{new_session_id(), SessionState::kTicket, 0, now - 71 * 3600, "", 0};
  for (const auto& r : {old_one, fresh}) {
    ASSERT_TRUE(save_session(dir_, r, nullptr));
    std::ofstream(session_dir(dir_, r.id) + "/drawing.png") << "pixels";
    fs::create_directories(session_dir(dir_, r.id) + "/build");
    std::ofstream(session_dir(dir_, r.id) + "/build/creature.3mf") << "model";
  }
  // A session whose job is still waiting for the printer keeps its model.
  EXPECT_EQ(purge_expired_sessions(dir_, 72, now, {old_one.id}), 0);
  EXPECT_TRUE(fs::exists(session_dir(dir_, old_one.id) + "/build/creature.3mf"));
  EXPECT_EQ(purge_expired_sessions(dir_, 72, now), 1);
  EXPECT_FALSE(fs::exists(session_dir(dir_, old_one.id)));
  EXPECT_TRUE(fs::exists(session_dir(dir_, fresh.id) + "/drawing.png"));
  EXPECT_EQ(purge_expired_sessions(dir_, 72, now), 0);
}

TEST(ClaimTicket, CodesUseTheUnambiguousAlphabet) {
  std::set<std::string> codes;
  for (int i = 0; i < 2000; ++i) {
    const std::string code = make_claim_code();
    ASSERT_TRUE(is_claim_code(code)) << code;
    EXPECT_EQ(code.find_first_of("0O1IL2Z5S8B"), std::string::npos);
    codes.insert(code);
  }
  EXPECT_GT(codes.size(), 1990u);  // 25^6 = 244 million codes
  EXPECT_FALSE(is_claim_code("ABC123"));
  EXPECT_FALSE(is_claim_code("AB0-123"));
  EXPECT_EQ(expected_ready_time(1000, 2, 120), 1000 + 3 * 120 * 60);
}

TEST(ClaimTicket, QrPngHoldsExactlyTheEncodedModules) {
  const std::string dir = cs::testing::make_temp_dir("qr");
  const std::string text = "CREATURESHOP:K7Q-4MT";
  const int modules = write_qr_png(text, dir + "/qr.png", 4, nullptr);
  ASSERT_GT(modules, 0);
  QRcode* qr = QRcode_encodeString(text.c_str(), 0, QR_ECLEVEL_M, QR_MODE_8, 1);
  ASSERT_NE(qr, nullptr);
  EXPECT_EQ(modules, qr->width);
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&img, (dir + "/qr.png").c_str()));
  img.format = PNG_FORMAT_GRAY;
  std::vector<png_byte> px(PNG_IMAGE_SIZE(img));
  ASSERT_TRUE(png_image_finish_read(&img, nullptr, px.data(), 0, nullptr));
  const int side = (modules + 8) * 4;
  ASSERT_EQ(static_cast<int>(img.width), side);
  int mismatches = 0;
  for (int y = 0; y < modules; ++y)
    for (int x = 0; x < modules; ++x) {
      const bool dark = qr->data[y * modules + x] & 1;
      const png_byte v = px[static_cast<std::size_t>((y + 4) * 4 + 2) * side + (x + 4) * 4 + 2];
      mismatches += dark != (v < 128);
    }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(px[0], 255);  // quiet zone
  QRcode_free(qr);
  cs::testing::remove_tree(dir);
}

TEST(ClaimTicket, TicketHasThumbnailQrReadyTimeAndTheAgeLabel) {
  const std::string dir = cs::testing::make_temp_dir("ticket");
  ASSERT_TRUE(cs::testing::write_test_drawing(dir + "/drawing.png", 1754, 1240));
  ClaimTicket t{"K7Q-4MT", 12, 1'800'000'000, 3};
  std::string error;
  ASSERT_TRUE(write_claim_ticket(dir, t, dir + "/drawing.png", &error)) << error;
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&img, (dir + "/thumbnail.png").c_str()));
  EXPECT_EQ(img.width, 256u);
  EXPECT_EQ(img.height, 180u);  // 1240 * 256 / 1754
  png_image_free(&img);
  const std::string json = cs::testing::read_file(dir + "/ticket.json");
  EXPECT_NE(json.find("\"claim_code\": \"K7Q-4MT\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"ready_at\": 1800000000"), std::string::npos);
  // The printed figure's label (a toy with small parts: not for children under 36 months).
  EXPECT_NE(json.find("\"age_warning\": \"Not for children under 3\""), std::string::npos) << json;
  EXPECT_FALSE(write_claim_ticket(dir, t, dir + "/missing.png", &error));
  cs::testing::remove_tree(dir);
}

}  // namespace

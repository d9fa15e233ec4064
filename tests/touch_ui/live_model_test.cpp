// The live model worker: latest request wins, stale results are dropped, the caller never
// waits for modelling.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "tests/touch_ui/touch_ui_test_util.h"
#include "touch_ui/annotation_editor.h"
#include "touch_ui/live_model.h"

namespace cs::ui {
namespace {

using Clock = std::chrono::steady_clock;

Annotations body_annotations(double thickness) {
  AnnotationEditor editor(800, 600);
  EXPECT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace({{360, 330}, {220, 140}}, 80)));
  EXPECT_TRUE(editor.set_thickness(thickness));
  return editor.annotations();
}

double micros(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

TEST(LiveModel, BurstOfRequestsEndsWithTheLatestMeshAndNeverBlocksTheCaller) {
  LiveModel live;
  std::vector<Annotations> requests;
  for (int i = 0; i < 20; ++i) requests.push_back(body_annotations(0.5 + 0.1 * i));
  std::vector<double> waits;
  uint64_t last = 0;
  for (const Annotations& a : requests) {
    const auto t0 = Clock::now();
    last = live.request(a, 0);
    waits.push_back(micros(Clock::now() - t0));
    const auto t1 = Clock::now();
    (void)live.take_result();  // polling while the worker models
    waits.push_back(micros(Clock::now() - t1));
  }
  EXPECT_EQ(last, 20u);
  std::sort(waits.begin(), waits.end());
  std::printf("request/take_result: median %.1f us, top %.1f %.1f %.1f us\n",
              waits[waits.size() / 2], waits[waits.size() - 3], waits[waits.size() - 2],
              waits.back());
  EXPECT_LT(waits.back(), 1000.0);  // never waits for modelling

  ASSERT_TRUE(live.wait_idle(std::chrono::seconds(60)));
  std::optional<LiveModelResult> result = live.take_result();
  ASSERT_TRUE(result);
  EXPECT_EQ(result->generation, 20u);
  EXPECT_EQ(live.latest_delivered(), 20u);
  ASSERT_TRUE(result->ok) << result->error;
  EXPECT_GT(result->mesh.F.rows(), 100);
  EXPECT_FALSE(live.take_result());  // delivered once
  // The superseded requests were never modelled (at most the one already running was).
  EXPECT_LE(live.models_run(), 2);

  // It is the latest request's mesh: the same as modelling that request directly.
  PartModeler direct(live_model_options());
  ASSERT_TRUE(direct.build(*live_part_input(requests.back(), 0)));
  ASSERT_EQ(direct.model().mesh.V.rows(), result->mesh.V.rows());
  EXPECT_EQ(direct.model().mesh.V, result->mesh.V);
  EXPECT_EQ(direct.model().mesh.F, result->mesh.F);
}

TEST(LiveModel, AStaleResultIsDropped) {
  LiveModel live;
  const Annotations thin = body_annotations(0.5), fat = body_annotations(3.0);
  live.request(thin, 0);
  // Let the worker start on the first one, then supersede it while it models.
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  live.request(fat, 0);
  ASSERT_TRUE(live.wait_idle(std::chrono::seconds(60)));
  const std::optional<LiveModelResult> r = live.take_result();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->generation, 2u);
  EXPECT_FALSE(live.take_result());  // the first one's mesh, if made, was never delivered
  PartModeler direct(live_model_options());
  ASSERT_TRUE(direct.build(*live_part_input(fat, 0)));
  EXPECT_EQ(direct.model().mesh.V, r->mesh.V);
}

TEST(LiveModel, PartsThatCannotBeModelledSayWhy) {
  LiveModel live;
  AnnotationEditor editor(800, 600);  // an untraced body
  live.request(editor.annotations(), 0);
  ASSERT_TRUE(live.wait_idle(std::chrono::seconds(10)));
  std::optional<LiveModelResult> r = live.take_result();
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok);
  EXPECT_EQ(r->error, "the part has no outline yet");
  live.request(editor.annotations(), 7);  // no such part
  ASSERT_TRUE(live.wait_idle(std::chrono::seconds(10)));
  r = live.take_result();
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok);
}

TEST(LiveModel, TheMeshProjectsOntoThePartsOutlineInTheDrawingFrame) {
  LiveModel live;
  live.request(body_annotations(1.0), 0);
  ASSERT_TRUE(live.wait_idle(std::chrono::seconds(60)));
  const LiveModelResult r = *live.take_result();
  ASSERT_TRUE(r.ok) << r.error;
  // The body ellipse, u in [140, 580], v in [190, 470]: X = u, Y = 600 - v in the drawing frame.
  const Eigen::Vector3d lo = r.mesh.V.colwise().minCoeff(), hi = r.mesh.V.colwise().maxCoeff();
  EXPECT_NEAR(lo.x(), 140, 3);
  EXPECT_NEAR(hi.x(), 580, 3);
  EXPECT_NEAR(lo.y(), 130, 3);
  EXPECT_NEAR(hi.y(), 410, 3);
  EXPECT_GT(hi.z() - lo.z(), 100);     // inflated, both sides
  EXPECT_NEAR(hi.z(), -lo.z(), 1e-6);  // mirror-symmetric about the drawing plane
}

TEST(LiveModel, DestroyedWhileModellingReturnsPromptly) {
  const auto t0 = Clock::now();
  {
    LiveModel live;
    live.request(body_annotations(1.0), 0);
    live.request(body_annotations(2.0), 0);
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 30.0);
}

}  // namespace
}  // namespace cs::ui

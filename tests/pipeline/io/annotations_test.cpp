// The annotation loader against every rule of shared/contracts/annotations.md. Each invalid
// case is a valid document with one thing broken, and must yield exactly the expected problem.
#include "pipeline/io/annotations.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

namespace cs {
namespace {

using json = nlohmann::json;

json rect(double x0, double y0, double x1, double y1) {
  return json::array({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

json part(const std::string& name, json outline) {
  return {{"name", name}, {"outline", std::move(outline)}};
}

// image 1024 x 768; body [100,500]x[200,500] is the root.
json body() { return part("body", rect(100, 200, 500, 500)); }

json doc(std::vector<json> parts) {
  return {{"format", "creatureshop.annotations"},
          {"version", 1},
          {"image", {{"width", 1024}, {"height", 768}}},
          {"parts", std::move(parts)}};
}

json minimal() { return doc({body()}); }

// "p<i>", appended: GCC 12 raises a false -Wrestrict on "literal" + std::string at -O3.
std::string numbered(int i) {
  std::string s = "p";
  s += std::to_string(i);
  return s;
}

// A creature using every field: body, head (overlaps the body), two legs (twins).
json creature() {
  json head = part("head", rect(450, 100, 650, 300));
  head["symmetry"] = {{"direction", {1, 0.5}}, {"angle_deg", 30}};
  head["landmarks"] = {{{520, 180}, {580, 180}}};
  head["midline"] = {{550, 100}, {550, 200}, {551, 300}};
  head["thickness"] = 1.5;
  head["depth_offset"] = -12.25;
  json leg_fl = part("leg_fl", rect(150, 450, 200, 650));
  leg_fl["attach_to"] = "body";
  json leg_fr = part("leg_fr", rect(250, 450, 300, 650));
  leg_fr["mirror_of"] = "leg_fl";
  json tail = part("tail", rect(20, 300, 120, 320));
  tail["symmetry"] = "auto";
  tail["landmarks"] = {{{30, 310}, {40, 310}}, {{50, 305}, {60, 305}}};
  return doc({body(), head, leg_fl, leg_fr, tail});
}

AnnotationLoadResult parse(const json& j, const AnnotationLoadOptions& options = {}) {
  return parse_annotations(j.dump(), options);
}

std::string listing(const AnnotationLoadResult& r) {
  std::string s;
  for (const Problem& p : r.problems) s += "\n  " + format_problem("f", p);
  return s.empty() ? "\n  (no problems)" : s;
}

// Exactly one problem, at `path`, whose message contains `text`.
::testing::AssertionResult Only(const AnnotationLoadResult& r, const std::string& path,
                                const std::string& text) {
  if (r.annotations) return ::testing::AssertionFailure() << "accepted; problems:" << listing(r);
  if (r.problems.size() != 1 || r.problems[0].path != path ||
      r.problems[0].message.find(text) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "expected exactly [" << path << ": ..." << text << "...], got:" << listing(r);
  }
  return ::testing::AssertionSuccess();
}

// Some problem at `path` containing `text` (others may exist).
::testing::AssertionResult Has(const AnnotationLoadResult& r, const std::string& path,
                               const std::string& text) {
  if (r.annotations) return ::testing::AssertionFailure() << "accepted; problems:" << listing(r);
  for (const Problem& p : r.problems) {
    if (p.path == path && p.message.find(text) != std::string::npos)
      return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "no [" << path << ": ..." << text << "...] in:" << listing(r);
}

::testing::AssertionResult Ok(const AnnotationLoadResult& r) {
  if (r.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "rejected:" << listing(r);
}

// ---------------------------------------------------------------------------- valid files

TEST(AnnotationsValid, ContractExample) {
  const auto r = parse_annotations(R"({
    "format": "creatureshop.annotations",
    "version": 1,
    "image": { "width": 1024, "height": 768 },
    "parts": [ { "name": "body", "outline": [[120, 300], [400, 280], [430, 420], [140, 450]] } ]
  })");
  ASSERT_TRUE(Ok(r));
  const Annotations& a = *r.annotations;
  EXPECT_EQ(a.width, 1024);
  EXPECT_EQ(a.height, 768);
  ASSERT_EQ(a.parts.size(), 1u);
  const PartAnnotation& p = a.parts[0];
  EXPECT_EQ(p.name, "body");
  ASSERT_EQ(p.outline.size(), 4u);
  EXPECT_EQ(p.outline[2], Point2(430, 420));
  EXPECT_EQ(p.symmetry.kind, SymmetryAnnotation::Kind::kAbsent);
  EXPECT_TRUE(p.landmarks.empty());
  EXPECT_TRUE(p.midline.empty());
  EXPECT_EQ(p.thickness, 1.0);
  EXPECT_EQ(p.depth_offset, 0.0);
  EXPECT_FALSE(p.attach_to);
  EXPECT_FALSE(p.mirror_of);
  EXPECT_EQ(p.parent, -1);
  EXPECT_EQ(p.twin, -1);
}

TEST(AnnotationsValid, EveryFieldAndResolvedRelations) {
  const auto r = parse(creature());
  ASSERT_TRUE(Ok(r));
  const auto& parts = r.annotations->parts;
  ASSERT_EQ(parts.size(), 5u);
  const PartAnnotation& head = parts[1];
  EXPECT_EQ(head.symmetry.kind, SymmetryAnnotation::Kind::kExplicit);
  EXPECT_EQ(head.symmetry.direction, Point2(1, 0.5));
  EXPECT_EQ(head.symmetry.angle_deg, 30.0);
  ASSERT_EQ(head.landmarks.size(), 1u);
  EXPECT_EQ(head.landmarks[0].first, Point2(520, 180));
  EXPECT_EQ(head.landmarks[0].second, Point2(580, 180));
  ASSERT_EQ(head.midline.size(), 3u);
  EXPECT_EQ(head.thickness, 1.5);
  EXPECT_EQ(head.depth_offset, -12.25);
  EXPECT_EQ(head.parent, 0);      // by overlap
  EXPECT_EQ(parts[2].parent, 0);  // attach_to
  EXPECT_EQ(parts[2].attach_to, "body");
  EXPECT_EQ(parts[3].twin, 2);
  EXPECT_EQ(parts[3].parent, 0);  // the twin's parent
  EXPECT_EQ(parts[3].mirror_of, "leg_fl");
  EXPECT_EQ(parts[4].symmetry.kind, SymmetryAnnotation::Kind::kAuto);
  EXPECT_EQ(parts[4].landmarks.size(), 2u);
  EXPECT_EQ(parts[4].parent, 0);
}

TEST(AnnotationsValid, ExtensionKeysAtEveryLevel) {
  json j = creature();
  j["x-kiosk"] = {{"session", 17}, {"deep", {{{"a", {1, 2, {3}}}}}}};
  j["image"]["x-dpi"] = 150;
  j["parts"][0]["x-colour"] = "red";
  j["parts"][1]["symmetry"]["x-note"] = nullptr;
  EXPECT_TRUE(Ok(parse(j)));
}

TEST(AnnotationsValid, BoundaryValuesAccepted) {
  json j = doc({part("b", rect(0, 0, 16, 16))});
  j["image"] = {{"width", 16}, {"height", 16}};  // smallest image, outline on its border
  EXPECT_TRUE(Ok(parse(j)));
  j = doc({part("b", rect(100, 100, 104, 104))});  // exactly 16 px^2
  j["parts"][0]["thickness"] = 0.05;
  EXPECT_TRUE(Ok(parse(j)));
  j["parts"][0]["thickness"] = 20;
  j["parts"][0]["symmetry"] = {{"direction", {0, -1e-300}}, {"angle_deg", 85}};
  EXPECT_TRUE(Ok(parse(j)));
  j["image"] = {{"width", 16384}, {"height", 16384}};
  EXPECT_TRUE(Ok(parse(j)));
  j["parts"][0]["name"] = std::string(32, 'a');
  EXPECT_TRUE(Ok(parse(j)));
  j["parts"][0]["name"] = "Az09_-";
  EXPECT_TRUE(Ok(parse(j)));
}

TEST(AnnotationsValid, LargestOutlinesAndMostParts) {
  json circle = json::array();
  for (int i = 0; i < 4096; ++i) {
    const double t = 2 * std::numbers::pi * i / 4096;
    circle.push_back({512 + 300 * std::cos(t), 384 + 300 * std::sin(t)});
  }
  std::vector<json> parts = {part("body", circle)};
  for (int i = 1; i < 64; ++i) parts.push_back(part(numbered(i), rect(400 + i, 300, 420 + i, 320)));
  const auto r = parse(doc(parts));
  ASSERT_TRUE(Ok(r));
  // Each square lies inside the body (overlap 400) and overlaps its predecessor by 380.
  for (int i = 1; i < 64; ++i) EXPECT_EQ(r.annotations->parts[i].parent, 0);
}

TEST(AnnotationsValid, ParentIsEarlierPartWithLargestOverlap) {
  // head [450,650]x[100,300] overlaps body [100,500]x[200,500].
  // hat overlaps head by [460,510]x[160,210] = 2500 and body by [460,500]x[200,210] = 400.
  json head = part("head", rect(450, 100, 650, 300));
  json hat = part("hat", rect(460, 160, 510, 210));
  auto r = parse(doc({body(), head, hat}));
  ASSERT_TRUE(Ok(r));
  EXPECT_EQ(r.annotations->parts[1].parent, 0);
  EXPECT_EQ(r.annotations->parts[2].parent, 1);
  // hat2: body [460,500]x[200,260] = 2400, head [460,520]x[200,260] = 3600.
  json hat2 = part("hat2", rect(460, 200, 520, 260));
  r = parse(doc({body(), head, hat2}));
  ASSERT_TRUE(Ok(r));
  EXPECT_EQ(r.annotations->parts[2].parent, 1);
  // hat3: body [420,480]x[200,260] = 3600, head [450,480]x[200,260] = 1800.
  json hat3 = part("hat3", rect(420, 200, 480, 260));
  r = parse(doc({body(), head, hat3}));
  ASSERT_TRUE(Ok(r));
  EXPECT_EQ(r.annotations->parts[2].parent, 0);
}

TEST(AnnotationsValid, ExplicitAttachNeedsNoOverlap) {
  json ear = part("ear", rect(800, 50, 850, 100));
  ear["attach_to"] = "body";
  const auto r = parse(doc({body(), ear}));
  ASSERT_TRUE(Ok(r));
  EXPECT_EQ(r.annotations->parts[1].parent, 0);
}

TEST(AnnotationsValid, TwinWithMatchingAttachTo) {
  json j = creature();
  j["parts"][3]["attach_to"] = "body";
  const auto r = parse(j);
  ASSERT_TRUE(Ok(r));
  EXPECT_EQ(r.annotations->parts[3].parent, 0);
  EXPECT_EQ(r.annotations->parts[3].twin, 2);
}

TEST(AnnotationsValid, DrawingSizeMatches) {
  AnnotationLoadOptions options;
  options.drawing_size = Eigen::Vector2i(1024, 768);
  EXPECT_TRUE(Ok(parse(minimal(), options)));
}

// ------------------------------------------------------------------------------ document

TEST(AnnotationsDocument, NotJson) {
  EXPECT_TRUE(Only(parse_annotations(""), "", "not valid JSON"));
  EXPECT_TRUE(Only(parse_annotations("{"), "", "not valid JSON"));
  EXPECT_TRUE(Only(parse_annotations(minimal().dump() + "x"), "", "not valid JSON"));
  EXPECT_TRUE(Only(parse_annotations("{\"format\": NaN}"), "", "not valid JSON"));
  EXPECT_TRUE(Only(parse_annotations("{\"a\": \"\xff\xfe\"}"), "", "not valid JSON"));
  EXPECT_TRUE(Only(parse_annotations(std::string("{\0}", 3)), "", "not valid JSON"));
  // Messages stay on one printable line.
  const auto r = parse_annotations("{\n\n\"\x01");
  ASSERT_EQ(r.problems.size(), 1u);
  for (char c : r.problems[0].message) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << int(c);
}

TEST(AnnotationsDocument, DeepNestingIsRefusedNotOverflowed) {
  EXPECT_TRUE(Only(parse_annotations(std::string(1000000, '[')), "", "nested deeper"));
  std::string deep = "{\"x-deep\": " + std::string(100, '[') + std::string(100, ']') + "}";
  EXPECT_TRUE(Only(parse_annotations(deep), "", "nested deeper"));
}

TEST(AnnotationsDocument, NotAnObject) {
  EXPECT_TRUE(Only(parse_annotations("[]"), "", "must be a JSON object, not array"));
  EXPECT_TRUE(Only(parse_annotations("17"), "", "must be a JSON object, not number"));
}

TEST(AnnotationsDocument, Format) {
  json j = minimal();
  j["format"] = "creatureshop.annotation";
  EXPECT_TRUE(Only(parse(j), "format", "must be \"creatureshop.annotations\""));
  j["format"] = 1;
  EXPECT_TRUE(Only(parse(j), "format", "must be a string, not number"));
  j.erase("format");
  EXPECT_TRUE(Only(parse(j), "format", "missing"));
}

TEST(AnnotationsDocument, Version) {
  json j = minimal();
  j["version"] = 2;
  EXPECT_TRUE(Only(parse(j), "version", "unsupported version 2"));
  j["version"] = -1;
  EXPECT_TRUE(Only(parse(j), "version", "unsupported version -1"));
  j["version"] = 1.0;
  EXPECT_TRUE(Only(parse(j), "version", "integer"));
  j["version"] = "1";
  EXPECT_TRUE(Only(parse(j), "version", "not string"));
  j.erase("version");
  EXPECT_TRUE(Only(parse(j), "version", "missing"));
}

TEST(AnnotationsDocument, UnknownKeysAtEveryLevel) {
  json j = minimal();
  j["Parts"] = json::array();
  EXPECT_TRUE(Only(parse(j), "Parts", "unknown key"));
  j = minimal();
  j["image"]["depth"] = 3;
  EXPECT_TRUE(Only(parse(j), "image.depth", "unknown key"));
  j = minimal();
  j["parts"][0]["thicknes"] = 2;
  EXPECT_TRUE(Only(parse(j), "parts[0].thicknes", "unknown key"));
  j = minimal();
  j["parts"][0]["symmetry"] = {{"direction", {1, 0}}, {"angle_deg", 10}, {"angle", 10}};
  EXPECT_TRUE(Only(parse(j), "parts[0].symmetry.angle", "unknown key"));
  j = minimal();
  j["parts"][0]["X-upper"] = 1;  // the prefix is lower-case "x-"
  EXPECT_TRUE(Only(parse(j), "parts[0].X-upper", "unknown key"));
  j = minimal();
  j["a.b\n"] = 1;  // an odd key is quoted in the path
  EXPECT_TRUE(Only(parse(j), "[\"a.b\\n\"]", "unknown key"));
}

TEST(AnnotationsDocument, DuplicateKeysAreErrors) {
  const std::string text = R"({"format": "creatureshop.annotations", "version": 1,
    "image": {"width": 1024, "height": 768, "width": 1024},
    "parts": [{"name": "body", "outline": [[100,200],[500,200],[500,500],[100,500]],
               "name": "body"}]})";
  const auto r = parse_annotations(text);
  ASSERT_EQ(r.problems.size(), 2u) << listing(r);
  EXPECT_TRUE(Has(r, "image.width", "duplicate key"));
  EXPECT_TRUE(Has(r, "parts[0].name", "duplicate key"));
}

TEST(AnnotationsDocument, ImageSize) {
  const std::pair<json, std::string> cases[] = {
      {15, "must be 16 to 16384, not 15"},
      {16385, "must be 16 to 16384, not 16385"},
      {-1024, "not -1024"},
      {1.5, "must be an integer, not 1.5"},
      {1024.0, "must be an integer, not 1024"},
      {"1024", "not string"},
      {nullptr, "not null"},
      {json::parse("18446744073709551615"), "not 18446744073709551615"},
  };
  for (const auto& [value, text] : cases) {
    json j = minimal();
    j["image"]["width"] = value;
    EXPECT_TRUE(Only(parse(j), "image.width", text)) << value.dump();
  }
  json j = minimal();
  j["image"].erase("height");
  EXPECT_TRUE(Only(parse(j), "image.height", "missing"));
  j["image"] = json::array({1024, 768});
  EXPECT_TRUE(Only(parse(j), "image", "must be an object"));
}

TEST(AnnotationsDocument, HugeNumbersAreNotFinite) {
  // Strict JSON has no NaN or Infinity, but 1e400 overflows a double.
  std::string text = minimal().dump();
  text.replace(text.find("1024"), 4, "1e400");
  EXPECT_TRUE(Only(parse_annotations(text), "image.width", "must be a finite number"));
  text = minimal().dump();
  text.replace(text.find("[100.0,200.0]"), 13, "[1e400,200]");
  EXPECT_TRUE(Only(parse_annotations(text), "parts[0].outline[0][0]", "finite"));
  text = minimal().dump();
  text.replace(text.find("[100.0,200.0]"), 13, "[-1e999,200]");
  EXPECT_TRUE(Only(parse_annotations(text), "parts[0].outline[0][0]", "finite"));
}

TEST(AnnotationsDocument, DrawingSizeMismatch) {
  AnnotationLoadOptions options;
  options.drawing_size = Eigen::Vector2i(800, 768);
  EXPECT_TRUE(Only(parse(minimal(), options), "image.width", "is 1024 but the drawing is 800"));
  options.drawing_size = Eigen::Vector2i(1024, 600);
  EXPECT_TRUE(Only(parse(minimal(), options), "image.height", "is 768 but the drawing is 600"));
}

TEST(AnnotationsDocument, PartsCount) {
  json j = minimal();
  j["parts"] = json::array();
  EXPECT_TRUE(Only(parse(j), "parts", "at least one part"));
  j["parts"] = json::object();
  EXPECT_TRUE(Only(parse(j), "parts", "must be an array of parts, not object"));
  j.erase("parts");
  EXPECT_TRUE(Only(parse(j), "parts", "missing"));
  std::vector<json> parts = {body()};
  for (int i = 1; i < 65; ++i) parts.push_back(part(numbered(i), rect(200, 300, 220, 320)));
  EXPECT_TRUE(Only(parse(doc(parts)), "parts", "holds 65 parts; at most 64"));
}

TEST(AnnotationsDocument, WrongTypesNameTheirPath) {
  json j = minimal();
  j["parts"][0] = "body";
  EXPECT_TRUE(Only(parse(j), "parts[0]", "must be an object, not string"));
  j = minimal();
  j["parts"][0]["outline"] = "square";
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "not string"));
  j = minimal();
  j["parts"][0]["outline"][2] = {500, 500, 0};
  EXPECT_TRUE(Only(parse(j), "parts[0].outline[2]", "not an array of 3"));
  j = minimal();
  j["parts"][0]["outline"][1][0] = "500";
  EXPECT_TRUE(Only(parse(j), "parts[0].outline[1][0]", "must be a number, not string"));
  j = minimal();
  j["parts"][0]["outline"][1][1] = true;
  EXPECT_TRUE(Only(parse(j), "parts[0].outline[1][1]", "not boolean"));
  j = minimal();
  j["parts"][0]["name"] = 7;
  EXPECT_TRUE(Only(parse(j), "parts[0].name", "must be a string"));
  j = minimal();
  j["parts"][0]["thickness"] = "thick";
  EXPECT_TRUE(Only(parse(j), "parts[0].thickness", "must be a number"));
  j = creature();
  j["parts"][2]["attach_to"] = 0;
  EXPECT_TRUE(Only(parse(j), "parts[2].attach_to", "must be a string"));
  j = creature();
  j["parts"][3]["mirror_of"] = nullptr;
  EXPECT_TRUE(Only(parse(j), "parts[3].mirror_of", "must be a string, not null"));
  j = creature();
  j["parts"][1]["landmarks"] = {{1, 2}};
  EXPECT_TRUE(Has(parse(j), "parts[1].landmarks[0][0]", "must be a point"));
}

TEST(AnnotationsDocument, AllProblemsReportedTogether) {
  json j = creature();
  j["version"] = 3;
  j["image"]["height"] = 8;
  j["parts"][1]["thickness"] = 0;
  j["parts"][2]["name"] = "left leg";
  j["parts"][4]["outline"] = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};
  const auto r = parse(j);
  EXPECT_FALSE(r.annotations);
  EXPECT_TRUE(Has(r, "version", "unsupported"));
  EXPECT_TRUE(Has(r, "image.height", "not 8"));
  EXPECT_TRUE(Has(r, "parts[1].thickness", "not 0"));
  EXPECT_TRUE(Has(r, "parts[2].name", "not a valid name"));
  EXPECT_TRUE(Has(r, "parts[4].outline", "intersects itself"));
  // leg_fr's twin has no valid name now: its mirror_of names nothing.
  EXPECT_TRUE(Has(r, "parts[3].mirror_of", "no part is named \"leg_fl\""));
  EXPECT_EQ(r.problems.size(), 6u) << listing(r);
}

TEST(AnnotationsDocument, ProblemFloodIsCapped) {
  json j = minimal();
  for (int i = 0; i < 1000; ++i) j["parts"][0]["outline"].push_back(json::array({"u", "v"}));
  const auto r = parse(j);
  ASSERT_EQ(r.problems.size(), 201u);
  EXPECT_EQ(r.problems.back().path, "");
  EXPECT_NE(r.problems.back().message.find("1800 more problems"), std::string::npos)
      << r.problems.back().message;
}

// ---------------------------------------------------------------------------------- name

TEST(AnnotationsName, Pattern) {
  const std::vector<std::string> names = {"", "left leg", "ear!", "\xc3\xa9il",
                                          std::string(33, 'a')};
  for (const std::string& name : names) {
    json j = minimal();
    j["parts"][0]["name"] = name;
    EXPECT_TRUE(Only(parse(j), "parts[0].name", "not a valid name")) << name;
  }
  json j = minimal();
  j["parts"][0].erase("name");
  EXPECT_TRUE(Only(parse(j), "parts[0].name", "missing"));
}

TEST(AnnotationsName, Duplicate) {
  json j = creature();
  j["parts"][2]["name"] = "head";
  j["parts"][3]["mirror_of"] = "head";  // keep the twin valid: it now mirrors parts[1]
  const auto r = parse(j);
  EXPECT_TRUE(Only(r, "parts[2].name", "duplicate name \"head\" (also parts[1].name)"));
}

// ------------------------------------------------------------------------------- outline

TEST(AnnotationsOutline, PointCount) {
  json j = minimal();
  j["parts"][0]["outline"] = {{100, 100}, {200, 200}};
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "has 2 points; an outline needs 3 to 4096"));
  json circle = json::array();
  for (int i = 0; i < 4097; ++i) {
    const double t = 2 * std::numbers::pi * i / 4097;
    circle.push_back({512 + 300 * std::cos(t), 384 + 300 * std::sin(t)});
  }
  j["parts"][0]["outline"] = circle;
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "has 4097 points"));
  j["parts"][0].erase("outline");
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "missing"));
}

TEST(AnnotationsOutline, FigureEight) {
  json j = minimal();
  j["parts"][0]["outline"] = {{100, 100}, {300, 300}, {300, 100}, {100, 300}};
  EXPECT_TRUE(
      Only(parse(j), "parts[0].outline", "polygon intersects itself between points 0 and 2"));
}

TEST(AnnotationsOutline, TouchingVertexAndRepeatedPoint) {
  json j = minimal();
  // Point 3 (200, 100) lies on edge 0.
  j["parts"][0]["outline"] = {{100, 100}, {300, 100}, {300, 300}, {200, 100}, {100, 300}};
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "intersects itself between points 0 and 2"));
  j["parts"][0]["outline"] = {{100, 100}, {200, 200}, {300, 100},
                              {300, 300}, {200, 200}, {100, 300}};
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "intersects itself between points 1 and 4"));
  // The closing point repeated, which the contract forbids.
  j["parts"][0]["outline"] = {{100, 100}, {300, 100}, {300, 300}, {100, 100}};
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "intersects itself between points 0 and 3"));
}

TEST(AnnotationsOutline, TooSmallArea) {
  json j = minimal();
  j["parts"][0]["outline"] = rect(100, 100, 103, 105);  // 15 px^2
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "encloses 15 px^2; at least 16"));
  j["parts"][0]["outline"] = {{100, 100}, {200, 100}, {300, 100.001}};  // a sliver
  EXPECT_TRUE(Only(parse(j), "parts[0].outline", "encloses"));
}

TEST(AnnotationsOutline, PointsInsideImage) {
  json j = minimal();
  j["parts"][0]["outline"][2] = {1024.5, 500};
  EXPECT_TRUE(Only(parse(j), "parts[0].outline[2]", "(1024.5, 500) lies outside the 1024 x 768"));
  j = minimal();
  j["parts"][0]["outline"][1] = {500, -0.5};
  j["parts"][0]["outline"][2] = {500, 769};
  EXPECT_TRUE(Only(parse(j), "parts[0].outline[1]", "(2 points do)"));
  j = minimal();
  j["parts"][0]["outline"][2] = {1e300, 500};  // nothing else is said about this outline
  EXPECT_TRUE(Only(parse(j), "parts[0].outline[2]", "(1e+300, 500) lies outside"));
  j = minimal();
  j["parts"][0]["outline"] = rect(0, 0, 1024, 768);  // the whole image is fine
  EXPECT_TRUE(Ok(parse(j)));
}

// ------------------------------------------------------------------------------ symmetry

TEST(AnnotationsSymmetry, ExplicitPlane) {
  const std::tuple<json, std::string, std::string> cases[] = {
      {{{"direction", {0, 0}}, {"angle_deg", 10}}, "parts[0].symmetry.direction", "not be zero"},
      {{{"direction", json::array({1})}, {"angle_deg", 10}},
       "parts[0].symmetry.direction",
       "array of 1"},
      {{{"direction", "left"}, {"angle_deg", 10}}, "parts[0].symmetry.direction", "not string"},
      {{{"direction", {1, 0}}, {"angle_deg", 90.5}},
       "parts[0].symmetry.angle_deg",
       "must be 0 to 90, not 90.5"},
      {{{"direction", {1, 0}}, {"angle_deg", -1}}, "parts[0].symmetry.angle_deg", "not -1"},
      {{{"direction", {1, 0}}}, "parts[0].symmetry.angle_deg", "missing"},
      {{{"angle_deg", 3}}, "parts[0].symmetry.direction", "missing"},
  };
  for (const auto& [value, path, text] : cases) {
    json j = minimal();
    j["parts"][0]["symmetry"] = value;
    EXPECT_TRUE(Only(parse(j), path, text)) << value.dump();
  }
}

TEST(AnnotationsSymmetry, AutoNeedsLandmarks) {
  json j = minimal();
  j["parts"][0]["symmetry"] = "auto";
  EXPECT_TRUE(Only(parse(j), "parts[0].symmetry", "\"auto\" needs at least one landmark pair"));
  j["parts"][0]["landmarks"] = json::array();
  EXPECT_TRUE(Only(parse(j), "parts[0].symmetry", "needs at least one landmark pair"));
  j["parts"][0]["landmarks"] = {{{200, 300}, {300, 300}}};
  EXPECT_TRUE(Ok(parse(j)));
  j["parts"][0]["symmetry"] = "Auto";
  EXPECT_TRUE(Only(parse(j), "parts[0].symmetry", "or \"auto\", not \"Auto\""));
  j["parts"][0]["symmetry"] = 0;
  EXPECT_TRUE(Only(parse(j), "parts[0].symmetry", "not number"));
}

// ----------------------------------------------------------------------------- landmarks

TEST(AnnotationsLandmarks, PairsDistinctAndInside) {
  json j = minimal();
  j["parts"][0]["landmarks"] = {{{200, 300}, {300, 300}}, {{200, 300}, {200, 300}}};
  EXPECT_TRUE(Only(parse(j), "parts[0].landmarks[1]", "the two points of a pair must be distinct"));
  j["parts"][0]["landmarks"] = {{{200, 300}, {300, 300}}, {{50, 300}, {300, 300}}};
  EXPECT_TRUE(Only(parse(j), "parts[0].landmarks[1][0]", "landmark (50, 300) lies outside"));
  j["parts"][0]["landmarks"] = {{{100, 300}, {500, 500}}};  // on the boundary counts as inside
  EXPECT_TRUE(Ok(parse(j)));
  j["parts"][0]["landmarks"] = {{{200, 300}, {300, 300}, {250, 300}}};
  EXPECT_TRUE(Only(parse(j), "parts[0].landmarks[0]", "pair of points"));
  j["parts"][0]["landmarks"] = json::array({json::array({"a", "b"})});
  const auto r = parse(j);
  EXPECT_TRUE(Has(r, "parts[0].landmarks[0][0]", "must be a point"));
  EXPECT_TRUE(Has(r, "parts[0].landmarks[0][1]", "must be a point"));
  j["parts"][0]["landmarks"] = 5;
  EXPECT_TRUE(Only(parse(j), "parts[0].landmarks", "not number"));
}

// ------------------------------------------------------------------------------- midline

TEST(AnnotationsMidline, EndsOnOutlinePointsInside) {
  json j = minimal();                                                   // body [100,500]x[200,500]
  j["parts"][0]["midline"] = {{300, 201.5}, {300, 350}, {301, 501.9}};  // within 2 px
  EXPECT_TRUE(Ok(parse(j)));
  j["parts"][0]["midline"] = {{300, 250}, {300, 500}};
  EXPECT_TRUE(
      Only(parse(j), "parts[0].midline[0]", "first point (300, 250) must lie on the outline"));
  j["parts"][0]["midline"] = {{300, 200}, {300, 497}};
  EXPECT_TRUE(Only(parse(j), "parts[0].midline[1]", "last point (300, 497)"));
  j["parts"][0]["midline"] = {{300, 200}, {503, 350}, {300, 500}};
  EXPECT_TRUE(Only(parse(j), "parts[0].midline[1]", "lies outside the outline (by 3 px)"));
  j["parts"][0]["midline"] = {{300, 200}};
  EXPECT_TRUE(Only(parse(j), "parts[0].midline", "has 1 points; a midline needs at least 2"));
  j["parts"][0]["midline"] = {{300, 200}, {300, "500"}};
  EXPECT_TRUE(Only(parse(j), "parts[0].midline[1][1]", "must be a number"));
}

// ------------------------------------------------------------------- thickness and depth

TEST(AnnotationsNumbers, ThicknessAndDepthOffset) {
  json j = minimal();
  j["parts"][0]["thickness"] = 0.049;
  EXPECT_TRUE(Only(parse(j), "parts[0].thickness", "must be 0.05 to 20, not 0.049"));
  j["parts"][0]["thickness"] = 20.01;
  EXPECT_TRUE(Only(parse(j), "parts[0].thickness", "not 20.01"));
  j["parts"][0]["thickness"] = 3;  // integers are numbers too
  j["parts"][0]["depth_offset"] = -30;
  EXPECT_TRUE(Ok(parse(j)));
  std::string text = j.dump();
  text.replace(text.find("-30"), 3, "-1e400");
  EXPECT_TRUE(Only(parse_annotations(text), "parts[0].depth_offset", "finite"));
  j["parts"][0]["depth_offset"] = "deep";
  EXPECT_TRUE(Only(parse(j), "parts[0].depth_offset", "must be a number"));
  // At most the image's larger side (1024 x 768) in magnitude.
  j["parts"][0]["depth_offset"] = -1024;
  EXPECT_TRUE(Ok(parse(j)));
  j["parts"][0]["depth_offset"] = 1024.5;
  EXPECT_TRUE(Only(parse(j), "parts[0].depth_offset", "must be -1024 to 1024, not 1024.5"));
}

// ---------------------------------------------------------------------- attach_to, parents

TEST(AnnotationsAttach, UnknownSelfAndLater) {
  json j = creature();
  j["parts"][2]["attach_to"] = "bodyy";
  EXPECT_TRUE(Only(parse(j), "parts[2].attach_to", "no part is named \"bodyy\""));
  j["parts"][2]["attach_to"] = "leg_fl";
  EXPECT_TRUE(Only(parse(j), "parts[2].attach_to", "a part cannot attach to itself"));
  j["parts"][2]["attach_to"] = "tail";
  EXPECT_TRUE(Only(parse(j), "parts[2].attach_to",
                   "\"tail\" is a later part (parts[4]); only an earlier part can be named"));
  j = minimal();
  j["parts"][0]["attach_to"] = "body";
  EXPECT_TRUE(Only(parse(j), "parts[0].attach_to", "itself"));
}

TEST(AnnotationsAttach, ForwardReferenceCycleIsNamed) {
  json a = part("a", rect(450, 100, 650, 300));
  json b = part("b", rect(460, 120, 600, 250));
  a["attach_to"] = "b";
  b["attach_to"] = "a";
  const auto r = parse(doc({body(), a, b}));
  EXPECT_TRUE(Only(r, "parts[1].attach_to", "later part (parts[2])"));
  EXPECT_TRUE(Only(r, "parts[1].attach_to", "this closes a cycle: a -> b -> a"));
}

TEST(AnnotationsAttach, PartJoiningNothingIsAnError) {
  json ear = part("ear", rect(800, 50, 850, 100));
  EXPECT_TRUE(Only(parse(doc({body(), ear})), "parts[1]", "overlaps no earlier part"));
  // Touching along an edge is no overlap.
  json flush = part("flush", rect(500, 300, 600, 400));
  EXPECT_TRUE(Only(parse(doc({body(), flush})), "parts[1]", "overlaps no earlier part"));
}

// ------------------------------------------------------------------------------- mirror_of

TEST(AnnotationsMirror, UnknownLaterSelfRoot) {
  json j = creature();
  j["parts"][3]["mirror_of"] = "leg_rl";
  EXPECT_TRUE(Only(parse(j), "parts[3].mirror_of", "no part is named \"leg_rl\""));
  j["parts"][3]["mirror_of"] = "tail";
  EXPECT_TRUE(Only(parse(j), "parts[3].mirror_of", "later part (parts[4])"));
  j["parts"][3]["mirror_of"] = "leg_fr";
  EXPECT_TRUE(Only(parse(j), "parts[3].mirror_of", "cannot be its own twin"));
  j["parts"][3]["mirror_of"] = "body";
  EXPECT_TRUE(Only(parse(j), "parts[3].mirror_of", "\"body\" is the root part"));
}

TEST(AnnotationsMirror, DifferentAttachToIsAnError) {
  json j = creature();
  j["parts"][3]["attach_to"] = "head";
  EXPECT_TRUE(Only(parse(j), "parts[3].mirror_of",
                   "\"leg_fl\" attaches to \"body\" but this part attaches to \"head\""));
}

TEST(AnnotationsMirror, TwinOfPartJoinedByOverlap) {
  // ear_l joins the head by overlap; ear_r, drawn apart from everything, shares that parent.
  json head = part("head", rect(450, 100, 650, 300));
  json ear_l = part("ear_l", rect(600, 50, 640, 120));
  json ear_r = part("ear_r", rect(900, 50, 940, 120));
  ear_r["mirror_of"] = "ear_l";
  const auto r = parse(doc({body(), head, ear_l, ear_r}));
  ASSERT_TRUE(Ok(r));
  EXPECT_EQ(r.annotations->parts[2].parent, 1);
  EXPECT_EQ(r.annotations->parts[3].parent, 1);
  EXPECT_EQ(r.annotations->parts[3].twin, 2);
}

// ------------------------------------------------------------------------ writing, loading

void expect_same(const Annotations& a, const Annotations& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  ASSERT_EQ(a.parts.size(), b.parts.size());
  for (size_t i = 0; i < a.parts.size(); ++i) {
    const PartAnnotation& p = a.parts[i];
    const PartAnnotation& q = b.parts[i];
    EXPECT_EQ(p.name, q.name);
    EXPECT_EQ(p.outline, q.outline);
    EXPECT_EQ(p.symmetry.kind, q.symmetry.kind);
    EXPECT_EQ(p.symmetry.direction, q.symmetry.direction);
    EXPECT_EQ(p.symmetry.angle_deg, q.symmetry.angle_deg);
    ASSERT_EQ(p.landmarks.size(), q.landmarks.size());
    for (size_t k = 0; k < p.landmarks.size(); ++k) {
      EXPECT_EQ(p.landmarks[k].first, q.landmarks[k].first);
      EXPECT_EQ(p.landmarks[k].second, q.landmarks[k].second);
    }
    EXPECT_EQ(p.midline, q.midline);
    EXPECT_EQ(p.thickness, q.thickness);
    EXPECT_EQ(p.depth_offset, q.depth_offset);
    EXPECT_EQ(p.attach_to, q.attach_to);
    EXPECT_EQ(p.mirror_of, q.mirror_of);
    EXPECT_EQ(p.parent, q.parent);
    EXPECT_EQ(p.twin, q.twin);
  }
}

TEST(AnnotationsWrite, RoundTripIsExact) {
  json j = creature();
  j["parts"][1]["outline"][0] = {450.1234567890123, 100.00000000000001};  // full precision
  j["parts"][1]["depth_offset"] = 1e-310;                                 // subnormal
  const auto first = parse(j);
  ASSERT_TRUE(Ok(first));
  const std::string text = write_annotations(*first.annotations);
  const auto second = parse_annotations(text);
  ASSERT_TRUE(Ok(second)) << text;
  expect_same(*first.annotations, *second.annotations);
  EXPECT_EQ(write_annotations(*second.annotations), text);
  // Defaults are left out, extension keys are not carried.
  EXPECT_EQ(text.find("x-"), std::string::npos);
  const json written = json::parse(text);
  EXPECT_FALSE(written["parts"][0].contains("thickness"));
  EXPECT_FALSE(written["parts"][0].contains("symmetry"));
  EXPECT_EQ(written["parts"][4]["symmetry"], "auto");
  EXPECT_EQ(written["parts"][3]["mirror_of"], "leg_fl");
}

TEST(AnnotationsLoad, FilesAndFailures) {
  const std::filesystem::path dir =
      std::filesystem::path(CS_BINARY_DIR) / "test_tmp" / "annotations_test";
  std::filesystem::create_directories(dir);
  const auto good = dir / "good.json";
  { std::ofstream(good) << creature().dump(2); }
  const auto r = load_annotations(good);
  ASSERT_TRUE(Ok(r));
  EXPECT_EQ(r.annotations->parts.size(), 5u);

  const auto missing = load_annotations(dir / "missing.json");
  ASSERT_EQ(missing.problems.size(), 1u);
  EXPECT_EQ(missing.problems[0].path, "");
  EXPECT_NE(missing.problems[0].message.find("cannot read"), std::string::npos);
  EXPECT_FALSE(missing.annotations);

  const auto directory = load_annotations(dir);
  EXPECT_TRUE(Only(directory, "", "is a directory"));

  const auto big = dir / "big.json";
  {
    std::ofstream out(big, std::ios::binary);
    const std::string chunk(1 << 20, ' ');
    for (int i = 0; i < 65; ++i) out << chunk;
  }
  EXPECT_TRUE(Only(load_annotations(big), "", "larger than 64 MiB"));
  std::filesystem::remove_all(dir);
}

TEST(AnnotationsFormat, ProblemLines) {
  EXPECT_EQ(
      format_problem("annotations.json",
                     {"parts[2].outline", "polygon intersects itself between points 14 and 15"}),
      "annotations.json: parts[2].outline: polygon intersects itself between points 14 and 15");
  EXPECT_EQ(format_problem("a.json", {"", "not valid JSON: x"}), "a.json: not valid JSON: x");
  EXPECT_EQ(format_problem("a.json", {"p", "two\nlines"}), "a.json: p: two lines");
}

}  // namespace
}  // namespace cs

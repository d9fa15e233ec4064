// Internals of the "egl" DiscVoter (render/disc_voting_egl.h), shared by its sources: the sizes of
// one vote's tiles, the tile cache (which source disc's intermediate image lies in which tile of
// the tile image, and the rounds of votes whose tiles are resident together) and the face-map
// atlas (pass 2's target geometry). Both are CPU bookkeeping; the GL work stays in
// disc_voting_egl.cpp.
#pragma once

#include "pipeline/texture/disc_voting.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace cs::render::egl_voting {

// Distance from the origin to the triangle a, b, c (0 when it holds the origin).
float distance_to_origin(const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                         const Eigen::Vector2f& c);

// One vote's intermediate images: square tiles of `tile` pixels of size h (local units), pixel
// edge 0 at local `origin`, laid out tiles_x to a row of the tile image (side_limit texels wide,
// at most `capacity` tiles).
struct TileLayout {
  float h = 0;       // 1 / texels_per_unit
  float radius = 0;  // the scale's disc radius (the largest target disc's)
  float reach = 0;   // the CPU writes intermediate pixels this far out
  float origin = 0;
  int tile = 0, side_limit = 0, tiles_x = 0;
  size_t capacity = 0;
};

// Pass 2's instances: a rectangle of roi texels holding a cluster of one target disc's faces,
// and where its face map lies in the map image.
struct TargetRect {
  std::int32_t roi[4];  // x, y, width, height
  std::int32_t map[2];
  std::int32_t slot;
};
// A target disc's rectangles in the pass-2 instance buffer.
struct TargetRange {
  int slot = 0;
  std::uint32_t first = 0, count = 0;
};
// A run of votes whose tiles are resident together: its new tiles are drawn, then its votes.
struct Round {
  size_t votes_begin = 0, votes_end = 0;
  std::vector<std::pair<const GeodesicDisc*, int>> new_tiles;  // source disc, slot
};

// A vote's rounds and, per vote, its tile's first pixel and rotation (4 floats).
struct TilePlan {
  std::vector<Round> rounds;
  std::vector<float> vote_data;  // per vote: tile x, tile y, cos(alpha), sin(alpha)
  size_t kept_slots = 0;         // tiles kept from earlier votes
  size_t most_slots = 0;         // slots in use at most (the tile image holds as many)
  size_t new_tiles = 0;          // intermediate images to draw
};

// Intermediate images kept in the tile image: a slot per source disc (slot s at tile
// (s % tiles_x, s / tiles_x)).
class TileCache {
 public:
  // Forgets every tile (the tile image's pixels stay; the layout and vote count too).
  void drop();
  // Rounds: runs of votes whose source discs' tiles fit the tile image together. A vote whose
  // source disc has no tile gets a free slot, or else the slot of a tile that no vote of this
  // call has read so far, or else a new slot (the image grows); when the image is full the cache
  // starts again after the votes so far. `allocated`: the slots the tile image holds now.
  TilePlan plan_rounds(const VotingProblem& problem, const TileLayout& layout, size_t allocated);

 private:
  std::unordered_map<const GeodesicDisc*, int> tile_slot_;
  std::vector<const GeodesicDisc*> slot_owner_;  // per slot
  std::vector<std::uint64_t> slot_used_;         // per slot: the last vote that read it
  std::uint64_t vote_serial_ = 0;
  size_t clock_hand_ = 0;  // where the search for a slot to recycle goes on
  int tile_layout_ = 0;    // tile side the slots are laid out for
};

// The face map and its records, built when target discs are added, to upload once.
struct FaceMapImage {
  std::vector<std::int32_t> map;  // width x height: per texel its face record, or -1
  std::vector<float> records;     // per face record: GPC, roi texel of corner 0, d GPC / dx, dy
  int width = 0, height = 0;
};

// Pass 2's geometry, for every target disc seen under the key: per target disc its target faces
// within the radius (faces wholly beyond it vote on no texel), clustered into rectangles of roi
// texels; a face map per rectangle (the face record whose triangle holds each texel centre, or
// -1) packed in shelves into one integer image; per face record the affine map from roi texels
// to the GPC.
class FaceMapAtlas {
 public:
  void clear();
  // Adds the problem's target discs not seen yet and, when there are any, rebuilds every
  // rectangle into `image` (left empty otherwise). False (with `why`) when a disc or the map
  // outgrows max_texture_size.
  bool add(const VotingProblem& problem, float radius, int max_texture_size, FaceMapImage& image,
           std::string& why);

  const TargetRange& range(const GeodesicDisc* target) const { return target_range_.at(target); }
  const std::vector<TargetRect>& rects() const { return rect_data_; }
  bool uploaded() const { return uploaded_; }
  void set_uploaded() { uploaded_ = true; }

 private:
  std::unordered_map<const GeodesicDisc*, TargetRange> target_range_;
  std::vector<const GeodesicDisc*> target_discs_;  // per slot
  std::vector<TargetRect> rect_data_;
  bool uploaded_ = false;
};

}  // namespace cs::render::egl_voting

// The "egl" voter's tile cache (which tile holds which source disc's intermediate image,
// disc_voting_egl_internal.h).
#include "render/internal/disc_voting_egl.h"

#include <algorithm>
#include <cmath>

namespace cs::render::egl_voting {

void TileCache::drop() {
  tile_slot_.clear();
  slot_owner_.clear();
  slot_used_.clear();
  clock_hand_ = 0;
}

TilePlan TileCache::plan_rounds(const VotingProblem& problem, const TileLayout& layout,
                                size_t allocated) {
  if (tile_layout_ != layout.tile) {  // another scale's layout: nothing to keep
    drop();
    tile_layout_ = layout.tile;
  }
  const int tile = layout.tile, tiles_x = layout.tiles_x;
  const std::uint64_t serial = ++vote_serial_;
  TilePlan plan;
  plan.kept_slots = slot_owner_.size();
  plan.most_slots = plan.kept_slots;
  plan.rounds.resize(1);
  plan.vote_data.assign(std::max<size_t>(problem.discs.size(), 1) * 4, 0.0f);
  for (size_t i = 0; i < problem.discs.size(); ++i) {
    const VoteDisc& vd = problem.discs[i];
    auto it = tile_slot_.find(vd.source);
    if (it == tile_slot_.end()) {
      int slot = -1;
      if (slot_owner_.size() >= allocated) {  // recycle a tile this call has not read
        for (size_t step = 0; step < slot_owner_.size() && slot < 0; ++step) {
          const size_t k = clock_hand_;
          clock_hand_ = (clock_hand_ + 1) % slot_owner_.size();
          if (slot_used_[k] < serial) slot = static_cast<int>(k);
        }
        if (slot >= 0) tile_slot_.erase(slot_owner_[static_cast<size_t>(slot)]);
      }
      if (slot < 0 && slot_owner_.size() == layout.capacity) {  // full: a new round, anew
        plan.rounds.back().votes_end = i;
        plan.rounds.push_back({i, i, {}});
        drop();
      }
      if (slot < 0) {
        slot = static_cast<int>(slot_owner_.size());
        slot_owner_.push_back(vd.source);
        slot_used_.push_back(serial);
      }
      slot_owner_[static_cast<size_t>(slot)] = vd.source;
      it = tile_slot_.emplace(vd.source, slot).first;
      plan.rounds.back().new_tiles.emplace_back(vd.source, slot);
      ++plan.new_tiles;
      plan.most_slots = std::max(plan.most_slots, slot_owner_.size());
    }
    slot_used_[static_cast<size_t>(it->second)] = serial;
    plan.vote_data[4 * i + 0] = static_cast<float>((it->second % tiles_x) * tile);
    plan.vote_data[4 * i + 1] = static_cast<float>((it->second / tiles_x) * tile);
    plan.vote_data[4 * i + 2] = std::cos(vd.rotation);
    plan.vote_data[4 * i + 3] = std::sin(vd.rotation);
  }
  plan.rounds.back().votes_end = problem.discs.size();
  return plan;
}

}  // namespace cs::render::egl_voting

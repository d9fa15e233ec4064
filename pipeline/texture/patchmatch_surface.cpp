#include "pipeline/texture/patchmatch_surface.h"

#include "pipeline/texture/parallel_ranges.h"

#include <deque>
#include <limits>

namespace cs {

double NearestNeighbourField::energy() const {
  double e = 0;
  for (float d : distance) e += d;
  return e;
}

namespace {

// Tries source disc s for target disc t; keeps it when better.
void try_match(const DiscFeatureSet& discs, NearestNeighbourField& nnf, int t, int s) {
  if (s < 0 || s == nnf.source[t]) return;
  // Rotation-invariant lower bound first: most random and propagated candidates end here.
  const size_t ring = static_cast<size_t>(discs.ring_stride());
  if (discs.target_all_valid[t] &&
      disc_distance_lower_bound(discs.source_ring_sums.data() + s * ring,
                                discs.target_ring_sums.data() + t * ring,
                                discs.sampling.radii) >= nnf.distance[t])
    return;
  const size_t stride = static_cast<size_t>(discs.stride());
  int rotation = 0;
  const float d = disc_distance_weighted(
      discs.source_features.data() + s * stride, discs.target_features.data() + t * stride,
      discs.target_weight.data() + static_cast<size_t>(t) * discs.samples(), discs.sampling,
      nnf.distance[t], &rotation);
  if (d < nnf.distance[t]) {
    nnf.distance[t] = d;
    nnf.source[t] = s;
    nnf.rotation[t] = rotation;
  }
}

}  // namespace

void initialise_nnf(const DiscFeatureSet& discs, NearestNeighbourField& nnf, std::mt19937& rng) {
  const int nt = static_cast<int>(discs.target.size()), ns = static_cast<int>(discs.source.size());
  nnf.source.resize(static_cast<size_t>(nt), -1);
  nnf.rotation.resize(static_cast<size_t>(nt), 0);
  nnf.distance.resize(static_cast<size_t>(nt), std::numeric_limits<float>::infinity());
  if (ns == 0) return;
  std::uniform_int_distribution<int> pick(0, ns - 1);
  for (int t = 0; t < nt; ++t)
    if (nnf.source[t] < 0 || nnf.source[t] >= ns) nnf.source[t] = pick(rng);
  update_nnf_distances(discs, nnf);
}

void update_nnf_distances(const DiscFeatureSet& discs, NearestNeighbourField& nnf, int threads) {
  const size_t stride = static_cast<size_t>(discs.stride());
  parallel_ranges(static_cast<int>(discs.target.size()), threads, 64, [&](int begin, int end, int) {
    for (size_t t = static_cast<size_t>(begin); t < static_cast<size_t>(end); ++t) {
      const int s = nnf.source[t];
      if (s < 0) continue;
      nnf.distance[t] = disc_distance_weighted(
          discs.source_features.data() + s * stride, discs.target_features.data() + t * stride,
          discs.target_weight.data() + t * discs.samples(), discs.sampling,
          std::numeric_limits<float>::infinity(), &nnf.rotation[t]);
    }
  });
}

void patchmatch_surface(const DiscFeatureSet& discs,
                        const std::vector<std::vector<int>>& vertex_neighbors,
                        NearestNeighbourField& nnf, std::mt19937& rng,
                        const PatchMatchOptions& options) {
  const int nt = static_cast<int>(discs.target.size()), ns = static_cast<int>(discs.source.size());
  if (nt == 0 || ns == 0) return;
  std::uniform_int_distribution<int> pick_source(0, ns - 1);
  std::vector<char> visited(static_cast<size_t>(nt), 0), done(static_cast<size_t>(nt), 0);
  std::uniform_int_distribution<int> pick_target(0, nt - 1);
  int remaining = nt;
  int next_unvisited = 0;
  bool first_seed = true;
  while (remaining > 0) {
    // Seed: random for the first component, then the next unvisited target disc.
    int seed = first_seed ? pick_target(rng) : -1;
    first_seed = false;
    if (seed < 0) {
      while (visited[next_unvisited]) ++next_unvisited;
      seed = next_unvisited;
    }
    std::deque<int> queue{seed};
    visited[seed] = 1;
    --remaining;
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop_front();
      const int v = discs.target[t];
      done[t] = 1;
      for (int w : vertex_neighbors[v]) {
        const int a = discs.target_of_vertex[w];
        if (a < 0) continue;
        if (done[a] && a != t) {
          // Traversed neighbour: its match, that match's ring, and random picks.
          const int q = nnf.source[a];
          try_match(discs, nnf, t, q);
          if (options.try_match_neighbours && q >= 0)
            for (int qn : vertex_neighbors[discs.source[q]])
              try_match(discs, nnf, t, discs.source_of_vertex[qn]);
          for (int r = 0; r < options.random_candidates; ++r)
            try_match(discs, nnf, t, pick_source(rng));
        }
      }
      if (nnf.source[t] >= 0 && options.try_match_neighbours) {
        const int q = nnf.source[t];
        for (int qn : vertex_neighbors[discs.source[q]])
          try_match(discs, nnf, t, discs.source_of_vertex[qn]);
      }
      try_match(discs, nnf, t, pick_source(rng));
      for (int w : vertex_neighbors[v]) {
        const int a = discs.target_of_vertex[w];
        if (a >= 0 && !visited[a]) {
          visited[a] = 1;
          --remaining;
          queue.push_back(a);
        }
      }
    }
  }
}

}  // namespace cs

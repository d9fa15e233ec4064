// PatchMatch on the surface (paper Algorithm 1, after Chen et al. 2012): for every target disc,
// the source disc with the least rotation-invariant distance, found by propagation in breadth-
// first order from a random seed disc plus random search.
#pragma once

#include "pipeline/texture/disc_features.h"

#include <cstdint>
#include <random>
#include <vector>

namespace cs {

// Features of the source and target sets at one radius, flat and contiguous (disc after disc).
struct DiscFeatureSet {
  DiscSampling sampling;
  std::vector<int> source;                     // centre vertex per source disc
  std::vector<float> source_features;          // source.size() x stride()
  std::vector<float> source_ring_sums;         // source.size() x ring_stride() (disc_ring_sums)
  std::vector<int> target;                     // centre vertex per target disc
  std::vector<float> target_features;          // target.size() x stride()
  std::vector<float> target_ring_sums;         // target.size() x ring_stride()
  std::vector<float> target_weight;            // target.size() x n*m: 1 if the sample is on the
                                               // surface, else 0
  std::vector<std::uint8_t> target_all_valid;  // target.size(): every sample on the surface
  std::vector<int> source_of_vertex;           // #V: index into `source` or -1
  std::vector<int> target_of_vertex;           // #V: index into `target` or -1
  int samples() const { return sampling.angles * sampling.radii; }
  int stride() const { return samples() * kDiscChannels; }
  int ring_stride() const { return sampling.radii * kDiscChannels; }
};

// NNF: per target disc, its source disc (index into `source`), best rotation l and distance.
struct NearestNeighbourField {
  std::vector<int> source;
  std::vector<int> rotation;
  std::vector<float> distance;
  double energy() const;
};

struct PatchMatchOptions {
  int random_candidates = 1;         // uniform picks from the source set per propagation step
  bool try_match_neighbours = true;  // also the 1-ring of a neighbour's match (Chen et al.)
};

// Random matches for target discs whose match is -1 or out of range; distances computed.
void initialise_nnf(const DiscFeatureSet& discs, NearestNeighbourField& nnf, std::mt19937& rng);

// One pass of Algorithm 1's inner loop (improves nnf in place).
void patchmatch_surface(const DiscFeatureSet& discs,
                        const std::vector<std::vector<int>>& vertex_neighbors,
                        NearestNeighbourField& nnf, std::mt19937& rng,
                        const PatchMatchOptions& options = {});

// Recomputes every distance (and best rotation) for the current matches, after the target
// features changed. Per target disc, so the result does not depend on `threads`.
void update_nnf_distances(const DiscFeatureSet& discs, NearestNeighbourField& nnf, int threads = 1);

}  // namespace cs

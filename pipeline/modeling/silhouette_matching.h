// Paper 4.2.1: one-to-one, order-preserving matching of outline points to silhouette vertices
// with a hidden Markov model solved by Viterbi, after Kraevoy, Sheffer and van de Panne 2009
// ("Modeling from contour drawings").
//
// Hidden states are mesh vertices on or next to the silhouette (the edges between front- and
// back-facing triangles, view direction -Z); observations are the outline samples in order.
// Emission cost: squared projected distance to the sample (in units of sigma) plus disagreement
// between the projected vertex normal and the outline's outward normal. Transition cost: mismatch
// between the projected spacing of consecutive states and the spacing of the samples; a
// transition must move strictly forward along the outline, which makes the match one-to-one and
// order-preserving.
//
// In: mesh in the drawing frame, outline samples as a counter-clockwise closed polygon (X, Y).
// Out: for every sample k the matched vertex, or an error when no consistent match exists.
#pragma once

#include "pipeline/core/mesh.h"

#include <string>
#include <vector>

namespace cs {

struct SilhouetteMatchingOptions {
  int band_rings = 1;           // candidate vertices: silhouette vertices plus this many rings
  double sigma = 0.0;           // distance scale in pixels (0: mean edge length)
  double normal_weight = 2.0;   // weight of the normal-disagreement term
  double spacing_weight = 1.0;  // weight of the spacing term
  double window = 4.0;       // candidates of a sample lie within window * sigma along the outline
  int start_candidates = 4;  // states tried for the first sample (the loop is cyclic)
};

struct SilhouetteMatch {
  std::vector<int> vertices;  // vertices[k] is matched to samples[k]
  double cost = 0.0;
  std::string error;
  bool ok() const { return error.empty(); }
};

// `neighbors`, when given, is the mesh's vertex adjacency (saves recomputing it).
SilhouetteMatch match_outline_to_silhouette(
    const TriMesh& mesh, const std::vector<Eigen::Vector2d>& samples,
    const SilhouetteMatchingOptions& options = {},
    const std::vector<std::vector<int>>* neighbors = nullptr);

// Vertices incident to silhouette edges (view direction -Z).
std::vector<int> silhouette_vertices(const TriMesh& mesh);

}  // namespace cs

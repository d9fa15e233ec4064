// Watertightness and validity measures of a triangle mesh (what report.json states).
//
// In: a triangle mesh (any frame). Out: closed (every edge has exactly two faces), manifold
// (closed edges and a single fan of faces around every vertex), the number of pairs of
// intersecting non-adjacent faces (CGAL Polygon Mesh Processing), connected components and the
// enclosed signed volume (positive for outward orientation).
#pragma once

#include "pipeline/core/mesh.h"

namespace cs {

struct MeshChecks {
  int vertices = 0;
  int faces = 0;
  bool closed = false;
  bool manifold = false;
  bool consistently_oriented = false;
  long long self_intersections = 0;
  int components = 0;
  double volume = 0.0;
};

struct MeshCheckOptions {
  bool count_self_intersections = true;
};

MeshChecks check_mesh(const TriMesh& mesh, const MeshCheckOptions& options = {});

// Closed, manifold, without self-intersections and enclosing a positive volume (one part).
bool is_valid_solid(const MeshChecks& checks);
// A valid solid that is also consistently oriented and one piece (the joined creature).
bool is_one_clean_solid(const MeshChecks& checks);

}  // namespace cs

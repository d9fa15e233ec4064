#include "pipeline/modeling/symmetric_mesh.h"

namespace cs {

SymmetricPartMesh make_symmetric_mesh(const OutlineTriangulation& tri) {
  SymmetricPartMesh out;
  const int n = static_cast<int>(tri.V.rows());
  std::vector<int> remap(static_cast<size_t>(n), -1);
  int next = 0;
  for (int b : tri.boundary) remap[static_cast<size_t>(b)] = next++;
  out.num_seam = next;
  for (int i = 0; i < n; ++i)
    if (remap[static_cast<size_t>(i)] < 0) remap[static_cast<size_t>(i)] = next++;
  out.num_side = n - out.num_seam;

  out.domain.resize(n, 2);
  for (int i = 0; i < n; ++i) out.domain.row(remap[static_cast<size_t>(i)]) = tri.V.row(i);

  const int nv = out.num_vertices();
  out.mirror.resize(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    if (out.is_seam(v))
      out.mirror[static_cast<size_t>(v)] = v;
    else if (out.is_front(v))
      out.mirror[static_cast<size_t>(v)] = v + out.num_side;
    else
      out.mirror[static_cast<size_t>(v)] = v - out.num_side;
  }

  const Eigen::Index nf = tri.F.rows();
  out.F.resize(2 * nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    Eigen::Vector3i front;
    for (int k = 0; k < 3; ++k) front[k] = remap[static_cast<size_t>(tri.F(f, k))];
    out.F.row(f) = front.transpose();
    // Back copy: mirrored vertices, reversed winding so that it faces outward (-Z at angle 0).
    Eigen::Vector3i back;
    for (int k = 0; k < 3; ++k) back[k] = out.mirror[static_cast<size_t>(front[k])];
    out.F.row(nf + f) << back[0], back[2], back[1];
  }
  out.neighbors = vertex_neighbors(out.F, nv);
  return out;
}

}  // namespace cs

#include "tests/pipeline/texture/texture_test_parts.h"

#include <Eigen/Geometry>

#include <cmath>

namespace cs::testing {

SpherePart sphere_part(const Eigen::Vector3d& centre, double radius, double angle_deg, int rings,
                       int segments, double silhouette_band) {
  SpherePart part;
  part.centre = centre;
  part.radius = radius;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(angle_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  // Vertex 0 north pole (+local z), 1 south pole, then ring i = 1..rings-1, segment j.
  const int n = 2 + (rings - 1) * segments;
  auto ring_vertex = [&](int i, int j) { return 2 + (i - 1) * segments + (j % segments); };
  Eigen::MatrixX3d local(n, 3);
  local.row(0) = Eigen::RowVector3d(0, 0, 1);
  local.row(1) = Eigen::RowVector3d(0, 0, -1);
  part.mirror.assign(static_cast<size_t>(n), 0);
  part.mirror[0] = 1;
  part.mirror[1] = 0;
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = M_PI * i / rings, phi = 2 * M_PI * j / segments;
      local.row(ring_vertex(i, j)) = Eigen::RowVector3d(
          std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      part.mirror[static_cast<size_t>(ring_vertex(i, j))] = ring_vertex(rings - i, j);
    }
  part.mesh.V = (radius * local * R.transpose()).rowwise() + centre.transpose();
  std::vector<Eigen::Vector3i> faces;
  for (int j = 0; j < segments; ++j) {
    faces.emplace_back(0, ring_vertex(1, j), ring_vertex(1, j + 1));
    faces.emplace_back(1, ring_vertex(rings - 1, j + 1), ring_vertex(rings - 1, j));
    for (int i = 1; i + 1 < rings; ++i) {
      const int a = ring_vertex(i, j), b = ring_vertex(i + 1, j), c = ring_vertex(i + 1, j + 1),
                d = ring_vertex(i, j + 1);
      // The diagonal flips on the far half, so that the connectivity mirrors exactly.
      if (2 * i < rings) {
        faces.emplace_back(a, b, c);
        faces.emplace_back(a, c, d);
      } else {
        faces.emplace_back(a, b, d);
        faces.emplace_back(b, c, d);
      }
    }
  }
  part.mesh.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    Eigen::Vector3i t = faces[f];
    const Eigen::Vector3d p0 = local.row(t[0]), p1 = local.row(t[1]), p2 = local.row(t[2]);
    if ((p1 - p0).cross(p2 - p0).dot(p0 + p1 + p2) < 0) std::swap(t[1], t[2]);  // outward
    part.mesh.F.row(static_cast<int>(f)) = t.transpose();
  }
  part.plane.normal = R * Eigen::Vector3d::UnitZ();
  part.plane.offset = -part.plane.normal.dot(centre);
  for (int v = 0; v < n; ++v)
    if (std::abs(part.mesh.V(v, 2) - centre.z()) < silhouette_band * radius)
      part.constraints.push_back({v, part.mesh.V.row(v).head<2>().transpose()});
  return part;
}

TriMesh concatenate(const std::vector<const TriMesh*>& meshes) {
  TriMesh out;
  int nv = 0, nf = 0;
  for (const auto* m : meshes) {
    nv += static_cast<int>(m->V.rows());
    nf += static_cast<int>(m->F.rows());
  }
  out.V.resize(nv, 3);
  out.F.resize(nf, 3);
  int v0 = 0, f0 = 0;
  for (const auto* m : meshes) {
    out.V.middleRows(v0, m->V.rows()) = m->V;
    out.F.middleRows(f0, m->F.rows()) = m->F.array() + v0;
    v0 += static_cast<int>(m->V.rows());
    f0 += static_cast<int>(m->F.rows());
  }
  return out;
}

}  // namespace cs::testing

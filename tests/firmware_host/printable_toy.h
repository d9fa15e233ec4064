// A textured mesh in the drawing frame (pixels, Y up, Z toward the viewer) as `creatureshop
// build` writes the printable toy, creature_print.obj (shared/contracts/cli.md): printer
// millimetres, (x, y, z) = s (X, -Z, Y) + t, `height_mm` high, lowest point on z = 0, its
// x-y bounding box centred on `centre` (the plate's middle by default). For the kiosk tests'
// stand-in builds, which copy a generated toy instead of building one.
#pragma once

#include <Eigen/Core>

#include "pipeline/core/textured_mesh.h"

namespace cs::testing {

inline TexturedMesh toy_on_the_plate(TexturedMesh toy, double height_mm,
                                     const Eigen::Vector2d& centre = {125, 105}) {
  const Eigen::MatrixX3d& V = toy.mesh.V;
  const double s = height_mm / (V.col(1).maxCoeff() - V.col(1).minCoeff());
  Eigen::MatrixX3d P(V.rows(), 3);
  P.col(0) = s * V.col(0);
  P.col(1) = -s * V.col(2);
  P.col(2) = s * V.col(1);
  const Eigen::RowVector3d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  P.col(0).array() += centre.x() - 0.5 * (lo.x() + hi.x());
  P.col(1).array() += centre.y() - 0.5 * (lo.y() + hi.y());
  P.col(2).array() -= lo.z();
  toy.mesh.V = P;
  return toy;
}

}  // namespace cs::testing

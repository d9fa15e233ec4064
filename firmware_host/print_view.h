// The printable toy (creature_print.obj: printer millimetres, x right and y back on the plate,
// z up from it) as the kiosk shows it: in the view frame of the drawing (X right, Y up, Z toward
// the viewer) that the preview screen's mesh view and the filament preview's camera expect. The
// printer frame of shared/contracts/cli.md is (x, y, z) = (X, -Z, Y), so the view frame is
// (X, Y, Z) = (x, z, -y): a proper rotation, faces stay outward CCW, the toy stands upright with
// its front (the plate's -y) toward the viewer. Units stay millimetres; both views frame the
// mesh by its bounding box.
#pragma once

#include <Eigen/Core>

namespace cs::kiosk {

// #V x 3 printer-frame positions -> #V x 3 view-frame positions.
inline Eigen::MatrixX3d printer_to_view_frame(const Eigen::MatrixX3d& printer) {
  Eigen::MatrixX3d view(printer.rows(), 3);
  view.col(0) = printer.col(0);
  view.col(1) = printer.col(2);
  view.col(2) = -printer.col(1);
  return view;
}

}  // namespace cs::kiosk

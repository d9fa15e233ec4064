// The plinth of a toy that cannot stand alone (issue #15): a flat oval under its feet, the
// smallest that gives the whole the wanted tipping angle, joined to the feet exactly (its top is
// the oval less the feet's cross-sections, sharing their rim edges), so the union is closed
// without a boolean operation.
//
// Frame: printer millimetres, z up. In: the toy cut flat (FlatBase without caps) and already
// raised so that its rim lies on z = thickness_mm. Out: the plinth's size, and the toy with it.
#pragma once

#include "pipeline/print/flat_base.h"
#include "pipeline/print/stability.h"

#include <Eigen/Core>

#include <string>

namespace cs {

struct PlinthOptions {
  double thickness_mm = 3.0;
  double margin_mm = 2.0;         // room round the feet on the plinth's top
  double min_tipping_deg = 10.5;  // the goal is 10; the half degree covers the oval's facets
  int segments = 96;              // the oval's polygon
  int top_uv = 0, side_uv = 0;    // uv rows of the plinth's two colours
};

struct Plinth {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Matrix2d axes = Eigen::Matrix2d::Identity();  // unit axes as columns
  double a = 0, b = 0;                                 // semi-axes, mm
  double tipping_angle_deg = -90;                      // of the toy on the plinth
  double area_mm2 = 0;                                 // its bottom, on the plate
};

// Mass of the toy, open at its rim, with the cut closed virtually at z = level.
SolidMass cut_solid_mass(const TriMesh& toy, double level);

Plinth size_plinth(const FlatBase& raised, const PlinthOptions& options = {});

// Adds the plinth's faces (face_part -2) to `raised`; returns an error or "".
std::string join_plinth(FlatBase& raised, const Plinth& plinth, const PlinthOptions& options = {});

}  // namespace cs

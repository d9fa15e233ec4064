#include "pipeline/print/mmu_painting.h"

#include <algorithm>
#include <functional>
#include <memory>

namespace cs {
namespace {

void push_leaf(int state, std::vector<int>* nibbles) {
  if (state < 3) {
    nibbles->push_back(state << 2);
  } else {
    nibbles->push_back(0b1100);
    nibbles->push_back(state - 3);
  }
}

std::string to_code(const std::vector<int>& nibbles) {
  static const char* kHex = "0123456789ABCDEF";
  std::string s(nibbles.size(), '0');
  for (std::size_t i = 0; i < nibbles.size(); ++i) s[nibbles.size() - 1 - i] = kHex[nibbles[i]];
  return s;
}

// Children corners of a 4-way split, in PrusaSlicer's order.
std::array<Eigen::Matrix3d, 4> split(const Eigen::Matrix3d& t) {
  const Eigen::RowVector3d v0 = t.row(0), v1 = t.row(1), v2 = t.row(2);
  const Eigen::RowVector3d m01 = (v0 + v1) / 2, m12 = (v1 + v2) / 2, m20 = (v2 + v0) / 2;
  std::array<Eigen::Matrix3d, 4> c;
  c[0] << v0, m01, m20;
  c[1] << m01, v1, m12;
  c[2] << m12, v2, m20;
  c[3] << m01, m12, m20;
  return c;
}

struct Painter {
  const TexturedMesh& mesh;
  const cv::Mat& lab;
  const std::vector<Eigen::Vector3d>& palette;
  const MmuPaintingOptions& options;
  int face = 0;
  std::vector<int> allowed;  // filament indices this face may take
  int leaves = 0;

  int classify(const Eigen::RowVector3d& b) const {
    const Eigen::Vector3d c = sample_face_lab(mesh, lab, face, b(1), b(2));
    int best = allowed.front();
    double best_d = 1e300;
    for (int k : allowed)
      if ((c - palette[k]).squaredNorm() < best_d) {
        best_d = (c - palette[k]).squaredNorm();
        best = k;
      }
    return best;
  }

  double longest_edge_mm(const Eigen::Matrix3d& t) const {
    Eigen::Matrix3d p;  // corners in mesh units
    for (int i = 0; i < 3; ++i) {
      p.row(i).setZero();
      for (int j = 0; j < 3; ++j) p.row(i) += t(i, j) * mesh.mesh.V.row(mesh.mesh.F(face, j));
    }
    return std::max({(p.row(0) - p.row(1)).norm(), (p.row(1) - p.row(2)).norm(),
                     (p.row(2) - p.row(0)).norm()}) *
           options.mm_per_unit;
  }

  // Returns the filament if the whole triangle is one, else -1 with `nibbles` holding its tree.
  int paint(const Eigen::Matrix3d& t, int depth, std::vector<int>* nibbles) {
    const Eigen::RowVector3d centroid = t.colwise().mean();
    const int at_centre = classify(centroid);
    bool uniform = true;
    for (int i = 0; i < 3 && uniform; ++i)
      uniform = classify(0.8 * t.row(i) + 0.2 * centroid) == at_centre;
    for (int i = 0; i < 3 && uniform; ++i)
      uniform = classify((t.row(i) + t.row((i + 1) % 3)) / 2 * 0.8 + 0.2 * centroid) == at_centre;
    if (uniform || depth >= options.max_depth ||
        longest_edge_mm(t) / 2 < options.min_subtriangle_edge_mm)
      return at_centre;
    const auto children = split(t);
    std::array<int, 4> kinds;
    std::array<std::vector<int>, 4> trees;
    for (int c = 0; c < 4; ++c) kinds[c] = paint(children[c], depth + 1, &trees[c]);
    if (kinds[0] >= 0 &&
        std::all_of(kinds.begin(), kinds.end(), [&](int k) { return k == kinds[0]; }))
      return kinds[0];  // the samples disagreed but every part came out the same
    nibbles->push_back(0b0011);
    for (int c = 3; c >= 0; --c) {
      if (kinds[c] >= 0) {
        push_leaf(kinds[c] + 1, nibbles);
        ++leaves;
      } else {
        nibbles->insert(nibbles->end(), trees[c].begin(), trees[c].end());
      }
    }
    return -1;
  }
};

}  // namespace

std::string mmu_leaf_code(int state) {
  std::vector<int> nibbles;
  push_leaf(state, &nibbles);
  return to_code(nibbles);
}

MmuPainting paint_filaments(const TexturedMesh& mesh, const std::vector<Filament>& filaments,
                            const FilamentQuantisation& quantisation,
                            const MmuPaintingOptions& options) {
  MmuPainting out;
  const int nf = mesh.num_faces();
  if (static_cast<int>(quantisation.face_filament.size()) != nf) return out;
  std::vector<Eigen::Vector3d> palette;
  for (const Filament& f : filaments) palette.push_back(srgb_to_lab(f.srgb));
  const cv::Mat lab = lab_texture_of(mesh.texture);
  const auto adjacency = face_adjacency(mesh.mesh.F);
  Painter painter{mesh, lab, palette, options, 0, {}, 0};
  out.face_code.resize(nf);
  Eigen::Matrix3d whole = Eigen::Matrix3d::Identity();
  for (int f = 0; f < nf; ++f) {
    const int own = quantisation.face_filament[f];
    painter.allowed.assign(1, own);
    for (int g : adjacency.row(f))
      if (g >= 0 && std::find(painter.allowed.begin(), painter.allowed.end(),
                              quantisation.face_filament[g]) == painter.allowed.end())
        painter.allowed.push_back(quantisation.face_filament[g]);
    if (painter.allowed.size() == 1) {
      out.face_code[f] = mmu_leaf_code(own + 1);
      ++out.leaves;
      continue;
    }
    painter.face = f;
    std::vector<int> nibbles;
    const int uniform = painter.paint(whole, 0, &nibbles);
    if (uniform >= 0) {
      out.face_code[f] = mmu_leaf_code(uniform + 1);
      ++out.leaves;
    } else {
      out.face_code[f] = to_code(nibbles);
      ++out.split_faces;
    }
  }
  out.leaves += painter.leaves;
  return out;
}

bool decode_mmu_segmentation(const std::string& code, std::vector<PaintedPart>* parts) {
  parts->clear();
  std::vector<int> nibbles;
  for (auto it = code.rbegin(); it != code.rend(); ++it) {
    const char c = *it;
    if (c >= '0' && c <= '9')
      nibbles.push_back(c - '0');
    else if (c >= 'A' && c <= 'F')
      nibbles.push_back(c - 'A' + 10);
    else
      return false;
  }
  std::size_t pos = 0;
  // Recursive descent; children come 3, 2, 1, 0.
  std::function<bool(const Eigen::Matrix3d&, int)> node = [&](const Eigen::Matrix3d& t,
                                                              int depth) -> bool {
    if (pos >= nibbles.size() || depth > 16) return false;
    const int code_nibble = nibbles[pos++];
    const int split_sides = code_nibble & 0b11;
    if (split_sides == 0) {
      int state = code_nibble >> 2;
      if (state == 3) {
        if (pos >= nibbles.size()) return false;
        state = nibbles[pos++] + 3;
      }
      parts->push_back({t, state});
      return true;
    }
    if (split_sides != 3) return false;  // 1- and 2-side splits are never written here
    const auto children = split(t);
    for (int c = 3; c >= 0; --c)
      if (!node(children[c], depth + 1)) return false;
    return true;
  };
  if (!node(Eigen::Matrix3d::Identity(), 0)) return false;
  return pos == nibbles.size();
}

}  // namespace cs

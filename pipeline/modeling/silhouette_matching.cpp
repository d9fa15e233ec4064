#include "pipeline/modeling/silhouette_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace cs {
namespace {

struct OutlineFrame {
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> cum;  // arc length at each point
  double perimeter = 0;

  explicit OutlineFrame(const std::vector<Eigen::Vector2d>& p) : pts(p), cum(p.size() + 1, 0) {
    for (size_t i = 0; i < p.size(); ++i)
      cum[i + 1] = cum[i] + (p[(i + 1) % p.size()] - p[i]).norm();
    perimeter = cum.back();
  }
  // Arc-length parameter and outward normal of the closest point of the polygon.
  void closest(const Eigen::Vector2d& q, double& param, Eigen::Vector2d& normal,
               double& dist) const {
    dist = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d a = pts[i], b = pts[(i + 1) % pts.size()];
      const Eigen::Vector2d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d = (a + t * ab - q).norm();
      if (d < dist) {
        dist = d;
        param = cum[i] + t * std::sqrt(len2);
        // Counter-clockwise loop: the outward normal is the edge direction turned clockwise.
        normal =
            len2 > 0 ? Eigen::Vector2d(ab.y(), -ab.x()) / std::sqrt(len2) : Eigen::Vector2d(0, 0);
      }
    }
  }
  double wrap(double d) const {  // into (-P/2, P/2]
    d = std::fmod(d, perimeter);
    if (d > perimeter / 2) d -= perimeter;
    if (d <= -perimeter / 2) d += perimeter;
    return d;
  }
};

}  // namespace

std::vector<int> silhouette_vertices(const TriMesh& mesh) {
  const Eigen::MatrixX3d N = face_normals(mesh.V, mesh.F);
  // Half-edges sorted by their undirected edge; an edge with exactly two faces is a run of two.
  struct HalfEdge {
    int lo, hi, face;
  };
  // Bucketed by the lower vertex (counting sort), then each small bucket sorted: the order of
  // one full sort, in linear time (the full sort was half of the matching's cost).
  const size_t nv = static_cast<size_t>(mesh.V.rows());
  std::vector<int> start(nv + 1, 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      ++start[static_cast<size_t>(std::min(mesh.F(f, k), mesh.F(f, (k + 1) % 3))) + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<HalfEdge> half(static_cast<size_t>(mesh.F.rows()) * 3);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      half[static_cast<size_t>(fill[static_cast<size_t>(std::min(a, b))]++)] = {
          std::min(a, b), std::max(a, b), static_cast<int>(f)};
    }
  for (size_t v = 0; v < nv; ++v)
    std::sort(half.begin() + start[v], half.begin() + start[v + 1],
              [](const HalfEdge& x, const HalfEdge& y) {
                return x.hi != y.hi ? x.hi < y.hi : x.face < y.face;
              });
  std::vector<char> on(static_cast<size_t>(mesh.V.rows()), 0);
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
    if (j - i == 2) {
      const double z0 = N(half[i].face, 2), z1 = N(half[i + 1].face, 2);
      if ((z0 >= 0) != (z1 >= 0))
        on[static_cast<size_t>(half[i].lo)] = on[static_cast<size_t>(half[i].hi)] = 1;
    }
    i = j;
  }
  std::vector<int> out;
  for (size_t i = 0; i < on.size(); ++i)
    if (on[i]) out.push_back(static_cast<int>(i));
  return out;
}

namespace {

// A hidden state: a candidate vertex with its projected position and normal.
struct State {
  int vertex;
  double param;  // arc-length position of the closest outline point
  Eigen::Vector2d p;
  Eigen::Vector2d n2;  // projected vertex normal (not normalised)
};

// Per sample k: the states whose parameter lies within the window (indices into the states),
// their emission costs and their parameters unwrapped near the sample's own.
struct SampleCandidates {
  std::vector<std::vector<int>> lists;
  std::vector<std::vector<double>> emit;
  std::vector<std::vector<double>> unwrapped;
};

// Candidate vertices: silhouette vertices grown by band_rings rings; `in` (#V, zero) marks them.
std::vector<int> candidate_vertices(const TriMesh& mesh, int band_rings,
                                    const std::vector<std::vector<int>>& nbrs,
                                    std::vector<char>& in) {
  std::vector<int> cand = silhouette_vertices(mesh);
  for (int v : cand) in[static_cast<size_t>(v)] = 1;
  for (int ring = 0; ring < band_rings; ++ring) {
    std::vector<int> grown = cand;
    for (int v : cand)
      for (int w : nbrs[static_cast<size_t>(v)])
        if (!in[static_cast<size_t>(w)]) {
          in[static_cast<size_t>(w)] = 1;
          grown.push_back(w);
        }
    cand.swap(grown);
  }
  return cand;
}

// The states of the candidate vertices, sorted along the outline (then by vertex); vn and va
// receive the mesh's vertex normals and areas.
std::vector<State> states_along_outline(const TriMesh& mesh, const std::vector<int>& cand,
                                        const OutlineFrame& outline, Eigen::MatrixX3d& vn,
                                        Eigen::VectorXd& va) {
  vertex_normals_and_areas(mesh.V, mesh.F, vn, va);
  std::vector<State> states;
  states.reserve(cand.size());
  for (int v : cand) {
    State s{};
    s.vertex = v;
    s.p = mesh.V.row(v).head<2>().transpose();
    s.n2 = vn.row(v).head<2>().transpose();
    Eigen::Vector2d normal;
    double dist;
    outline.closest(s.p, s.param, normal, dist);
    states.push_back(s);
  }
  std::sort(states.begin(), states.end(), [](const State& a, const State& b) {
    return a.param != b.param ? a.param < b.param : a.vertex < b.vertex;
  });
  return states;
}

// Per-sample candidate lists: states whose parameter lies within window * sigma of the
// sample's. Sets `error` when a sample has none.
SampleCandidates candidates_in_window(const std::vector<Eigen::Vector2d>& samples,
                                      const OutlineFrame& outline, const std::vector<State>& states,
                                      double sigma, const SilhouetteMatchingOptions& options,
                                      std::string& error) {
  const int K = static_cast<int>(samples.size());
  const double window = options.window * sigma;
  SampleCandidates c;
  c.lists.resize(static_cast<size_t>(K));
  c.emit.resize(static_cast<size_t>(K));
  c.unwrapped.resize(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    const double sk = outline.cum[static_cast<size_t>(k)];
    const Eigen::Vector2d a = samples[static_cast<size_t>(k)];
    const Eigen::Vector2d prev = samples[static_cast<size_t>((k + K - 1) % K)];
    const Eigen::Vector2d next = samples[static_cast<size_t>((k + 1) % K)];
    const Eigen::Vector2d tangent = (next - prev).normalized();
    const Eigen::Vector2d out_normal(tangent.y(), -tangent.x());
    for (size_t i = 0; i < states.size(); ++i) {
      const double d = outline.wrap(states[i].param - sk);
      if (std::abs(d) > window) continue;
      const double dist2 = (states[i].p - a).squaredNorm() / (sigma * sigma);
      const double normal_cost = options.normal_weight * (1.0 - states[i].n2.dot(out_normal));
      c.lists[static_cast<size_t>(k)].push_back(static_cast<int>(i));
      c.emit[static_cast<size_t>(k)].push_back(dist2 + normal_cost);
      c.unwrapped[static_cast<size_t>(k)].push_back(sk + d);
    }
    if (c.lists[static_cast<size_t>(k)].empty()) {
      error = "no silhouette vertex near outline point " + std::to_string(k);
      return c;
    }
  }
  return c;
}

// Transition costs from sample k - 1's candidates (rows) to sample k's (columns), for k >= 1.
// They do not depend on the start state: computed once for all tries (infinite where the order
// along the outline would not move strictly forward).
std::vector<Eigen::MatrixXd> transition_costs(const OutlineFrame& outline,
                                              const std::vector<State>& states,
                                              const SampleCandidates& c, double sigma,
                                              const SilhouetteMatchingOptions& options) {
  const int K = static_cast<int>(c.lists.size());
  // Total order along the outline, unwrapped relative to each sample's own position. Sample 0
  // is unwrapped to [start, start + P) by the cyclic closure check of the search.
  auto spacing_cost = [&](int k, size_t a, size_t b) {
    const double want =
        outline.cum[static_cast<size_t>(k + 1)] - outline.cum[static_cast<size_t>(k)];
    const double got = (states[b].p - states[a].p).norm();
    const double r = (got - want) / sigma;
    return options.spacing_weight * r * r;
  };
  auto precedes = [&](size_t a, double ua, size_t b, double ub) {
    return ub > ua || (ub == ua && states[b].vertex > states[a].vertex);
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Eigen::MatrixXd> transition(static_cast<size_t>(K));
  for (int k = 1; k < K; ++k) {
    const auto& L = c.lists[static_cast<size_t>(k)];
    const auto& Lp = c.lists[static_cast<size_t>(k - 1)];
    Eigen::MatrixXd& T = transition[static_cast<size_t>(k)];
    T.resize(static_cast<Eigen::Index>(Lp.size()), static_cast<Eigen::Index>(L.size()));
    for (size_t j = 0; j < L.size(); ++j) {
      const size_t sj = static_cast<size_t>(L[j]);
      const double uj = c.unwrapped[static_cast<size_t>(k)][j];
      for (size_t i = 0; i < Lp.size(); ++i) {
        const size_t si = static_cast<size_t>(Lp[i]);
        const double ui = c.unwrapped[static_cast<size_t>(k - 1)][i];
        // Both parameters are unwrapped near consecutive samples, so they compare directly
        // except across the seam of the parameterisation.
        double uj_cmp = uj;
        if (uj_cmp - ui > outline.perimeter / 2) uj_cmp -= outline.perimeter;
        if (ui - uj_cmp > outline.perimeter / 2) uj_cmp += outline.perimeter;
        T(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            (!precedes(si, ui, sj, uj_cmp) || si == sj) ? inf : spacing_cost(k - 1, si, sj);
      }
    }
  }
  return transition;
}

// Viterbi from one start candidate (index into sample 0's list): the cheapest cost to each
// candidate of each sample, and the predecessor it came from (-1: unreachable). cost and back
// hold one (empty) list per sample.
void viterbi_from_start(const SampleCandidates& c, const std::vector<Eigen::MatrixXd>& transition,
                        const OutlineFrame& outline, size_t start_idx,
                        std::vector<std::vector<double>>& cost,
                        std::vector<std::vector<int>>& back) {
  const int K = static_cast<int>(c.lists.size());
  const double inf = std::numeric_limits<double>::infinity();
  const size_t start_state = static_cast<size_t>(c.lists[0][start_idx]);
  const double start_u = c.unwrapped[0][start_idx];
  cost[0].assign(c.lists[0].size(), inf);
  back[0].assign(c.lists[0].size(), -1);
  cost[0][start_idx] = c.emit[0][start_idx];
  for (int k = 1; k < K; ++k) {
    const auto& L = c.lists[static_cast<size_t>(k)];
    const auto& Lp = c.lists[static_cast<size_t>(k - 1)];
    cost[static_cast<size_t>(k)].assign(L.size(), inf);
    back[static_cast<size_t>(k)].assign(L.size(), -1);
    for (size_t j = 0; j < L.size(); ++j) {
      const size_t sj = static_cast<size_t>(L[j]);
      const double uj = c.unwrapped[static_cast<size_t>(k)][j];
      // Closure: the last state stays before the start state, one loop later.
      if (k == K - 1 && (sj == start_state || uj >= start_u + outline.perimeter)) continue;
      double best = inf;
      int arg = -1;
      const Eigen::MatrixXd& T = transition[static_cast<size_t>(k)];
      for (size_t i = 0; i < Lp.size(); ++i) {
        const double ci = cost[static_cast<size_t>(k - 1)][i];
        const double step = T(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        if (ci == inf || step == inf) continue;
        const double cc = ci + step;
        if (cc < best) {
          best = cc;
          arg = static_cast<int>(i);
        }
      }
      if (arg >= 0) {
        cost[static_cast<size_t>(k)][j] = best + c.emit[static_cast<size_t>(k)][j];
        back[static_cast<size_t>(k)][j] = arg;
      }
    }
  }
}

// Closes the loop of one try: adds the spacing from each last state back to the start state and
// keeps the path (states per sample) if it beats best_total.
void close_loop(const SampleCandidates& c, const std::vector<State>& states,
                const OutlineFrame& outline, double sigma, const SilhouetteMatchingOptions& options,
                size_t start_state, const std::vector<std::vector<double>>& cost,
                const std::vector<std::vector<int>>& back, double& best_total,
                std::vector<int>& best_path) {
  const int K = static_cast<int>(c.lists.size());
  const double inf = std::numeric_limits<double>::infinity();
  const auto& last = c.lists[static_cast<size_t>(K - 1)];
  for (size_t j = 0; j < last.size(); ++j) {
    double cj = cost[static_cast<size_t>(K - 1)][j];
    if (cj == inf) continue;
    const double want = outline.perimeter - outline.cum[static_cast<size_t>(K - 1)];
    const double got = (states[start_state].p - states[static_cast<size_t>(last[j])].p).norm();
    cj += options.spacing_weight * ((got - want) / sigma) * ((got - want) / sigma);
    if (cj < best_total) {
      best_total = cj;
      best_path.assign(static_cast<size_t>(K), -1);
      int idx = static_cast<int>(j);
      for (int k = K - 1; k >= 0; --k) {
        best_path[static_cast<size_t>(k)] =
            c.lists[static_cast<size_t>(k)][static_cast<size_t>(idx)];
        idx = back[static_cast<size_t>(k)][static_cast<size_t>(idx)];
        if (k > 0 && idx < 0) {
          best_path.clear();
          break;
        }
      }
    }
  }
}

SilhouetteMatch match_in_window(const TriMesh& mesh, const std::vector<Eigen::Vector2d>& samples,
                                const SilhouetteMatchingOptions& options,
                                const std::vector<std::vector<int>>& nbrs) {
  SilhouetteMatch result;
  const int K = static_cast<int>(samples.size());
  if (K < 3) {
    result.error = "too few outline samples";
    return result;
  }
  const double sigma = options.sigma > 0 ? options.sigma : mean_edge_length(mesh.V, mesh.F);
  const OutlineFrame outline(samples);

  // The buffers are owned here, with the lifetimes they had when this was one function: the
  // build's allocation sequence stays as it was (CGAL's corefinement, later, orders its boxes by
  // address, so the union depends on the heap's layout).
  std::vector<char> in(static_cast<size_t>(mesh.V.rows()), 0);
  const std::vector<int> cand = candidate_vertices(mesh, options.band_rings, nbrs, in);
  if (static_cast<int>(cand.size()) < K) {
    result.error = "silhouette has fewer vertices than outline samples";
    return result;
  }
  Eigen::MatrixX3d vn;
  Eigen::VectorXd va;
  const std::vector<State> states = states_along_outline(mesh, cand, outline, vn, va);
  const SampleCandidates c =
      candidates_in_window(samples, outline, states, sigma, options, result.error);
  if (!result.ok()) return result;
  const std::vector<Eigen::MatrixXd> transition =
      transition_costs(outline, states, c, sigma, options);

  // The loop is cyclic: the search starts from the first sample's cheapest few candidates.
  std::vector<int> order(c.lists[0].size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return c.emit[0][static_cast<size_t>(a)] < c.emit[0][static_cast<size_t>(b)];
  });
  const int tries = std::min<int>(options.start_candidates, static_cast<int>(order.size()));

  double best_total = std::numeric_limits<double>::infinity();
  std::vector<int> best_path;
  for (int t = 0; t < tries; ++t) {
    const size_t start_idx = static_cast<size_t>(order[static_cast<size_t>(t)]);
    const size_t start_state = static_cast<size_t>(c.lists[0][start_idx]);
    std::vector<std::vector<double>> cost(static_cast<size_t>(K));
    std::vector<std::vector<int>> back(static_cast<size_t>(K));
    viterbi_from_start(c, transition, outline, start_idx, cost, back);
    close_loop(c, states, outline, sigma, options, start_state, cost, back, best_total, best_path);
  }
  if (best_path.empty()) {
    result.error = "no order-preserving match between outline and silhouette";
    return result;
  }
  result.cost = best_total;
  result.vertices.reserve(static_cast<size_t>(K));
  for (int s : best_path) result.vertices.push_back(states[static_cast<size_t>(s)].vertex);
  return result;
}

}  // namespace

SilhouetteMatch match_outline_to_silhouette(const TriMesh& mesh,
                                            const std::vector<Eigen::Vector2d>& samples,
                                            const SilhouetteMatchingOptions& options,
                                            const std::vector<std::vector<int>>* neighbors) {
  std::vector<std::vector<int>> own;
  if (!neighbors) {
    own = vertex_neighbors(mesh.F, static_cast<int>(mesh.V.rows()));
    neighbors = &own;
  }
  // A strongly rotated flat part can have its silhouette far inside the outline; widen the
  // window along the outline until every sample has candidates and an ordered match exists.
  SilhouetteMatchingOptions o = options;
  SilhouetteMatch result;
  for (int attempt = 0; attempt < 5; ++attempt, o.window *= 2) {
    result = match_in_window(mesh, samples, o, *neighbors);
    if (result.ok()) return result;
  }
  return result;
}

}  // namespace cs

#include "pipeline/texture/inpaint_surface.h"

#include "pipeline/texture/geodesic_polar_map.h"
#include "pipeline/texture/parallel_ranges.h"
#include "pipeline/texture/poisson_fill.h"
#include "pipeline/texture/screened_poisson.h"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

namespace cs {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double face_area(const TriMesh& m, int f) {
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

std::string validate(const TexturedMesh& m) {
  if (m.mesh.F.rows() == 0 || m.mesh.V.rows() == 0) return "empty mesh";
  if (m.face_uv.rows() != m.mesh.F.rows()) return "face_uv does not have one row per face";
  if (m.texture.empty() || m.texture.type() != CV_8UC3) return "texture is not a CV_8UC3 image";
  if (m.mesh.F.minCoeff() < 0 || m.mesh.F.maxCoeff() >= m.mesh.V.rows())
    return "face index out of range";
  if (m.face_uv.minCoeff() < 0 || m.face_uv.maxCoeff() >= m.uv.rows())
    return "face_uv index out of range";
  if (!m.mesh.V.allFinite() || !m.uv.allFinite()) return "non-finite positions or uvs";
  return {};
}

// Texels outside every source face's uv triangle (the old texture of the target, atlas gutters)
// take the mean of their covered neighbours, a few rings deep, so that bilinear reads of source
// faces near the target never pick up the unknown texture.
// Returns the texels it changed (none of them inside a source face's triangle).
std::vector<cv::Point> bleed_source_texels(const TexturedMesh& mesh,
                                           const std::vector<std::uint8_t>& target, cv::Mat& lab,
                                           int rings) {
  std::vector<cv::Point> changed;
  const int W = lab.cols, H = lab.rows;
  // Texels whose centre lies inside a source face's uv triangle.
  cv::Mat valid(H, W, CV_8U, cv::Scalar(0));
  std::vector<int> source_faces;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (!target[f]) source_faces.push_back(f);
  for_each_texel(mesh, source_faces,
                 [&](int x, int y, int, float, float) { valid.at<uchar>(y, x) = 255; });
  for (int ring = 0; ring < rings; ++ring) {
    cv::Mat grown;
    cv::dilate(valid, grown, cv::Mat());
    cv::Mat next = valid.clone();
    for (int y = 0; y < H; ++y) {
      const uchar* g = grown.ptr<uchar>(y);
      const uchar* v = valid.ptr<uchar>(y);
      for (int x = 0; x < W; ++x) {
        if (v[x] || !g[x]) continue;
        cv::Vec3f sum(0, 0, 0);
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= W || yy >= H || !valid.at<uchar>(yy, xx)) continue;
            sum += lab.at<cv::Vec3f>(yy, xx);
            ++count;
          }
        if (count) {
          lab.at<cv::Vec3f>(y, x) = sum / static_cast<float>(count);
          next.at<uchar>(y, x) = 255;
          changed.emplace_back(x, y);
        }
      }
    }
    valid = next;
  }
  return changed;
}

}  // namespace

// True when a target texel (the only texels written between votes) lies where a source face's
// bilinear reads reach (its uv triangle's bounding box, one texel out): the votes of one scale may
// then not share what they derive from the source discs (VotingProblem::cache_key).
bool target_texels_meet_source_reads(const TexturedMesh& mesh,
                                     const std::vector<std::uint8_t>& target,
                                     const TargetTexels& texels, int width, int height) {
  cv::Mat written(height, width, CV_8U, cv::Scalar(0));
  for (const cv::Point& p : texels.atlas) written.at<std::uint8_t>(p) = 1;
  for (int f = 0; f < mesh.face_uv.rows(); ++f) {
    if (target[static_cast<size_t>(f)]) continue;
    double x_lo = 1e30, x_hi = -1e30, y_lo = 1e30, y_hi = -1e30;
    for (int k = 0; k < 3; ++k) {
      const double x = mesh.uv(mesh.face_uv(f, k), 0) * width;
      const double y = (1.0 - mesh.uv(mesh.face_uv(f, k), 1)) * height;
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(x_lo)) - 1);
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(x_hi)) + 1);
    const int y0 = std::max(0, static_cast<int>(std::floor(y_lo)) - 1);
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(y_hi)) + 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (written.at<std::uint8_t>(y, x)) return true;
  }
  return false;
}

cv::Mat bgr_to_lab(const cv::Mat& bgr) {
  cv::Mat f, lab;
  bgr.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(f, lab, cv::COLOR_BGR2Lab);
  return lab;
}

cv::Vec3b lab_to_bgr(const Eigen::Vector3f& lab) {
  cv::Mat in(1, 1, CV_32FC3, cv::Scalar(lab[0], lab[1], lab[2])), out;
  cv::cvtColor(in, out, cv::COLOR_Lab2BGR);
  const cv::Vec3f c = out.at<cv::Vec3f>(0, 0);
  return {cv::saturate_cast<uchar>(c[0] * 255.0f), cv::saturate_cast<uchar>(c[1] * 255.0f),
          cv::saturate_cast<uchar>(c[2] * 255.0f)};
}

namespace {

// Inpainting as a stateful solver: constructed from the inputs, it keeps what every scale
// reuses (the parameterisation, the L*a*b* atlas and its target texels, the topology, one
// exponential map per vertex at r_max, the voters, the random stream and the matches carried
// from scale to scale); step() runs one radius.
class SurfaceInpainter {
 public:
  SurfaceInpainter(const TexturedMesh& input, const InpaintOptions& options, DiscVoter* voter)
      : input_(input),
        options_(options),
        flags_(input.ill_textured),
        voter_(voter),
        threads_(resolve_threads(options.threads)),
        cpu_voter_(threads_),
        rng_(options.seed) {
    result_.mesh = input;
  }
  SurfaceInpainter(const SurfaceInpainter&) = delete;
  SurfaceInpainter& operator=(const SurfaceInpainter&) = delete;

  // Checks the input, gives the target its charts and fills them by Poisson. False when that
  // is all there is to do (nothing to inpaint, or an unusable input: finish() returns it).
  bool initialise() {
    if (!measure_target()) return false;
    if (!parameterise()) return false;
    poisson_initialise();
    return true;
  }

  // Sets up the search (topology, voter, exponential maps); false when there is none (Poisson
  // only by option, or the target covers too much of the surface).
  bool start_search();
  // Disc radii of the scales, r_max down to r_min (drawing-frame units).
  std::vector<double> radii() const;
  // One scale: classifies the discs at `radius`, then PatchMatch and voting until the energy
  // settles or max_iterations_per_scale.
  void step(double radius);
  void end_search() {
    if (!any_source_)
      result_.warnings.push_back("inpainting: no source discs at any radius; Poisson fill only");
  }
  // Writes the charts back into the texture and hands the result over.
  InpaintResult finish();

 private:
  // One scale's discs: D(v) of every vertex classified as source or target.
  struct Scale {
    double radius = 0;
    DiscFeatureSet discs;
    std::vector<GeodesicDisc> target_discs;
    std::vector<std::vector<SurfacePoint>> target_samples;
    // Source discs the votes read, truncated from the maps on first use at this scale.
    std::vector<GeodesicDisc> source_discs;
    std::vector<std::uint8_t> source_disc_ready;
    std::uint64_t cache_key = 0;
    NearestNeighbourField nnf;
  };

  bool measure_target();
  bool parameterise();
  void poisson_initialise();
  void classify_discs(Scale& scale) const;
  void compute_target_features(Scale& scale) const;
  // One iteration of the scale; true when the energy has settled.
  bool iterate(Scale& scale, double& previous_energy);
  void truncate_new_source_discs(Scale& scale) const;
  VoteResult vote(const Scale& scale);
  void blend_votes(const VoteResult& votes);
  void write_lab(const std::vector<Eigen::Vector3f>& values) {
    for (int t = 0; t < texels_.size(); ++t)
      lab_.at<cv::Vec3f>(texels_.atlas[t]) = cv::Vec3f(values[t][0], values[t][1], values[t][2]);
  }

  const TexturedMesh& input_;
  const InpaintOptions& options_;
  const std::vector<std::uint8_t>& flags_;
  DiscVoter* voter_;
  const int threads_;
  InpaintResult result_;
  InpaintStats& stats_ = result_.stats;
  // The target's charts and the atlas in L*a*b* (source texels bled a few rings out).
  TargetParameterization param_;
  cv::Mat lab_;
  std::vector<cv::Point> bled_;
  SurfaceTexture surface_;
  TargetTexels texels_;
  Eigen::Vector3f anchor_{50, 0, 0};
  bool filled_ = false;  // the target texels hold the Poisson fill (and later the votes)
  // The search, reused by every scale.
  SurfaceTopology topology_;
  CpuDiscVoter cpu_voter_;
  DiscVoter* active_ = nullptr;
  bool cacheable_ = false;
  std::mt19937 rng_;
  std::vector<int> previous_match_;  // source vertex per target vertex
  bool any_source_ = false;
  std::vector<GeodesicDisc> maps_;  // per vertex at r_max; every scale truncates them
};

// Validates the input and measures the target's share of the surface.
bool SurfaceInpainter::measure_target() {
  if (flags_.empty()) return false;
  if (const std::string problem = validate(input_); !problem.empty()) {
    result_.warnings.push_back("inpainting skipped: " + problem);
    return false;
  }
  if (static_cast<Eigen::Index>(flags_.size()) != input_.mesh.F.rows()) {
    result_.warnings.push_back("inpainting skipped: ill_textured does not have one flag per face");
    return false;
  }
  const TriMesh& mesh = input_.mesh;
  double total_area = 0, target_area = 0;
  int target_faces = 0;
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const double a = face_area(mesh, f);
    total_area += a;
    if (flags_[f]) {
      target_area += a;
      ++target_faces;
    }
  }
  if (target_faces == 0) return false;
  stats_.target_faces = target_faces;
  stats_.inpainted_fraction = total_area > 0 ? target_area / total_area : 0;
  return true;
}

// The target's charts (parameterize_target).
bool SurfaceInpainter::parameterise() {
  const auto t0 = Clock::now();
  param_ = parameterize_target(input_, flags_, options_.free_rect, options_.parameterization);
  stats_.parameterization_s = seconds_since(t0);
  for (auto& w : param_.warnings) result_.warnings.push_back(w);
  if (param_.charts.empty()) {
    result_.warnings.push_back("inpainting skipped: no charts for the target region");
    return false;
  }
  stats_.charts = static_cast<int>(param_.charts.size());
  stats_.texels_per_unit = param_.texels_per_unit;
  return true;
}

// The L*a*b* atlas, its target texels and their Poisson fill from the boundary (anchored at the
// boundary's mean colour).
void SurfaceInpainter::poisson_initialise() {
  lab_ = bgr_to_lab(param_.mesh.texture);
  bled_ = bleed_source_texels(param_.mesh, flags_, lab_, 3);
  surface_ = SurfaceTexture{&param_.mesh, lab_};
  const auto t0 = Clock::now();
  texels_ = target_texels(param_, flags_, surface_);
  stats_.target_texels = texels_.size();
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  int count = 0;
  for (int t = 0; t < texels_.size(); ++t)
    if (texels_.fixed[t]) {
      sum += texels_.fixed_lab[t];
      ++count;
    }
  if (count)
    anchor_ = sum / static_cast<float>(count);
  else
    result_.warnings.push_back("inpainting: the target has no boundary with the source; grey fill");
  write_lab(poisson_fill(texels_, anchor_));
  stats_.poisson_s += seconds_since(t0);
  filled_ = true;
}

bool SurfaceInpainter::start_search() {
  bool search = !options_.poisson_only;
  if (search && stats_.inpainted_fraction > options_.max_target_fraction) {
    result_.warnings.push_back("inpainting: target covers " +
                               std::to_string(static_cast<int>(100 * stats_.inpainted_fraction)) +
                               "% of the surface; Poisson fill only");
    search = false;
  }
  if (!search) return false;
  const TriMesh& mesh = input_.mesh;
  topology_ = surface_topology(mesh);
  active_ = voter_;
  if (!active_) {
    result_.warnings.push_back("inpainting: no GPU voter; voting on the CPU");
    active_ = &cpu_voter_;
  }
  // Between votes only target texels change; if none is read by a source face, each scale's
  // votes may share what a voter derives from its discs.
  cacheable_ = !target_texels_meet_source_reads(param_.mesh, flags_, texels_, lab_.cols, lab_.rows);
  const int nv = static_cast<int>(mesh.V.rows());
  previous_match_.assign(static_cast<size_t>(nv), -1);
  // One exponential map per vertex at r_max (vertices only); every scale truncates it.
  const auto t0 = Clock::now();
  const double radius_max = options_.radius_max_edges * topology_.mean_edge;
  maps_.resize(static_cast<size_t>(nv));
  parallel_ranges(nv, threads_, 256, [&](int begin, int end, int) {
    for (int v = begin; v < end; ++v)
      maps_[v] = geodesic_polar_map(mesh, topology_, v, radius_max, false);
  });
  stats_.discs_s += seconds_since(t0);
  return true;
}

std::vector<double> SurfaceInpainter::radii() const {
  std::vector<double> radii;
  for (double r_edges = options_.radius_max_edges; r_edges >= options_.radius_min_edges - 1e-9;
       r_edges -= std::max(options_.radius_step_edges, 1e-3))
    radii.push_back(r_edges * topology_.mean_edge);
  return radii;
}

void SurfaceInpainter::step(double radius) {
  auto t0 = Clock::now();
  Scale scale;
  scale.radius = radius;
  classify_discs(scale);
  compute_target_features(scale);
  stats_.discs_s += seconds_since(t0);
  DiscFeatureSet& discs = scale.discs;
  if (discs.source.empty() || discs.target.empty()) return;
  any_source_ = true;
  ++stats_.scales;
  stats_.target_discs.push_back(static_cast<int>(discs.target.size()));
  stats_.source_discs.push_back(static_cast<int>(discs.source.size()));
  scale.source_discs.resize(discs.source.size());
  scale.source_disc_ready.assign(discs.source.size(), 0);
  scale.cache_key = cacheable_ ? new_voting_cache_key() : 0;

  // Matches start from the previous scale's.
  t0 = Clock::now();
  NearestNeighbourField& nnf = scale.nnf;
  nnf.source.assign(discs.target.size(), -1);
  for (size_t t = 0; t < discs.target.size(); ++t) {
    const int q = previous_match_[discs.target[t]];
    if (q >= 0) nnf.source[t] = discs.source_of_vertex[q];
  }
  initialise_nnf(discs, nnf, rng_);
  stats_.search_s += seconds_since(t0);
  double previous_energy = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < options_.max_iterations_per_scale; ++iteration)
    if (iterate(scale, previous_energy)) break;
  for (size_t t = 0; t < discs.target.size(); ++t)
    previous_match_[discs.target[t]] = discs.source[nnf.source[t]];
}

// Classifies every vertex's disc at the scale's radius (features of source discs, samples of
// target discs), per chunk of vertices; chunks are joined in vertex order.
void SurfaceInpainter::classify_discs(Scale& scale) const {
  const TriMesh& mesh = input_.mesh;
  const DiscSampling& sampling = options_.sampling;
  const double radius = scale.radius;
  const int nv = static_cast<int>(mesh.V.rows());
  DiscFeatureSet& discs = scale.discs;
  discs.sampling = sampling;
  discs.source_of_vertex.assign(static_cast<size_t>(nv), -1);
  discs.target_of_vertex.assign(static_cast<size_t>(nv), -1);
  const size_t stride = static_cast<size_t>(discs.stride());
  const size_t ring = static_cast<size_t>(discs.ring_stride());
  constexpr int kChunk = 128;
  struct ChunkDiscs {
    std::vector<int> source, target;
    std::vector<float> source_features;
    std::vector<GeodesicDisc> target_discs;
    std::vector<std::vector<SurfacePoint>> target_samples;
  };
  std::vector<ChunkDiscs> chunks(static_cast<size_t>((nv + kChunk - 1) / kChunk));
  parallel_ranges(nv, threads_, kChunk, [&](int begin, int end, int) {
    ChunkDiscs& out = chunks[static_cast<size_t>(begin / kChunk)];
    for (int v = begin; v < end; ++v) {
      GeodesicDisc disc = truncate_disc(maps_[v], mesh, topology_, radius);
      std::vector<SurfacePoint> samples = disc_sample_points(disc, sampling);
      bool touches = false, all_source = true;
      for (const auto& s : samples) {
        if (s.face < 0)
          all_source = false;
        else if (flags_[s.face])
          touches = true;
      }
      for (size_t i = 0; i < disc.faces.size() && !touches; ++i) {
        if (!flags_[disc.face_ids[i]]) continue;
        const auto& f = disc.faces[i];
        if (std::min({disc.coords[f[0]].norm(), disc.coords[f[1]].norm(),
                      disc.coords[f[2]].norm()}) <= radius)
          touches = true;
      }
      if (touches) {
        out.target.push_back(v);
        out.target_discs.push_back(std::move(disc));
        out.target_samples.push_back(std::move(samples));
      } else if (all_source) {
        out.source.push_back(v);
        out.source_features.resize(out.source.size() * stride);
        disc_features(surface_, samples, sampling, radius, param_.texels_per_unit,
                      out.source_features.data() + (out.source.size() - 1) * stride);
      }
    }
  });
  for (ChunkDiscs& c : chunks) {
    for (int v : c.source) {
      discs.source_of_vertex[v] = static_cast<int>(discs.source.size());
      discs.source.push_back(v);
    }
    discs.source_features.insert(discs.source_features.end(), c.source_features.begin(),
                                 c.source_features.end());
    for (size_t i = 0; i < c.target.size(); ++i) {
      discs.target_of_vertex[c.target[i]] = static_cast<int>(discs.target.size());
      discs.target.push_back(c.target[i]);
      scale.target_discs.push_back(std::move(c.target_discs[i]));
      scale.target_samples.push_back(std::move(c.target_samples[i]));
    }
  }
  chunks.clear();
  discs.source_ring_sums.resize(discs.source.size() * ring);
  for (size_t s = 0; s < discs.source.size(); ++s)
    disc_ring_sums(discs.source_features.data() + s * stride, sampling,
                   discs.source_ring_sums.data() + s * ring);
  const size_t samples_per_disc = static_cast<size_t>(discs.samples());
  discs.target_weight.resize(discs.target.size() * samples_per_disc);
  discs.target_all_valid.assign(discs.target.size(), 1);
  for (size_t t = 0; t < discs.target.size(); ++t)
    for (size_t i = 0; i < samples_per_disc; ++i) {
      const bool valid = scale.target_samples[t][i].face >= 0;
      discs.target_weight[t * samples_per_disc + i] = valid ? 1.0f : 0.0f;
      if (!valid) discs.target_all_valid[t] = 0;
    }
}

// The target discs' features from the current atlas (after every vote).
void SurfaceInpainter::compute_target_features(Scale& scale) const {
  DiscFeatureSet& discs = scale.discs;
  const size_t stride = static_cast<size_t>(discs.stride());
  const size_t ring = static_cast<size_t>(discs.ring_stride());
  discs.target_features.resize(discs.target.size() * stride);
  discs.target_ring_sums.resize(discs.target.size() * ring);
  parallel_ranges(
      static_cast<int>(discs.target.size()), threads_, 32, [&](int begin, int end, int) {
        for (size_t t = static_cast<size_t>(begin); t < static_cast<size_t>(end); ++t) {
          disc_features(surface_, scale.target_samples[t], options_.sampling, scale.radius,
                        param_.texels_per_unit, discs.target_features.data() + t * stride);
          disc_ring_sums(discs.target_features.data() + t * stride, options_.sampling,
                         discs.target_ring_sums.data() + t * ring);
        }
      });
}

bool SurfaceInpainter::iterate(Scale& scale, double& previous_energy) {
  auto t0 = Clock::now();
  patchmatch_surface(scale.discs, topology_.vertex_neighbors, scale.nnf, rng_, options_.search);
  stats_.search_s += seconds_since(t0);

  t0 = Clock::now();
  truncate_new_source_discs(scale);
  const VoteResult votes = vote(scale);
  stats_.vote_s += seconds_since(t0);

  t0 = Clock::now();
  blend_votes(votes);
  stats_.poisson_s += seconds_since(t0);

  t0 = Clock::now();
  compute_target_features(scale);
  stats_.discs_s += seconds_since(t0);
  t0 = Clock::now();
  update_nnf_distances(scale.discs, scale.nnf, threads_);
  stats_.search_s += seconds_since(t0);
  const double energy = scale.nnf.energy();
  stats_.energies.push_back(energy);
  ++stats_.iterations;
  const bool converged =
      std::abs(previous_energy - energy) < options_.energy_tolerance * previous_energy;
  previous_energy = energy;
  return converged;
}

// Source discs matched for the first time at this scale, truncated from their maps.
void SurfaceInpainter::truncate_new_source_discs(Scale& scale) const {
  std::vector<int> new_sources;
  for (size_t t = 0; t < scale.discs.target.size(); ++t) {
    const int s = scale.nnf.source[t];
    if (!scale.source_disc_ready[s]) {
      scale.source_disc_ready[s] = 1;
      new_sources.push_back(s);
    }
  }
  parallel_ranges(static_cast<int>(new_sources.size()), threads_, 32, [&](int begin, int end, int) {
    for (int i = begin; i < end; ++i) {
      const int s = new_sources[static_cast<size_t>(i)];
      scale.source_discs[s] =
          truncate_disc(maps_[scale.discs.source[s]], input_.mesh, topology_, scale.radius);
    }
  });
}

// Every target disc votes its match, turned by its rotation; on a failure of the voter, the CPU
// votes (for this and every later vote).
VoteResult SurfaceInpainter::vote(const Scale& scale) {
  VotingProblem problem;
  problem.mesh = &param_.mesh;
  problem.lab = lab_;
  problem.target_faces = &flags_;
  problem.roi = texels_.roi;
  problem.sigma = static_cast<float>(options_.falloff_sigma_fraction * scale.radius);
  problem.texels_per_unit = static_cast<float>(param_.texels_per_unit);
  problem.cache_key = scale.cache_key;
  for (size_t t = 0; t < scale.discs.target.size(); ++t)
    problem.discs.push_back(
        {&scale.target_discs[t], &scale.source_discs[scale.nnf.source[t]],
         static_cast<float>(2.0 * M_PI * scale.nnf.rotation[t] / options_.sampling.angles)});
  VoteResult votes;
  if (const auto voted = active_->vote(problem, votes); !voted) {
    result_.warnings.push_back("inpainting: " + active_->name() + " voting failed (" +
                               voted.error().message + "); CPU voting");
    active_ = &cpu_voter_;
    (void)active_->vote(problem, votes);  // the CPU voter fails only on what the EGL one took
  }
  stats_.voter = active_->name();
  return votes;
}

// Blends the votes into the target texels by the screened Poisson solve (Eq. 12): colours where
// the weight is enough, gradients everywhere.
void SurfaceInpainter::blend_votes(const VoteResult& votes) {
  const int n = texels_.size();
  std::vector<float> weight(static_cast<size_t>(n), 0.0f);
  std::vector<Eigen::Vector3f> colour(static_cast<size_t>(n)), gx(static_cast<size_t>(n)),
      gy(static_cast<size_t>(n));
  for (int t = 0; t < n; ++t) {
    const cv::Point p = texels_.atlas[t] - texels_.roi.tl();
    const float w = votes.weight.at<float>(p);
    weight[t] = w > 1e-3f ? 1.0f : 0.0f;
    const cv::Vec3f c = votes.colour.at<cv::Vec3f>(p), x = votes.grad_x.at<cv::Vec3f>(p),
                    y = votes.grad_y.at<cv::Vec3f>(p);
    colour[t] = {c[0], c[1], c[2]};
    gx[t] = {x[0], x[1], x[2]};
    gy[t] = {y[0], y[1], y[2]};
  }
  write_lab(screened_poisson(texels_, weight, colour, gx, gy, anchor_,
                             {options_.poisson_gradient_weight, 1e-6f}));
}

InpaintResult SurfaceInpainter::finish() {
  if (!filled_) return std::move(result_);  // nothing to inpaint: the input as it was
  // The charts, and the bled ring around the source faces (bilinear taps at their edges).
  std::vector<cv::Point> written = bled_;
  written.insert(written.end(), texels_.atlas.begin(), texels_.atlas.end());
  if (!written.empty()) {
    cv::Mat lab_px(1, static_cast<int>(written.size()), CV_32FC3), bgr_px;
    for (size_t i = 0; i < written.size(); ++i)
      lab_px.at<cv::Vec3f>(0, static_cast<int>(i)) = lab_.at<cv::Vec3f>(written[i]);
    cv::cvtColor(lab_px, bgr_px, cv::COLOR_Lab2BGR);
    for (size_t i = 0; i < written.size(); ++i) {
      const cv::Vec3f c = bgr_px.at<cv::Vec3f>(0, static_cast<int>(i)) * 255.0f;
      param_.mesh.texture.at<cv::Vec3b>(written[i]) =
          cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                    cv::saturate_cast<uchar>(c[2]));
    }
  }
  result_.mesh = std::move(param_.mesh);
  return std::move(result_);
}

}  // namespace

InpaintResult inpaint_surface(const TexturedMesh& input, const InpaintOptions& options,
                              DiscVoter* voter) {
  SurfaceInpainter inpainter(input, options, voter);
  if (!inpainter.initialise()) return inpainter.finish();
  if (inpainter.start_search()) {
    for (const double radius : inpainter.radii()) inpainter.step(radius);
    inpainter.end_search();
  }
  return inpainter.finish();
}

}  // namespace cs

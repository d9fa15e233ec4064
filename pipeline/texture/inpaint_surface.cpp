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

InpaintResult inpaint_surface(const TexturedMesh& input, const InpaintOptions& options,
                              DiscVoter* voter) {
  InpaintResult result;
  result.mesh = input;
  const auto& flags = input.ill_textured;
  if (flags.empty()) return result;
  if (const std::string problem = validate(input); !problem.empty()) {
    result.warnings.push_back("inpainting skipped: " + problem);
    return result;
  }
  if (static_cast<Eigen::Index>(flags.size()) != input.mesh.F.rows()) {
    result.warnings.push_back("inpainting skipped: ill_textured does not have one flag per face");
    return result;
  }
  const TriMesh& mesh = input.mesh;
  double total_area = 0, target_area = 0;
  int target_faces = 0;
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const double a = face_area(mesh, f);
    total_area += a;
    if (flags[f]) {
      target_area += a;
      ++target_faces;
    }
  }
  if (target_faces == 0) return result;
  InpaintStats& stats = result.stats;
  stats.target_faces = target_faces;
  stats.inpainted_fraction = total_area > 0 ? target_area / total_area : 0;

  auto t0 = Clock::now();
  TargetParameterization param =
      parameterize_target(input, flags, options.free_rect, options.parameterization);
  stats.parameterization_s = seconds_since(t0);
  for (auto& w : param.warnings) result.warnings.push_back(w);
  if (param.charts.empty()) {
    result.warnings.push_back("inpainting skipped: no charts for the target region");
    return result;
  }
  stats.charts = static_cast<int>(param.charts.size());
  stats.texels_per_unit = param.texels_per_unit;

  cv::Mat lab = bgr_to_lab(param.mesh.texture);
  const std::vector<cv::Point> bled = bleed_source_texels(param.mesh, flags, lab, 3);
  const SurfaceTexture surface{&param.mesh, lab};
  t0 = Clock::now();
  const TargetTexels texels = target_texels(param, flags, surface);
  stats.target_texels = texels.size();
  Eigen::Vector3f anchor(50, 0, 0);
  {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    int count = 0;
    for (int t = 0; t < texels.size(); ++t)
      if (texels.fixed[t]) {
        sum += texels.fixed_lab[t];
        ++count;
      }
    if (count)
      anchor = sum / static_cast<float>(count);
    else
      result.warnings.push_back(
          "inpainting: the target has no boundary with the source; grey fill");
  }
  auto write_lab = [&](const std::vector<Eigen::Vector3f>& values) {
    for (int t = 0; t < texels.size(); ++t)
      lab.at<cv::Vec3f>(texels.atlas[t]) = cv::Vec3f(values[t][0], values[t][1], values[t][2]);
  };
  write_lab(poisson_fill(texels, anchor));
  stats.poisson_s += seconds_since(t0);

  bool search = !options.poisson_only;
  if (search && stats.inpainted_fraction > options.max_target_fraction) {
    result.warnings.push_back("inpainting: target covers " +
                              std::to_string(static_cast<int>(100 * stats.inpainted_fraction)) +
                              "% of the surface; Poisson fill only");
    search = false;
  }
  if (search) {
    const SurfaceTopology topology = surface_topology(mesh);
    const int threads = resolve_threads(options.threads);
    CpuDiscVoter cpu_voter(threads);
    DiscVoter* active = voter;
    if (!active) {
      result.warnings.push_back("inpainting: no GPU voter; voting on the CPU");
      active = &cpu_voter;
    }
    // Between votes only target texels change; if none is read by a source face, each scale's
    // votes may share what a voter derives from its discs.
    const bool cacheable =
        !target_texels_meet_source_reads(param.mesh, flags, texels, lab.cols, lab.rows);
    std::mt19937 rng(options.seed);
    const DiscSampling& sampling = options.sampling;
    const int nv = static_cast<int>(mesh.V.rows());
    std::vector<int> previous_match(static_cast<size_t>(nv), -1);  // source vertex per target
    bool any_source = false;
    // One exponential map per vertex at r_max (vertices only); every scale truncates it.
    t0 = Clock::now();
    const double radius_max = options.radius_max_edges * topology.mean_edge;
    std::vector<GeodesicDisc> maps(static_cast<size_t>(nv));
    parallel_ranges(nv, threads, 256, [&](int begin, int end, int) {
      for (int v = begin; v < end; ++v)
        maps[v] = geodesic_polar_map(mesh, topology, v, radius_max, false);
    });
    stats.discs_s += seconds_since(t0);
    for (double r_edges = options.radius_max_edges; r_edges >= options.radius_min_edges - 1e-9;
         r_edges -= std::max(options.radius_step_edges, 1e-3)) {
      const double radius = r_edges * topology.mean_edge;
      t0 = Clock::now();
      DiscFeatureSet discs;
      discs.sampling = sampling;
      discs.source_of_vertex.assign(static_cast<size_t>(nv), -1);
      discs.target_of_vertex.assign(static_cast<size_t>(nv), -1);
      const size_t stride = static_cast<size_t>(discs.stride());
      const size_t ring = static_cast<size_t>(discs.ring_stride());
      // Classify every vertex's disc, per chunk of vertices; chunks are joined in vertex order.
      constexpr int kChunk = 128;
      struct ChunkDiscs {
        std::vector<int> source, target;
        std::vector<float> source_features;
        std::vector<GeodesicDisc> target_discs;
        std::vector<std::vector<SurfacePoint>> target_samples;
      };
      std::vector<ChunkDiscs> chunks(static_cast<size_t>((nv + kChunk - 1) / kChunk));
      parallel_ranges(nv, threads, kChunk, [&](int begin, int end, int) {
        ChunkDiscs& out = chunks[static_cast<size_t>(begin / kChunk)];
        for (int v = begin; v < end; ++v) {
          GeodesicDisc disc = truncate_disc(maps[v], mesh, topology, radius);
          std::vector<SurfacePoint> samples = disc_sample_points(disc, sampling);
          bool touches = false, all_source = true;
          for (const auto& s : samples) {
            if (s.face < 0)
              all_source = false;
            else if (flags[s.face])
              touches = true;
          }
          for (size_t i = 0; i < disc.faces.size() && !touches; ++i) {
            if (!flags[disc.face_ids[i]]) continue;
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
            disc_features(surface, samples, sampling, radius, param.texels_per_unit,
                          out.source_features.data() + (out.source.size() - 1) * stride);
          }
        }
      });
      std::vector<GeodesicDisc> target_discs;
      std::vector<std::vector<SurfacePoint>> target_samples;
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
          target_discs.push_back(std::move(c.target_discs[i]));
          target_samples.push_back(std::move(c.target_samples[i]));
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
          const bool valid = target_samples[t][i].face >= 0;
          discs.target_weight[t * samples_per_disc + i] = valid ? 1.0f : 0.0f;
          if (!valid) discs.target_all_valid[t] = 0;
        }
      auto compute_target_features = [&] {
        discs.target_features.resize(discs.target.size() * stride);
        discs.target_ring_sums.resize(discs.target.size() * ring);
        parallel_ranges(
            static_cast<int>(discs.target.size()), threads, 32, [&](int begin, int end, int) {
              for (size_t t = static_cast<size_t>(begin); t < static_cast<size_t>(end); ++t) {
                disc_features(surface, target_samples[t], sampling, radius, param.texels_per_unit,
                              discs.target_features.data() + t * stride);
                disc_ring_sums(discs.target_features.data() + t * stride, sampling,
                               discs.target_ring_sums.data() + t * ring);
              }
            });
      };
      compute_target_features();
      stats.discs_s += seconds_since(t0);
      if (discs.source.empty() || discs.target.empty()) continue;
      any_source = true;
      ++stats.scales;
      stats.target_discs.push_back(static_cast<int>(discs.target.size()));
      stats.source_discs.push_back(static_cast<int>(discs.source.size()));
      // Source discs the votes read, truncated from the maps on first use at this scale.
      std::vector<GeodesicDisc> source_discs(discs.source.size());
      std::vector<std::uint8_t> source_disc_ready(discs.source.size(), 0);
      const std::uint64_t cache_key = cacheable ? new_voting_cache_key() : 0;

      t0 = Clock::now();
      NearestNeighbourField nnf;
      nnf.source.assign(discs.target.size(), -1);
      for (size_t t = 0; t < discs.target.size(); ++t) {
        const int q = previous_match[discs.target[t]];
        if (q >= 0) nnf.source[t] = discs.source_of_vertex[q];
      }
      initialise_nnf(discs, nnf, rng);
      stats.search_s += seconds_since(t0);
      double previous_energy = std::numeric_limits<double>::infinity();
      for (int iteration = 0; iteration < options.max_iterations_per_scale; ++iteration) {
        t0 = Clock::now();
        patchmatch_surface(discs, topology.vertex_neighbors, nnf, rng, options.search);
        stats.search_s += seconds_since(t0);

        t0 = Clock::now();
        std::vector<int> new_sources;
        for (size_t t = 0; t < discs.target.size(); ++t) {
          const int s = nnf.source[t];
          if (!source_disc_ready[s]) {
            source_disc_ready[s] = 1;
            new_sources.push_back(s);
          }
        }
        parallel_ranges(
            static_cast<int>(new_sources.size()), threads, 32, [&](int begin, int end, int) {
              for (int i = begin; i < end; ++i) {
                const int s = new_sources[static_cast<size_t>(i)];
                source_discs[s] = truncate_disc(maps[discs.source[s]], mesh, topology, radius);
              }
            });
        VotingProblem problem;
        problem.mesh = &param.mesh;
        problem.lab = lab;
        problem.target_faces = &flags;
        problem.roi = texels.roi;
        problem.sigma = static_cast<float>(options.falloff_sigma_fraction * radius);
        problem.texels_per_unit = static_cast<float>(param.texels_per_unit);
        problem.cache_key = cache_key;
        for (size_t t = 0; t < discs.target.size(); ++t)
          problem.discs.push_back(
              {&target_discs[t], &source_discs[nnf.source[t]],
               static_cast<float>(2.0 * M_PI * nnf.rotation[t] / sampling.angles)});
        VoteResult votes;
        std::string error;
        if (!active->vote(problem, votes, &error)) {
          result.warnings.push_back("inpainting: " + active->name() + " voting failed (" + error +
                                    "); CPU voting");
          active = &cpu_voter;
          active->vote(problem, votes, &error);
        }
        stats.voter = active->name();
        stats.vote_s += seconds_since(t0);

        t0 = Clock::now();
        const int n = texels.size();
        std::vector<float> weight(static_cast<size_t>(n), 0.0f);
        std::vector<Eigen::Vector3f> colour(static_cast<size_t>(n)), gx(static_cast<size_t>(n)),
            gy(static_cast<size_t>(n));
        for (int t = 0; t < n; ++t) {
          const cv::Point p = texels.atlas[t] - texels.roi.tl();
          const float w = votes.weight.at<float>(p);
          weight[t] = w > 1e-3f ? 1.0f : 0.0f;
          const cv::Vec3f c = votes.colour.at<cv::Vec3f>(p), x = votes.grad_x.at<cv::Vec3f>(p),
                          y = votes.grad_y.at<cv::Vec3f>(p);
          colour[t] = {c[0], c[1], c[2]};
          gx[t] = {x[0], x[1], x[2]};
          gy[t] = {y[0], y[1], y[2]};
        }
        write_lab(screened_poisson(texels, weight, colour, gx, gy, anchor,
                                   {options.poisson_gradient_weight, 1e-6f}));
        stats.poisson_s += seconds_since(t0);

        t0 = Clock::now();
        compute_target_features();
        stats.discs_s += seconds_since(t0);
        t0 = Clock::now();
        update_nnf_distances(discs, nnf, threads);
        stats.search_s += seconds_since(t0);
        const double energy = nnf.energy();
        stats.energies.push_back(energy);
        ++stats.iterations;
        const bool converged =
            std::abs(previous_energy - energy) < options.energy_tolerance * previous_energy;
        previous_energy = energy;
        if (converged) break;
      }
      for (size_t t = 0; t < discs.target.size(); ++t)
        previous_match[discs.target[t]] = discs.source[nnf.source[t]];
    }
    if (!any_source)
      result.warnings.push_back("inpainting: no source discs at any radius; Poisson fill only");
  }

  // The charts, and the bled ring around the source faces (bilinear taps at their edges).
  std::vector<cv::Point> written = bled;
  written.insert(written.end(), texels.atlas.begin(), texels.atlas.end());
  if (!written.empty()) {
    cv::Mat lab_px(1, static_cast<int>(written.size()), CV_32FC3), bgr_px;
    for (size_t i = 0; i < written.size(); ++i)
      lab_px.at<cv::Vec3f>(0, static_cast<int>(i)) = lab.at<cv::Vec3f>(written[i]);
    cv::cvtColor(lab_px, bgr_px, cv::COLOR_Lab2BGR);
    for (size_t i = 0; i < written.size(); ++i) {
      const cv::Vec3f c = bgr_px.at<cv::Vec3f>(0, static_cast<int>(i)) * 255.0f;
      param.mesh.texture.at<cv::Vec3b>(written[i]) =
          cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                    cv::saturate_cast<uchar>(c[2]));
    }
  }
  result.mesh = std::move(param.mesh);
  return result;
}

}  // namespace cs

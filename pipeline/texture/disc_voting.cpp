#include "pipeline/texture/disc_voting.h"

#include "pipeline/texture/disc_features.h"
#include "pipeline/texture/parallel_ranges.h"
#include "pipeline/texture/texel_raster.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace cs {

std::uint64_t new_voting_cache_key() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1);
}

namespace {

// Intermediate image of one source disc: premultiplied colour and weight (4 floats per pixel),
// in the source disc's own GPC (the rotation is applied where the target reads it).
struct Intermediate {
  cv::Mat pixels;  // CV_32FC4
  int size = 0;
  float origin = 0;                      // local coordinate of pixel edge 0
  const GeodesicDisc* source = nullptr;  // whose image it holds, at which radius
  float radius = 0;

  // Bilinear read at local coordinates (pixel size h): premultiplied colour and weight; zero
  // where the footprint leaves the image.
  void sample(const Eigen::Vector2f& local, float h, Eigen::Vector3f& colour, float& weight) const {
    const float x = (local.x() - origin) / h - 0.5f, y = (local.y() - origin) / h - 0.5f;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    colour.setZero();
    weight = 0;
    if (x0 < 0 || y0 < 0 || x0 + 1 >= size || y0 + 1 >= size) return;
    const float tx = x - static_cast<float>(x0), ty = y - static_cast<float>(y0);
    const float wts[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
    const cv::Vec4f* r0 = pixels.ptr<cv::Vec4f>(y0) + x0;
    const cv::Vec4f* r1 = pixels.ptr<cv::Vec4f>(y0 + 1) + x0;
    float acc[4];
    for (int k = 0; k < 4; ++k)
      acc[k] = wts[0] * r0[0][k] + wts[1] * r0[1][k] + wts[2] * r1[0][k] + wts[3] * r1[1][k];
    colour = {acc[0], acc[1], acc[2]};
    weight = acc[3];
  }
};

// One CpuDiscVoter::vote: the problem's constants, the sums over the roi and the bands of rows
// that the threads own.
class CpuVote {
 public:
  explicit CpuVote(const VotingProblem& problem)
      : problem_(problem),
        mesh_(*problem.mesh),
        target_faces_(*problem.target_faces),
        W_(problem.lab.cols),
        H_(problem.lab.rows),
        roi_(problem.roi),
        h_(1.0f / problem.texels_per_unit),
        inv_two_sigma2_(1.0f / (2.0f * problem.sigma * problem.sigma)),
        roi_origin_(static_cast<float>(roi_.x), static_cast<float>(roi_.y)),
        num_discs_(static_cast<int>(problem.discs.size())) {
    sum_c_ = cv::Mat(roi_.size(), CV_32FC3, cv::Scalar::all(0));
    sum_gx_ = sum_c_.clone();
    sum_gy_ = sum_c_.clone();
    sum_w_ = cv::Mat(roi_.size(), CV_32F, cv::Scalar(0));
  }

  // Splits the roi into `threads` bands of rows of about equal work.
  void plan_bands(int threads) {
    const std::vector<double> row_work = disc_rows();
    band_start_.assign(static_cast<size_t>(threads) + 1, roi_.height);
    band_start_[0] = 0;
    double total = 0, running = 0;
    std::vector<double> per_row(static_cast<size_t>(roi_.height));
    for (int y = 0; y < roi_.height; ++y) {
      running += row_work[static_cast<size_t>(y)];
      per_row[static_cast<size_t>(y)] = running;
      total += running;
    }
    double cumulative = 0;
    int band = 1;
    for (int y = 0; y < roi_.height && band < threads; ++y) {
      cumulative += per_row[static_cast<size_t>(y)];
      while (band < threads && cumulative >= total * band / threads)
        band_start_[static_cast<size_t>(band++)] = y + 1;
    }
  }

  // Each band of rows renders the intermediate image of every disc that votes in it and adds
  // the disc's votes in disc order; a disc straddling two bands is rendered by both. Rendering
  // and splatting one disc at a time keeps its image in cache.
  void vote_bands(int threads) {
    parallel_ranges(threads, threads, 1, [&](int begin, int end, int) {
      Intermediate image;
      std::vector<Eigen::Vector2f> turned;
      for (int band = begin; band < end; ++band) {
        const int y_lo = band_start_[static_cast<size_t>(band)],
                  y_hi = band_start_[static_cast<size_t>(band) + 1];
        image.source = nullptr;
        for (int d = 0; d < num_discs_; ++d) {
          if (row_hi_[d] < y_lo || row_lo_[d] >= y_hi) continue;
          const VoteDisc& vd = problem_.discs[static_cast<size_t>(d)];
          // Consecutive votes of one source disc share its image (its size and reach come from
          // the target's radius: the scale's).
          if (image.source != vd.source || image.radius != static_cast<float>(vd.target->radius))
            render_intermediate(vd, image, turned);
          splat(vd, image, y_lo, y_hi);
        }
      }
    });
  }

  // Divides the sums by the weight (zeros where nothing voted) and hands them over.
  void finish(VoteResult& result) {
    for (int y = 0; y < roi_.height; ++y)
      for (int x = 0; x < roi_.width; ++x) {
        const float w = sum_w_.at<float>(y, x);
        if (w <= 0) continue;
        sum_c_.at<cv::Vec3f>(y, x) /= w;
        sum_gx_.at<cv::Vec3f>(y, x) /= w;
        sum_gy_.at<cv::Vec3f>(y, x) /= w;
      }
    result.colour = sum_c_;
    result.grad_x = sum_gx_;
    result.grad_y = sum_gy_;
    result.weight = sum_w_;
  }

 private:
  // Per disc, the rows of the roi its target faces cover (row_lo_, row_hi_); returns per row the
  // change of the work there (the intermediate image, ~r^2, spread over the rows it serves).
  std::vector<double> disc_rows() {
    row_lo_.assign(static_cast<size_t>(num_discs_), roi_.height);
    row_hi_.assign(static_cast<size_t>(num_discs_), -1);
    std::vector<double> row_work(static_cast<size_t>(roi_.height) + 1, 0.0);
    for (int d = 0; d < num_discs_; ++d) {
      const GeodesicDisc& dst = *problem_.discs[static_cast<size_t>(d)].target;
      for (int face : dst.face_ids) {
        if (!target_faces_[static_cast<size_t>(face)]) continue;
        for (int k = 0; k < 3; ++k) {
          const float y = texel_of(mesh_, mesh_.face_uv(face, k), W_, H_).y() - roi_origin_.y();
          row_lo_[d] = std::min(row_lo_[d], static_cast<int>(std::floor(y - 0.5f)));
          row_hi_[d] = std::max(row_hi_[d], static_cast<int>(std::ceil(y - 0.5f)));
        }
      }
      row_lo_[d] = std::max(row_lo_[d], 0);
      row_hi_[d] = std::min(row_hi_[d], roi_.height - 1);
      if (row_hi_[d] < row_lo_[d]) continue;
      const double work =
          dst.radius * dst.radius * problem_.texels_per_unit * problem_.texels_per_unit;
      const double per_row = work / (row_hi_[d] - row_lo_[d] + 1);
      row_work[static_cast<size_t>(row_lo_[d])] += per_row;
      row_work[static_cast<size_t>(row_hi_[d]) + 1] -= per_row;
    }
    return row_work;
  }

  // Rasterises D(q) with the atlas's source texels into `out`, sized by D(p)'s radius.
  void render_intermediate(const VoteDisc& vd, Intermediate& out,
                           std::vector<Eigen::Vector2f>& turned) const {
    const float h = h_;
    const GeodesicDisc& src = *vd.source;
    const float radius = static_cast<float>(vd.target->radius);
    const int size = static_cast<int>(std::ceil(2 * radius / h)) + 2;
    const float origin = -0.5f * static_cast<float>(size) * h;
    out.size = size;
    out.origin = origin;
    out.source = &src;
    out.radius = radius;
    // Target texels read within the radius, their +x/+y taps and bilinear footprint a few
    // pixels out.
    const float reach = radius + 4 * h;
    const float reach2 = reach * reach;
    out.pixels.create(size, size, CV_32FC4);
    out.pixels.setTo(cv::Scalar::all(0));
    // D(q)'s coordinates in pixel units.
    turned.resize(src.coords.size());
    for (size_t i = 0; i < src.coords.size(); ++i)
      turned[i] = (src.coords[i] - Eigen::Vector2f(origin, origin)) / h;
    const float centre = -origin / h;  // the disc centre in pixel units
    for (size_t fi = 0; fi < src.faces.size(); ++fi) {
      const Eigen::Vector3i& f = src.faces[fi];
      const Eigen::Vector2f &p0 = turned[f[0]], &p1 = turned[f[1]], &p2 = turned[f[2]];
      {
        // No pixel centre of this face lies within the reach: nothing of it is ever read.
        const float gx = std::max({std::min({p0.x(), p1.x(), p2.x()}) - centre, 0.0f,
                                   centre - std::max({p0.x(), p1.x(), p2.x()})});
        const float gy = std::max({std::min({p0.y(), p1.y(), p2.y()}) - centre, 0.0f,
                                   centre - std::max({p0.y(), p1.y(), p2.y()})});
        if ((gx * gx + gy * gy) * h * h > (reach + h) * (reach + h)) continue;
      }
      const int face = src.face_ids[fi];
      // A source disc's outer ring may hold target faces, whose texels change between votes:
      // the intermediate image carries source texels only, so it can be kept (cache_key).
      if (target_faces_[static_cast<size_t>(face)]) continue;
      const Eigen::Vector2f t0 = texel_of(mesh_, mesh_.face_uv(face, 0), W_, H_);
      const Eigen::Vector2f t1 = texel_of(mesh_, mesh_.face_uv(face, 1), W_, H_);
      const Eigen::Vector2f t2 = texel_of(mesh_, mesh_.face_uv(face, 2), W_, H_);
      rasterise_texels(
          p0, p1, p2, 0, 0, size, size, [&](int x, int y, float b0, float b1, float b2) {
            const float lx = origin + (static_cast<float>(x) + 0.5f) * h;
            const float ly = origin + (static_cast<float>(y) + 0.5f) * h;
            const float r2 = lx * lx + ly * ly;
            if (r2 > reach2) return;  // never read: outside the disc
            const Eigen::Vector2f t = b0 * t0 + b1 * t1 + b2 * t2;
            const Eigen::Vector3f c = bilinear_lab(problem_.lab, t.x(), t.y());
            const float w = std::exp(-r2 * inv_two_sigma2_);
            out.pixels.at<cv::Vec4f>(y, x) = cv::Vec4f(c[0] * w, c[1] * w, c[2] * w, w);
          });
    }
  }

  // Maps a disc's intermediate image onto the target texels of rows [y_lo, y_hi) through D(p)'s
  // coordinates turned by alpha (target angle phi reads source angle phi + alpha) and
  // accumulates.
  void splat(const VoteDisc& vd, const Intermediate& in, int y_lo, int y_hi) {
    const float h = h_;
    const GeodesicDisc& dst = *vd.target;
    const float ca = std::cos(vd.rotation), sa = std::sin(vd.rotation);
    auto turn = [&](const Eigen::Vector2f& x) {
      return Eigen::Vector2f(ca * x.x() - sa * x.y(), sa * x.x() + ca * x.y());
    };
    const float radius = static_cast<float>(dst.radius);
    for (size_t fi = 0; fi < dst.faces.size(); ++fi) {
      const int face = dst.face_ids[fi];
      if (!target_faces_[static_cast<size_t>(face)]) continue;
      const Eigen::Vector3i& f = dst.faces[fi];
      {
        // Wholly beyond the radius: none of its texels votes.
        const Eigen::Vector2f &p0 = dst.coords[f[0]], &p1 = dst.coords[f[1]],
                              &p2 = dst.coords[f[2]];
        const float gx = std::max(
            {std::min({p0.x(), p1.x(), p2.x()}), 0.0f, -std::max({p0.x(), p1.x(), p2.x()})});
        const float gy = std::max(
            {std::min({p0.y(), p1.y(), p2.y()}), 0.0f, -std::max({p0.y(), p1.y(), p2.y()})});
        if (gx * gx + gy * gy > radius * radius * 1.001f) continue;
      }
      const Eigen::Vector2f t0 = texel_of(mesh_, mesh_.face_uv(face, 0), W_, H_) - roi_origin_;
      const Eigen::Vector2f t1 = texel_of(mesh_, mesh_.face_uv(face, 1), W_, H_) - roi_origin_;
      const Eigen::Vector2f t2 = texel_of(mesh_, mesh_.face_uv(face, 2), W_, H_) - roi_origin_;
      const Eigen::Vector2f x0 = turn(dst.coords[f[0]]), x1 = turn(dst.coords[f[1]]),
                            x2 = turn(dst.coords[f[2]]);
      // Affine map texel -> local coordinates on this face: its derivatives give the gradient
      // taps.
      const float det =
          (t1.x() - t0.x()) * (t2.y() - t0.y()) - (t2.x() - t0.x()) * (t1.y() - t0.y());
      if (std::abs(det) < 1e-12f) continue;
      const Eigen::Vector2f dx =
          ((x1 - x0) * (t2.y() - t0.y()) - (x2 - x0) * (t1.y() - t0.y())) / det;
      const Eigen::Vector2f dy =
          ((x2 - x0) * (t1.x() - t0.x()) - (x1 - x0) * (t2.x() - t0.x())) / det;
      rasterise_texels(t0, t1, t2, 0, y_lo, roi_.width, y_hi,
                       [&](int x, int y, float b0, float b1, float b2) {
                         const Eigen::Vector2f local = b0 * x0 + b1 * x1 + b2 * x2;
                         if (local.squaredNorm() > radius * radius) return;
                         Eigen::Vector3f c, cx, cy;
                         float w, wx, wy;
                         in.sample(local, h, c, w);
                         if (w < 1e-6f) return;
                         in.sample(local + dx, h, cx, wx);
                         in.sample(local + dy, h, cy, wy);
                         add_vote(x, y, c, w, cx, wx, cy, wy);
                       });
    }
  }

  // One texel's vote: the tap at the texel (premultiplied colour c, weight w) and its +x/+y taps.
  void add_vote(int x, int y, const Eigen::Vector3f& c, float w, const Eigen::Vector3f& cx,
                float wx, const Eigen::Vector3f& cy, float wy) {
    const Eigen::Vector3f colour = c / w;
    const Eigen::Vector3f gx =
        wx > 1e-6f ? Eigen::Vector3f(cx / wx - colour) : Eigen::Vector3f::Zero();
    const Eigen::Vector3f gy =
        wy > 1e-6f ? Eigen::Vector3f(cy / wy - colour) : Eigen::Vector3f::Zero();
    cv::Vec3f& sc = sum_c_.at<cv::Vec3f>(y, x);
    cv::Vec3f& sx = sum_gx_.at<cv::Vec3f>(y, x);
    cv::Vec3f& sy = sum_gy_.at<cv::Vec3f>(y, x);
    for (int k = 0; k < 3; ++k) {
      sc[k] += c[k];
      sx[k] += w * gx[k];
      sy[k] += w * gy[k];
    }
    sum_w_.at<float>(y, x) += w;
  }

  const VotingProblem& problem_;
  const TexturedMesh& mesh_;
  const std::vector<std::uint8_t>& target_faces_;
  const int W_, H_;
  const cv::Rect roi_;
  const float h_;  // intermediate pixel size, local units
  const float inv_two_sigma2_;
  const Eigen::Vector2f roi_origin_;
  const int num_discs_;
  cv::Mat sum_c_, sum_gx_, sum_gy_, sum_w_;
  std::vector<int> row_lo_, row_hi_;  // per disc: the roi rows its target faces cover
  std::vector<int> band_start_;       // per band its first row, then roi.height
};

}  // namespace

PipelineExpected<void> CpuDiscVoter::vote(const VotingProblem& problem, VoteResult& result) {
  if (!problem.mesh || problem.lab.type() != CV_32FC3 || !problem.target_faces ||
      problem.roi.area() <= 0)
    return pipeline_error(PipelineErrc::kInvalidInput, "cpu voting: incomplete problem");
  const int threads = std::clamp(resolve_threads(threads_), 1, std::max(1, problem.roi.height));
  CpuVote run(problem);
  run.plan_bands(threads);
  run.vote_bands(threads);
  run.finish(result);
  return {};
}

}  // namespace cs

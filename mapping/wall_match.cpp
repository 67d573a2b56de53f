#include "mapping/wall_match.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/pose.hpp"

namespace rescue {
namespace {

constexpr float kNearWall = 0.3f;  // likelihood of a point about 1.5 sigma from a wall

// The point turned by the angle whose cosine and sine are c, s about the pivot, then shifted
// by t (world x, y, m).
Eigen::Vector2f turned(const Eigen::Vector2f& p, float c, float s, const Eigen::Vector2f& pivot,
                       const Eigen::Vector2f& t) {
  const float dx = p.x() - pivot.x(), dy = p.y() - pivot.y();
  return {c * dx - s * dy + pivot.x() + t.x(), s * dx + c * dy + pivot.y() + t.y()};
}

}  // namespace

WallMatcher::WallMatcher(const Eigen::Vector2d& origin_m, const Eigen::Vector2d& size_m,
                         const WallMatchParams& params)
    : params_(params), origin_m_(origin_m) {
  if (!(params.resolution_m > 0.0) || !(size_m.x() > 0.0) || !(size_m.y() > 0.0) ||
      params.settle_points < 1 || params.settle_points > 255 || !(params.sigma_m > 0.0) ||
      !(params.step_m > 0.0) || !(params.step_deg > 0.0) || params.max_points < 1 ||
      !(params.unseen_score >= 0.0 && params.unseen_score <= 1.0) || !(params.behind_m >= 0.0)) {
    throw std::invalid_argument(
        "WallMatcher: positive size, resolution, sigma and steps, 1 <= settle_points <= 255, "
        "unseen_score in [0, 1] and behind_m >= 0 expected");
  }
  dims_ = Eigen::Vector2i(int(std::ceil(size_m.x() / params.resolution_m)),
                          int(std::ceil(size_m.y() / params.resolution_m)));
  counts_.assign(size_t(dims_.x()) * size_t(dims_.y()), 0);
  likelihood_.assign(counts_.size(), 0.0f);
  seen_dims_ = (dims_ + Eigen::Vector2i::Ones()) / 2;
  seen_.assign(size_t(seen_dims_.x()) * size_t(seen_dims_.y()), 0);
}

void WallMatcher::wall_points(const std::vector<Eigen::Vector3f>& points_world_m,
                              std::vector<Eigen::Vector2f>& out) const {
  out.clear();
  for (const Eigen::Vector3f& p : points_world_m) {
    if (p.z() >= params_.min_height_m && p.z() <= params_.max_height_m) out.push_back(p.head<2>());
  }
}

float WallMatcher::likelihood(float x_m, float y_m) const {
  // Bilinear between the cells' centres: a smooth field, so that shifts finer than a cell
  // still score apart.
  const float fx = (x_m - float(origin_m_.x())) / float(params_.resolution_m) - 0.5f;
  const float fy = (y_m - float(origin_m_.y())) / float(params_.resolution_m) - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  if (!(x0f >= 0.0f && y0f >= 0.0f && x0f < float(dims_.x() - 1) && y0f < float(dims_.y() - 1))) {
    return 0.0f;
  }
  const size_t x0 = size_t(x0f), y0 = size_t(y0f), w = size_t(dims_.x());
  const float ax = fx - x0f, ay = fy - y0f;
  const float* row0 = &likelihood_[y0 * w + x0];
  const float* row1 = row0 + w;
  return (1.0f - ay) * ((1.0f - ax) * row0[0] + ax * row0[1]) +
         ay * ((1.0f - ax) * row1[0] + ax * row1[1]);
}

long WallMatcher::index(double x_m, double y_m, double side_m, const Eigen::Vector2i& dims) const {
  const double fx = std::floor((x_m - origin_m_.x()) / side_m);
  const double fy = std::floor((y_m - origin_m_.y()) / side_m);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < dims.x() && fy < dims.y())) return -1;
  return long(fy) * long(dims.x()) + long(fx);
}

long WallMatcher::cell(double x_m, double y_m) const {
  return index(x_m, y_m, params_.resolution_m, dims_);
}

long WallMatcher::seen_cell(double x_m, double y_m) const {
  return index(x_m, y_m, 2.0 * params_.resolution_m, seen_dims_);
}

bool WallMatcher::unseen(const Eigen::Vector2f& point_m, const Eigen::Vector2f& camera_m) const {
  const long at = seen_cell(point_m.x(), point_m.y());
  if (at >= 0 && seen_[size_t(at)]) return false;
  // Back along the ray, half a cell at a time: a known wall there hides the point's place.
  const Eigen::Vector2f d = camera_m - point_m;
  const float length_m = d.norm();
  if (!(length_m > 0.0f)) return true;
  const Eigen::Vector2f step = d / length_m * float(0.5 * params_.resolution_m);
  const int n = int(std::min(double(length_m), params_.behind_m) / (0.5 * params_.resolution_m));
  Eigen::Vector2f p = point_m;
  for (int k = 0; k < n; ++k) {
    p += step;
    const long c = cell(p.x(), p.y());
    if (c >= 0 && counts_[size_t(c)] >= params_.settle_points) return false;
  }
  return true;
}

double WallMatcher::mean_score(const std::vector<Eigen::Vector2f>& points_m,
                               const Eigen::Vector2d& pivot_m, double yaw_rad,
                               const Eigen::Vector2d& t_m) const {
  const float c = float(std::cos(yaw_rad)), s = float(std::sin(yaw_rad));
  const Eigen::Vector2f pivot = pivot_m.cast<float>(), t = t_m.cast<float>();
  const float floor = float(params_.unseen_score);
  double sum = 0.0;
  for (size_t i = 0; i < points_m.size(); ++i) {
    const Eigen::Vector2f q = turned(points_m[i], c, s, pivot, t);
    const float l = likelihood(q.x(), q.y());
    sum += unseen_[i] ? std::max(l, floor) : l;
  }
  return points_m.empty() ? 0.0 : sum / double(points_m.size());
}

WallMatch WallMatcher::match(const std::vector<Eigen::Vector2f>& all_points_m,
                             const Eigen::Vector2d& pivot_m,
                             const Eigen::Vector2d& camera_m) const {
  WallMatch out;
  if (all_points_m.empty() || walls_ == 0) return out;
  // Evenly thinned, in the order seen (a frame's rows, so every part of the view keeps some).
  const size_t keep = std::min(all_points_m.size(), size_t(params_.max_points));
  thinned_.resize(keep);
  unseen_.resize(keep);
  for (size_t i = 0; i < keep; ++i) {
    thinned_[i] = all_points_m[i * all_points_m.size() / keep];
    unseen_[i] = unseen(thinned_[i], camera_m.cast<float>());
  }
  const std::vector<Eigen::Vector2f>& points_m = thinned_;
  const double search_rad = deg_to_rad(params_.search_deg);
  const double step_rad = deg_to_rad(params_.step_deg);
  const auto prior = [&](double yaw_rad, const Eigen::Vector2d& t_m) {
    const double share_t = t_m.norm() / std::max(params_.search_m, 1e-9);
    const double share_yaw = yaw_rad / std::max(search_rad, 1e-9);
    return params_.prior_weight * (share_t * share_t + share_yaw * share_yaw);
  };
  struct Candidate {
    double yaw_rad = 0.0;
    Eigen::Vector2d t_m = Eigen::Vector2d::Zero();
    double score = 0.0;
  };
  const double before = mean_score(points_m, pivot_m, 0.0, Eigen::Vector2d::Zero());
  Candidate best{0.0, Eigen::Vector2d::Zero(), before};
  const auto consider = [&](double yaw_rad, const Eigen::Vector2d& t_m) {
    const double score = mean_score(points_m, pivot_m, yaw_rad, t_m) - prior(yaw_rad, t_m);
    if (score > best.score) best = {yaw_rad, t_m, score};
  };
  const int n_t = int(std::floor(params_.search_m / params_.step_m + 1e-9));
  const int n_yaw = int(std::floor(search_rad / step_rad + 1e-9));
  for (int k = -n_yaw; k <= n_yaw; ++k) {
    for (int j = -n_t; j <= n_t; ++j) {
      for (int i = -n_t; i <= n_t; ++i) {
        consider(k * step_rad, Eigen::Vector2d(i * params_.step_m, j * params_.step_m));
      }
    }
  }
  // Three times more at half the step around the best so far (to 6 mm and 0.125 deg).
  double step_t = params_.step_m, step_yaw = step_rad;
  for (int round = 0; round < 3; ++round) {
    step_t *= 0.5, step_yaw *= 0.5;
    const Candidate centre = best;
    for (int k = -1; k <= 1; ++k) {
      for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
          if (i == 0 && j == 0 && k == 0) continue;
          consider(centre.yaw_rad + k * step_yaw,
                   centre.t_m + Eigen::Vector2d(i * step_t, j * step_t));
        }
      }
    }
  }
  // The points near walls at the best correction, in proportion to all the frame's.
  const float c = float(std::cos(best.yaw_rad)), s = float(std::sin(best.yaw_rad));
  const Eigen::Vector2f pivot = pivot_m.cast<float>(), t = best.t_m.cast<float>();
  int near = 0;
  for (const Eigen::Vector2f& p : points_m) {
    const Eigen::Vector2f q = turned(p, c, s, pivot, t);
    near += likelihood(q.x(), q.y()) >= kNearWall;
  }
  out.matches = int(std::lround(double(near) * double(all_points_m.size()) / double(keep)));
  out.score_before = before;
  out.score_after = mean_score(points_m, pivot_m, best.yaw_rad, best.t_m);
  out.accepted = out.matches >= params_.min_matches && best.score - before >= params_.min_gain;
  if (out.accepted) {
    out.dx_m = best.t_m.x();
    out.dy_m = best.t_m.y();
    out.dyaw_rad = best.yaw_rad;
  }
  return out;
}

void WallMatcher::stamp(int x, int y) {
  const int r = int(std::ceil(3.0 * params_.sigma_m / params_.resolution_m));
  const double inv = 1.0 / (2.0 * params_.sigma_m * params_.sigma_m);
  for (int j = std::max(0, y - r); j <= std::min(dims_.y() - 1, y + r); ++j) {
    for (int i = std::max(0, x - r); i <= std::min(dims_.x() - 1, x + r); ++i) {
      const double d_m = params_.resolution_m * std::hypot(double(i - x), double(j - y));
      float& l = likelihood_[size_t(j) * size_t(dims_.x()) + size_t(i)];
      l = std::max(l, float(std::exp(-d_m * d_m * inv)));
    }
  }
}

bool WallMatcher::joins(const WallMatch& m) const {
  return m.matches < params_.min_matches ||
         (std::hypot(m.dx_m, m.dy_m) <= params_.join_within_m &&
          rad_to_deg(std::abs(m.dyaw_rad)) <= params_.join_within_deg);
}

void WallMatcher::move(const WallMatch& m, const Eigen::Vector2d& pivot_m,
                       std::vector<Eigen::Vector2f>& points_m) {
  const float c = float(std::cos(m.dyaw_rad)), s = float(std::sin(m.dyaw_rad));
  const Eigen::Vector2f pivot = pivot_m.cast<float>();
  const Eigen::Vector2f t = Eigen::Vector2d(m.dx_m, m.dy_m).cast<float>();
  for (Eigen::Vector2f& p : points_m) p = turned(p, c, s, pivot, t);
}

void WallMatcher::add(const std::vector<Eigen::Vector2f>& points_m) {
  for (const Eigen::Vector2f& p : points_m) {
    const long i = cell(p.x(), p.y());
    if (i < 0) continue;
    seen_[size_t(seen_cell(p.x(), p.y()))] = 1;
    std::uint8_t& n = counts_[size_t(i)];
    if (n >= params_.settle_points) continue;
    if (++n == params_.settle_points) {
      ++walls_;
      stamp(int(i % dims_.x()), int(i / dims_.x()));
    }
  }
}

void WallMatcher::observe(const Eigen::Vector2d& from_m,
                          const std::vector<Eigen::Vector2f>& ends_m) {
  // Each ray sampled every half seen cell, stopping 2 sigma short of its end (a wall's face
  // there comes from depth noise that far either side).
  const double step_m = params_.resolution_m;
  for (const Eigen::Vector2f& end : ends_m) {
    const Eigen::Vector2d d = end.cast<double>() - from_m;
    const double length_m = d.norm() - 2.0 * params_.sigma_m;
    if (!(length_m > 0.0)) continue;
    const Eigen::Vector2d step = d / d.norm() * step_m;
    const int n = int(length_m / step_m);
    Eigen::Vector2d p = from_m;
    for (int k = 0; k <= n; ++k, p += step) {
      if (const long i = seen_cell(p.x(), p.y()); i >= 0) seen_[size_t(i)] = 1;
    }
  }
}

}  // namespace rescue

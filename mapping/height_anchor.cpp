#include "mapping/height_anchor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rescue {

HeightAnchor::HeightAnchor(const Eigen::Vector2d& origin_m, const Eigen::Vector2i& dims,
                           const HeightAnchorParams& params)
    : params_(params), origin_m_(origin_m), dims_(dims) {
  if (dims.x() <= 0 || dims.y() <= 0 || !(params.resolution_m > 0.0) || params.settle_points < 2 ||
      params.keep_points < params.settle_points ||
      params.keep_points > std::numeric_limits<std::uint16_t>::max()) {
    throw std::invalid_argument(
        "HeightAnchor: positive dims and resolution, 2 <= settle_points <= keep_points expected");
  }
  cells_.resize(size_t(dims.x()) * size_t(dims.y()));
}

size_t HeightAnchor::cell_of(const Eigen::Vector3f& p_m) const {
  if (!(p_m.z() <= params_.max_surface_m)) return std::numeric_limits<size_t>::max();
  const int x = int(std::floor((p_m.x() - origin_m_.x()) / params_.resolution_m));
  const int y = int(std::floor((p_m.y() - origin_m_.y()) / params_.resolution_m));
  if (x < 0 || y < 0 || x >= dims_.x() || y >= dims_.y()) {
    return std::numeric_limits<size_t>::max();
  }
  return size_t(y) * size_t(dims_.x()) + size_t(x);
}

bool HeightAnchor::anchors(const Cell& c) const {
  if (c.count < params_.settle_points) return false;
  const double mean = c.sum_m / c.count;
  const double variance = std::max(0.0, double(c.sum_sq_m2) / c.count - mean * mean);
  return variance <= params_.max_spread_m * params_.max_spread_m;
}

bool HeightAnchor::level_anchor(size_t i) const {
  const Cell& c = cells_[i];
  if (!anchors(c)) return false;
  const float mean = c.sum_m / c.count;
  const int x = int(i % size_t(dims_.x())), y = int(i / size_t(dims_.x()));
  constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (const auto& step : kSteps) {
    const int nx = x + step[0], ny = y + step[1];
    if (nx < 0 || ny < 0 || nx >= dims_.x() || ny >= dims_.y()) continue;
    const Cell& n = cells_[size_t(ny) * size_t(dims_.x()) + size_t(nx)];
    if (anchors(n) && std::abs(n.sum_m / n.count - mean) > params_.max_step_m) return false;
  }
  return true;
}

size_t HeightAnchor::anchors() const {
  return size_t(
      std::count_if(cells_.begin(), cells_.end(), [this](const Cell& c) { return anchors(c); }));
}

std::optional<double> HeightAnchor::offset_m(
    const std::vector<Eigen::Vector3f>& points_world_m) const {
  differences_.clear();
  for (const Eigen::Vector3f& p : points_world_m) {
    const size_t i = cell_of(p);
    if (i == std::numeric_limits<size_t>::max() ||
        !(params_.level_only ? level_anchor(i) : anchors(cells_[i]))) {
      continue;
    }
    const float d = p.z() - cells_[i].sum_m / cells_[i].count;
    if (std::abs(d) <= params_.max_offset_m) differences_.push_back(d);
  }
  if (int(differences_.size()) < params_.min_matches) return std::nullopt;
  // The densest 3 cm window of the sorted differences.
  std::sort(differences_.begin(), differences_.end());
  constexpr float kWindowM = 0.03f;
  size_t best_begin = 0, best_end = 0, end = 0;
  for (size_t begin = 0; begin < differences_.size(); ++begin) {
    while (end < differences_.size() && differences_[end] - differences_[begin] <= kWindowM) ++end;
    if (end - begin > best_end - best_begin) best_begin = begin, best_end = end;
  }
  const size_t in_window = best_end - best_begin;
  if (double(in_window) < params_.min_share * double(differences_.size())) return std::nullopt;
  double sum = 0.0;
  for (size_t i = best_begin; i < best_end; ++i) sum += differences_[i];
  return sum / double(in_window);
}

bool HeightAnchor::trusts(bool level, const std::optional<double>& offset_m, double time_s) {
  if (!params_.level_only) return true;
  if (!level) {
    trusted_ = false;
    level_since_s_.reset();
    return false;
  }
  if (!level_since_s_) level_since_s_ = time_s;
  if (!trusted_) {
    trusted_ = (offset_m && std::abs(*offset_m) <= params_.resume_within_m) ||
               time_s - *level_since_s_ >= params_.resume_after_s;
  }
  return trusted_;
}

void HeightAnchor::add(const std::vector<Eigen::Vector3f>& points_world_m) {
  for (const Eigen::Vector3f& p : points_world_m) {
    const size_t i = cell_of(p);
    if (i == std::numeric_limits<size_t>::max()) continue;
    Cell& c = cells_[i];
    if (c.count >= params_.keep_points) continue;
    c.sum_m += p.z();
    c.sum_sq_m2 += p.z() * p.z();
    ++c.count;
  }
}

}  // namespace rescue

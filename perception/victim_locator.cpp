#include "perception/victim_locator.hpp"

#include <algorithm>
#include <cmath>

namespace rescue {

namespace {

// Follows each column of the box's centre up from support_start_share of the box's height
// below it while the surface there is walkable (each support_step_m of it rises at most
// support_max_slope per metre) and unbroken (no row farther than support_jump_m from the one
// below), and calls mark(u, v) for the rows [v0, v1) it passed. Columns without depth where
// the walk starts, or with the box near the image's bottom, are not followed: nothing shows
// what the figure is seen over.
template <typename Mark>
void mark_support(const Box2& box, const DepthImage& depth, const CameraIntrinsics& k,
                  const Transform& T_world_camera, const LocateOptions& o, int u0, int u1, int v0,
                  int v1, Mark mark) {
  if (!o.follow_support || o.support_step_m <= 0) return;
  // Below the box by a share of its height: a box that cuts the figure's lower edge would
  // otherwise start the walk on the figure (a lying one's back, seen from above, is as level
  // as the floor). A precaution: in the small arena's six explorations it changed no run.
  const int below = int(std::ceil(box.y1 + std::max(1.0, o.support_start_share * box.height())));
  if (below >= depth.height || below < v0 + 1) return;
  const auto world_at = [&](int u, int v) -> std::optional<Eigen::Vector3d> {
    const float z = depth.at(u, v);
    if (!(z > 0.0f)) return std::nullopt;
    return T_world_camera * k.back_project(u, v, z);
  };
  for (int u = u0; u < u1; ++u) {
    std::optional<Eigen::Vector3d> previous = world_at(u, below);
    if (!previous) continue;
    Eigen::Vector3d anchor = *previous;
    int pending_from = below;  // rows from the anchor up to this one passed the test
    const auto walkable = [&](const Eigen::Vector3d& d, double tolerance_m) {
      return d.z() <= o.support_max_slope * d.head<2>().norm() + tolerance_m;
    };
    const auto pass_to = [&](int v) {
      for (int w = std::min(pending_from, v1) - 1; w >= std::max(v, v0); --w) mark(u, w);
      pending_from = v;
    };
    int v = below - 1;
    bool face = false;  // the walk met a face: the rows since the anchor are its foot
    for (; v >= v0; --v) {
      const std::optional<Eigen::Vector3d> p = world_at(u, v);
      if (!p || (*p - *previous).norm() > o.support_jump_m) break;
      previous = p;
      const Eigen::Vector3d d = *p - anchor;
      if (d.norm() < o.support_step_m) continue;
      face = !walkable(d, 0.0);
      if (face) break;
      pass_to(v);
      anchor = *p;
    }
    // An edge or the box's top: the rows since the anchor, too few to judge the slope by, are
    // the same surface unless they already rose like a face.
    if (!face && walkable(*previous - anchor, 0.01)) pass_to(v + 1);
  }
}

}  // namespace

std::optional<Location> locate_detection(const Box2& box, const DepthImage& depth,
                                         const CameraIntrinsics& k, const Transform& T_world_camera,
                                         const LocateOptions& o) {
  const float mx = 0.5f * float(1.0 - o.inner_share) * box.width();
  const float my = 0.5f * float(1.0 - o.inner_share) * box.height();
  const int u0 = std::max(0, int(std::floor(box.x0 + mx)));
  const int u1 = std::min(depth.width, int(std::ceil(box.x1 - mx)));
  const int v0 = std::max(0, int(std::floor(box.y0 + my)));
  const int v1 = std::min(depth.height, int(std::ceil(box.y1 - my)));
  struct Point {
    Eigen::Vector3d world;
    double range;
    bool support = false;  // on the surface running up into the box from below it
  };
  std::vector<Point> points;
  // Each central pixel's point (-1: no depth), for the surface walk only.
  std::vector<int> at_pixel;
  if (o.follow_support) at_pixel.assign(size_t(std::max(0, u1 - u0) * std::max(0, v1 - v0)), -1);
  for (int v = v0; v < v1; ++v) {
    for (int u = u0; u < u1; ++u) {
      const float z = depth.at(u, v);
      if (!(z > 0.0f)) continue;
      const Eigen::Vector3d p = k.back_project(u, v, z);
      if (!at_pixel.empty()) at_pixel[size_t((v - v0) * (u1 - u0) + (u - u0))] = int(points.size());
      points.push_back({T_world_camera * p, p.norm()});
    }
  }
  mark_support(box, depth, k, T_world_camera, o, u0, u1, v0, v1, [&](int u, int v) {
    const int i = at_pixel[size_t((v - v0) * (u1 - u0) + (u - u0))];
    if (i >= 0) points[size_t(i)].support = true;
  });
  // Mostly without depth: the victim is nearer than the camera's minimum range or beyond its
  // maximum, and the pixels that have depth belong to something else.
  const int pixels = std::max(0, u1 - u0) * std::max(0, v1 - v0);
  if (int(points.size()) < o.min_points || double(points.size()) < o.min_valid_share * pixels)
    return std::nullopt;
  // The floor: points near the lowest ones in the box (the 5th percentile, against noise).
  std::vector<double> heights;
  for (const Point& p : points) heights.push_back(p.world.z());
  std::nth_element(heights.begin(), heights.begin() + std::ptrdiff_t(heights.size() / 20),
                   heights.end());
  const double floor_z = heights[heights.size() / 20];
  std::erase_if(points, [&](const Point& p) {
    return p.support || p.world.z() < floor_z + o.floor_margin_m;
  });
  // What lies behind the figure (a wall it sits against): the strip just above its box. Points
  // as far as that, or nearly, are background, unless too few would be left.
  std::vector<double> behind;
  const int strip = std::max(2, int(o.background_strip_share * box.height()));
  const int top = std::min(depth.height, int(std::floor(box.y0)));
  for (int v = std::max(0, top - strip); v < top; ++v) {
    for (int u = u0; u < u1; ++u) {
      const float z = depth.at(u, v);
      if (z > 0.0f) behind.push_back(k.back_project(u, v, z).norm());
    }
  }
  if (int(behind.size()) >= o.min_points) {
    std::nth_element(behind.begin(), behind.begin() + std::ptrdiff_t(behind.size() / 2),
                     behind.end());
    const double background = behind[behind.size() / 2] - o.background_margin_m;
    const auto near = std::count_if(points.begin(), points.end(),
                                    [&](const Point& p) { return p.range < background; });
    if (near >= o.min_points) {
      std::erase_if(points, [&](const Point& p) { return p.range >= background; });
    }
  }
  if (int(points.size()) < o.min_points) return std::nullopt;
  // The victim: the densest band of ranges (occluders in front and walls behind are other
  // bands, the figure the largest one in its own box).
  std::sort(points.begin(), points.end(),
            [](const Point& a, const Point& b) { return a.range < b.range; });
  std::vector<size_t> counts(points.size());
  size_t most = 0;
  for (size_t first = 0, last = 0; first < points.size(); ++first) {
    while (last < points.size() && points[last].range <= points[first].range + o.band_m) ++last;
    counts[first] = last - first;
    most = std::max(most, counts[first]);
  }
  // The nearest band holding at least near_band_share of the fullest one's points: a wall
  // seen around a sitting figure may fill more of its box than the figure does.
  size_t best_first = 0, best_count = 0;
  for (size_t first = 0; first < points.size(); ++first) {
    if (double(counts[first]) < o.near_band_share * double(most)) continue;
    // The fullest band starting within one band depth of the first good one.
    best_first = first;
    best_count = counts[first];
    for (size_t next = first + 1;
         next < points.size() && points[next].range <= points[first].range + o.band_m; ++next) {
      if (counts[next] > best_count) best_count = counts[next], best_first = next;
    }
    break;
  }
  const int n = int(best_count);
  if (n < o.min_points) return std::nullopt;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i = best_first; i < best_first + best_count; ++i) sum += points[i].world;
  const Eigen::Vector3d centroid = sum / n;
  const Eigen::Vector3d camera = T_world_camera.translation();
  Location location;
  location.position_m = centroid;
  location.range_m = points[best_first].range;
  location.points = n;
  Eigen::Vector2d along = (centroid - camera).head<2>();
  if (along.norm() < 1e-6) return location;  // straight below the camera: no view direction
  along.normalize();
  const Eigen::Vector2d across(-along.y(), along.x());
  // The middle of the visible extent in the view's horizontal frame.
  std::vector<double> along_m, across_m;
  for (size_t i = best_first; i < best_first + best_count; ++i) {
    const Eigen::Vector2d d = (points[i].world - camera).head<2>();
    along_m.push_back(d.dot(along));
    across_m.push_back(d.dot(across));
  }
  const auto middle = [&](std::vector<double>& x) {
    std::sort(x.begin(), x.end());
    const auto at = [&](double q) { return x[size_t(std::lround(q * double(x.size() - 1)))]; };
    return 0.5 * (at(o.extent_quantile) + at(1.0 - o.extent_quantile));
  };
  location.position_m.head<2>() = camera.head<2>() +
                                  (middle(along_m) + o.surface_to_centre_m) * along +
                                  middle(across_m) * across;
  return location;
}

double observation_weight(const Detection& d, const Location& location, int width, int height) {
  const float margin = 2.0f;  // pixels
  const bool cut = d.box.x0 < margin || d.box.y0 < margin || d.box.x1 > float(width) - margin ||
                   d.box.y1 > float(height) - margin;
  return double(d.score) * (cut ? 0.1 : 1.0) / std::max(1.0, location.range_m);
}

namespace {

double horizontal_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a.head<2>() - b.head<2>()).norm();
}

void absorb(TrackedVictim& into, const TrackedVictim& other) {
  const double w = into.weight + other.weight;
  into.position_m = (into.weight * into.position_m + other.weight * other.position_m) / w;
  into.weight = w;
  if (other.best_score > into.best_score) {
    into.best_score = other.best_score;
    into.best = other.best;
  }
  into.frames.insert(into.frames.end(), other.frames.begin(), other.frames.end());
  std::sort(into.frames.begin(), into.frames.end());
  into.frames.erase(std::unique(into.frames.begin(), into.frames.end()), into.frames.end());
}

}  // namespace

VictimTracker::VictimTracker(const TrackerOptions& options) : options_(options) {}

void VictimTracker::add(const VictimObservation& o) {
  ++observations_;
  TrackedVictim single;
  single.position_m = o.location.position_m;
  single.weight = std::max(1e-3, o.weight > 0 ? o.weight : double(o.detection.score));
  single.best_score = o.detection.score;
  single.best = o;
  single.frames = {o.frame};
  TrackedVictim* nearest = nullptr;
  double best = options_.merge_radius_m;
  for (TrackedVictim& t : tracks_) {
    const double d = horizontal_distance(t.position_m, o.location.position_m);
    if (d <= best) best = d, nearest = &t;
  }
  if (nearest) {
    absorb(*nearest, single);
  } else {
    tracks_.push_back(std::move(single));
  }
}

std::vector<TrackedVictim> VictimTracker::victims() const {
  std::vector<TrackedVictim> merged = tracks_;
  // Tracks that drifted together are one victim: merge the nearest pair until none is close.
  for (;;) {
    size_t a = 0, b = 0;
    double best = options_.merge_radius_m;
    for (size_t i = 0; i < merged.size(); ++i)
      for (size_t j = i + 1; j < merged.size(); ++j) {
        const double d = horizontal_distance(merged[i].position_m, merged[j].position_m);
        if (d <= best) best = d, a = i, b = j;
      }
    if (a == b) break;
    absorb(merged[a], merged[b]);
    merged.erase(merged.begin() + std::ptrdiff_t(b));
  }
  std::erase_if(merged, [&](const TrackedVictim& t) {
    return int(t.frames.size()) < options_.min_observations;
  });
  return merged;
}

VictimScore score_victims(const std::vector<Eigen::Vector3d>& found,
                          const std::vector<Eigen::Vector3d>& truth, double match_radius_m) {
  VictimScore s;
  s.true_count = int(truth.size());
  struct Pair {
    double d;
    int f, t;
  };
  std::vector<Pair> pairs;
  for (size_t f = 0; f < found.size(); ++f)
    for (size_t t = 0; t < truth.size(); ++t) {
      const double d = horizontal_distance(found[f], truth[t]);
      if (d <= match_radius_m) pairs.push_back({d, int(f), int(t)});
    }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<bool> f_used(found.size(), false), t_used(truth.size(), false);
  for (const Pair& p : pairs) {
    if (f_used[size_t(p.f)] || t_used[size_t(p.t)]) continue;
    f_used[size_t(p.f)] = t_used[size_t(p.t)] = true;
    s.matches.push_back({p.f, p.t, p.d});
  }
  std::sort(s.matches.begin(), s.matches.end(),
            [](const VictimMatch& a, const VictimMatch& b) { return a.truth < b.truth; });
  s.found = int(s.matches.size());
  for (size_t f = 0; f < found.size(); ++f)
    if (!f_used[f]) s.unmatched_found.push_back(int(f));
  s.false_victims = int(s.unmatched_found.size());
  for (const VictimMatch& m : s.matches) {
    s.mean_error_m += m.error_m / std::max(1, s.found);
    s.max_error_m = std::max(s.max_error_m, m.error_m);
  }
  return s;
}

}  // namespace rescue

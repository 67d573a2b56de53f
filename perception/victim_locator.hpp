#pragma once
// Victims in the world: a detection's box placed with the depth image, detections of one
// victim merged across frames, and the found victims scored against the true ones.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "engine/camera_intrinsics.hpp"
#include "engine/image.hpp"
#include "engine/pose.hpp"
#include "perception/detection.hpp"

namespace rescue {

struct LocateOptions {
  double inner_share = 0.5;      // the central share of the box's width and height used
  double floor_margin_m = 0.04;  // points this close above the box's lowest ones are floor
  double band_m = 0.4;           // the victim: a band of ranges this deep...
  double near_band_share = 0.5;  // ...the nearest with this share of the fullest band's points
  // The background: the median range in a strip above the box, this share of its height tall;
  // points within background_margin_m of it or beyond are not the victim.
  double background_strip_share = 0.1;
  double background_margin_m = 0.1;
  int min_points = 12;           // fewer: not located
  double min_valid_share = 0.5;  // fewer of the box's central pixels with depth: not located
  // The visible extent's ends (along the view and across it): these quantiles of the band's
  // points, past stray pixels.
  double extent_quantile = 0.02;
  // The figure's centre lies about this far behind its visible surface (m, horizontally).
  double surface_to_centre_m = 0.1;
  // With follow_support, the surface the figure lies on or is seen over (floor, a ramp, a
  // platform's edge in front of it), followed up each column from support_start_share of the
  // box's height below it: while each support_step_m of it rises at most support_max_slope per
  // metre and no row jumps more than support_jump_m, it is that surface, not the figure. Off
  // by default (`rescue mission --locate-support`): with it the small arena's explorations,
  // which keep clear of the victims found, covered less (README "Victim search").
  bool follow_support = false;
  double support_step_m = 0.03;
  double support_start_share = 0.15;
  double support_max_slope = 0.6;
  double support_jump_m = 0.2;
};

struct Location {
  Eigen::Vector3d position_m;  // world frame
  double range_m = 0;          // of the victim's surface from the camera
  int points = 0;              // depth pixels that placed it
};

// Places a detection (box in the depth image's pixels) in the world: the valid depth pixels in
// the box's centre are back-projected through T_world_camera; those just above the lowest
// (the floor around the victim) are dropped, with follow_support so is the surface that runs up
// into the box from below it (the floor in front, or a ramp's or platform's edge the figure is
// seen over), and so
// are those about as far as what the strip just above the box shows (a wall behind the
// figure); the densest band_m of the rest's ranges is
// the victim (occluders in front and walls behind are other bands), and the middle of its visible
// extent (horizontally, along the view and across it), pushed back by surface_to_centre_m
// along the view, is the victim's position. The extent, not the centroid: an upright torso
// gives many more pixels than the legs stretched out on the floor.
// nullopt when too few pixels have depth (the victim nearer or farther than the camera's range).
std::optional<Location> locate_detection(const Box2& box, const DepthImage& depth,
                                         const CameraIntrinsics& intrinsics,
                                         const Transform& T_world_camera,
                                         const LocateOptions& options = {});

struct VictimObservation {
  Detection detection;  // camera pixels
  std::int64_t frame = 0;
  double time_s = 0;
  Location location;
  double weight = 0;  // in the victim's mean position; 0: the detection's score
};

// An observation's weight: its score, less for far views (depth noise grows with range) and
// much less for boxes cut by the image's edge (their visible part is off the figure's centre).
double observation_weight(const Detection& detection, const Location& location, int image_width,
                          int image_height);

struct TrackedVictim {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // weighted mean (world frame)
  double weight = 0;                                     // sum of the weights
  float best_score = 0;
  VictimObservation best;  // the observation with the best score
  std::vector<std::int64_t> frames;
};

struct TrackerOptions {
  // Horizontal: an observation this near a victim is that victim (a lying figure seen from
  // its head and from its feet is placed up to ~0.5 m apart).
  double merge_radius_m = 0.6;
  int min_observations = 3;  // a victim is reported when seen in this many frames
};

// Merges located observations across frames into victims. Deterministic: the same
// observations in the same order give the same victims.
class VictimTracker {
 public:
  explicit VictimTracker(const TrackerOptions& options = {});
  void add(const VictimObservation& observation);
  void add_unlocated() { ++unlocated_; }
  // Victims seen in at least min_observations frames, after merging any two whose positions
  // ended within merge_radius_m of each other.
  std::vector<TrackedVictim> victims() const;
  // All tracks, confirmed or not.
  const std::vector<TrackedVictim>& tracks() const { return tracks_; }
  int unlocated() const { return unlocated_; }
  int observations() const { return observations_; }

 private:
  TrackerOptions options_;
  std::vector<TrackedVictim> tracks_;
  int unlocated_ = 0, observations_ = 0;
};

struct VictimMatch {
  int found = -1, truth = -1;  // indices
  double error_m = 0;          // horizontal
};

struct VictimScore {
  int true_count = 0, found = 0, false_victims = 0;
  double mean_error_m = 0, max_error_m = 0;
  std::vector<VictimMatch> matches;  // one per true victim found
  std::vector<int> unmatched_found;  // false victims
};

// Pairs found and true victims (horizontal positions), nearest pairs first, each at most once
// and only within match_radius_m; the rest of the found ones are false victims.
VictimScore score_victims(const std::vector<Eigen::Vector3d>& found_m,
                          const std::vector<Eigen::Vector3d>& truth_m, double match_radius_m);

}  // namespace rescue

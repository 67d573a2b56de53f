#include "app/victim_mapper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

#include "app/image_files.hpp"
#include "perception/dgcnn.hpp"

namespace rescue {

Eigen::Vector3d victim_centre(const VictimTruth& victim) {
  return victim.figure.T_world_figure * victim.figure.box_centre_m;
}

VictimMapper::VictimMapper(const VictimMapOptions& options)
    : options_(options), detector_(VictimDetector::load(options.model)), tracker_(options.tracker) {
  set_torch_threads(options.threads);
}

bool VictimMapper::due(const CameraFrame& frame) const {
  return frame.index % std::max(1, options_.every_n_frames) == 0;
}

void VictimMapper::observe(const CameraFrame& frame, const CameraIntrinsics& intrinsics,
                           const Transform& T_world_camera) {
  if (frame.color.empty() || !due(frame)) return;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Detection> found = detector_.detect(frame.color, options_.min_score);
  detect_ms_ +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++detector_runs_;
  last_detections_ = found;
  if (found.empty()) return;
  SeenFrame seen;
  for (const Detection& d : found) {
    ++detections_;
    const std::optional<Location> at =
        locate_detection(d.box, frame.depth, intrinsics, T_world_camera, options_.locate);
    seen.detections.push_back(d);
    seen.located.push_back(at.has_value());
    if (!at) {
      tracker_.add_unlocated();
      continue;
    }
    tracker_.add({d, frame.index, frame.time_s, *at,
                  observation_weight(d, *at, frame.color.width, frame.color.height)});
  }
  seen.color = frame.color;
  frames_[frame.index] = std::move(seen);
  keep_best_frames();
}

std::vector<Eigen::Vector3d> VictimMapper::found_positions() const {
  std::vector<Eigen::Vector3d> positions;
  for (const TrackedVictim& v : tracker_.victims()) positions.push_back(v.position_m);
  return positions;
}

std::vector<TrackedVictim> VictimMapper::unconfirmed() const {
  const std::vector<TrackedVictim> victims = tracker_.victims();
  std::vector<TrackedVictim> open;
  for (const TrackedVictim& t : tracker_.tracks()) {
    if (int(t.frames.size()) >= options_.tracker.min_observations) continue;
    if (std::any_of(victims.begin(), victims.end(), [&](const TrackedVictim& v) {
          return (v.position_m - t.position_m).head<2>().norm() < options_.tracker.merge_radius_m;
        })) {
      continue;
    }
    open.push_back(t);
  }
  return open;
}

void VictimMapper::keep_best_frames() {
  std::set<std::int64_t> wanted;
  for (const TrackedVictim& t : tracker_.tracks()) wanted.insert(t.best.frame);
  std::erase_if(frames_, [&](const auto& entry) { return !wanted.contains(entry.first); });
}

nlohmann::json VictimMapper::report(const ArenaModel& model) const {
  const std::vector<TrackedVictim> victims = tracker_.victims();
  std::vector<Eigen::Vector3d> found, truth;
  for (const TrackedVictim& v : victims) found.push_back(v.position_m);
  for (const VictimTruth& v : model.victims) truth.push_back(victim_centre(v));
  const VictimScore score = score_victims(found, truth, options_.match_radius_m);
  nlohmann::json list = nlohmann::json::array();
  for (size_t i = 0; i < victims.size(); ++i) {
    const TrackedVictim& v = victims[i];
    nlohmann::json entry = {{"id", i},
                            {"position_m", {v.position_m.x(), v.position_m.y(), v.position_m.z()}},
                            {"frames", v.frames.size()},
                            {"frame_list", v.frames},
                            {"confidence", v.best_score},
                            {"best_frame", v.best.frame},
                            {"best_range_m", v.best.location.range_m},
                            {"image", "victims/victim_" + std::to_string(i) + ".png"}};
    entry["true_victim"] = nullptr;
    for (const VictimMatch& m : score.matches) {
      if (m.found != int(i)) continue;
      entry["true_victim"] = model.victims[size_t(m.truth)].victim_index;
      entry["error_m"] = m.error_m;
    }
    list.push_back(entry);
  }
  nlohmann::json missed = nlohmann::json::array();
  for (size_t t = 0; t < model.victims.size(); ++t) {
    const bool hit = std::any_of(score.matches.begin(), score.matches.end(),
                                 [&](const VictimMatch& m) { return m.truth == int(t); });
    if (!hit) missed.push_back(model.victims[t].victim_index);
  }
  const auto horizontal = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a - b).head<2>().norm();
  };
  nlohmann::json unconfirmed_list = nlohmann::json::array();
  for (const TrackedVictim& t : unconfirmed()) {
    nlohmann::json entry = {{"position_m", {t.position_m.x(), t.position_m.y(), t.position_m.z()}},
                            {"frames", t.frames.size()},
                            {"confidence", t.best_score},
                            {"true_victim", nullptr}};
    for (size_t k = 0; k < truth.size(); ++k) {
      if (horizontal(truth[k], t.position_m) < options_.match_radius_m) {
        entry["true_victim"] = model.victims[k].victim_index;
      }
    }
    unconfirmed_list.push_back(entry);
  }
  const DetectorConfig& c = detector_.config();
  return {{"true_count", score.true_count},
          {"found", score.found},
          {"false_victims", score.false_victims},
          {"missed", missed},
          {"mean_error_m", score.mean_error_m},
          {"max_error_m", score.max_error_m},
          {"all_found", score.found == score.true_count},
          {"list", list},
          {"unconfirmed", unconfirmed_list},
          {"min_observations", options_.tracker.min_observations},
          {"detector",
           {{"network", c.name},
            {"input", {c.input_width, c.input_height}},
            {"score_threshold", options_.min_score < 0 ? c.score_threshold : options_.min_score},
            {"every_n_frames", options_.every_n_frames},
            {"threads", options_.threads},
            {"runs", detector_runs_},
            {"detections", detections_},
            {"unlocated_detections", tracker_.unlocated()},
            {"tracks", tracker_.tracks().size()},
            {"ms_per_run", detector_runs_ > 0 ? detect_ms_ / double(detector_runs_) : 0.0}}},
          {"scoring",
           {{"match_radius_m", options_.match_radius_m},
            {"error", "horizontal distance to the figure's bounding-box centre"},
            {"min_frames", options_.tracker.min_observations}}}};
}

void VictimMapper::write_images(const std::filesystem::path& dir) const {
  const std::filesystem::path out = dir / "victims";
  std::filesystem::create_directories(out);
  const std::vector<TrackedVictim> victims = tracker_.victims();
  std::set<std::int64_t> drawn;
  for (size_t i = 0; i < victims.size(); ++i) {
    const TrackedVictim& v = victims[i];
    const auto it = frames_.find(v.best.frame);
    if (it == frames_.end()) continue;
    const ColorImage& color = it->second.color;
    // The crop: the box with a quarter of its size around it, clipped to the image.
    const Box2& b = v.best.detection.box;
    const float mx = 0.25f * b.width(), my = 0.25f * b.height();
    const int x0 = std::clamp(int(b.x0 - mx), 0, color.width - 1);
    const int y0 = std::clamp(int(b.y0 - my), 0, color.height - 1);
    const int x1 = std::clamp(int(std::ceil(b.x1 + mx)), x0 + 1, color.width);
    const int y1 = std::clamp(int(std::ceil(b.y1 + my)), y0 + 1, color.height);
    ColorImage crop(x1 - x0, y1 - y0);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) crop.at(x - x0, y - y0) = color.at(x, y);
    write_color_png(out / ("victim_" + std::to_string(i) + ".png"), crop);
    if (!drawn.insert(v.best.frame).second) continue;
    ColorImage framed = color;
    const SeenFrame& seen = it->second;
    for (size_t d = 0; d < seen.detections.size(); ++d) {
      const Box2& box = seen.detections[d].box;
      char label[48];
      std::snprintf(label, sizeof label, "%.2f%s", double(seen.detections[d].score),
                    seen.located[d] ? "" : " no depth");
      draw_labelled_box(framed, int(box.x0), int(box.y0), int(std::ceil(box.x1)),
                        int(std::ceil(box.y1)),
                        seen.located[d] ? Rgb8{40, 230, 60} : Rgb8{240, 160, 0}, label);
    }
    write_color_png(out / ("frame_" + std::to_string(v.best.frame) + ".png"), framed);
  }
}

}  // namespace rescue

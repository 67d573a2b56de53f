#include "app/semantic_mapper.hpp"

#include <chrono>
#include <cmath>

#include "app/image_files.hpp"
#include "app/seg_dataset_cmd.hpp"
#include "engine/random.hpp"
#include "mapping/point_cloud.hpp"

namespace rescue {

Rgb8 seg_class_colour(int seg_class) {
  switch (seg_class) {
    case 0:
      return {40, 80, 230};  // inclined ramp: blue
    case 1:
      return {220, 30, 30};  // wall: red
    case 2:
      return {240, 120, 200};  // flat ramp: pink
    case 3:
      return {240, 210, 40};  // floor (terrain): yellow
    default:
      return {128, 128, 128};
  }
}

SemanticMapper::SemanticMapper(const SemanticMapOptions& options, const GridSpec& grid)
    : options_(options),
      grid_(grid),
      net_(Segmenter::load(options.model)),
      cloud_(options.spacing_m) {
  set_torch_threads(options.threads);
  // The thread count is per thread for libtorch's OpenMP pool: set it on the worker too.
  if (options.background) {
    worker_ =
        std::make_unique<WorkerThread>([threads = options.threads] { set_torch_threads(threads); });
  }
}

void SemanticMapper::observe(const CameraFrame& frame, const CameraIntrinsics& k,
                             const Transform& T_world_camera) {
  if (points_due(frame)) add_points(frame, k, T_world_camera);
  if (segmentation_due(frame.time_s)) segment_grown(frame.time_s);
}

bool SemanticMapper::points_due(const CameraFrame& frame) const {
  return frame.index % std::max(1, options_.every_n_frames) == 0;
}

void SemanticMapper::add_points(const CameraFrame& frame, const CameraIntrinsics& k,
                                const Transform& T_world_camera) {
  const size_t before = cloud_.points().size();
  add_frame_points(frame, k, T_world_camera, options_.pixel_stride, cloud_);
  for (size_t i = before; i < cloud_.points().size(); ++i) {
    const Eigen::Vector3f& p = cloud_.points()[i].xyz;
    columns_[{int(std::floor(p.x())), int(std::floor(p.y()))}].points.push_back(std::uint32_t(i));
    lo_ = lo_.cwiseMin(p);
    hi_ = hi_.cwiseMax(p);
  }
  predicted_.resize(cloud_.points().size(), kSegIgnore);
}

int SemanticMapper::segment_grown(double time_s) {
  wait();
  next_segment_s_ = time_s + options_.segment_every_s;
  std::vector<Block> blocks;
  for (auto& [key, column] : columns_) {
    const size_t n = column.points.size(), added = n - column.segmented_at;
    if (int(added) >= options_.min_new_points &&
        double(added) >= options_.min_growth * double(column.segmented_at)) {
      blocks.push_back(cut_block(column, key));
    }
  }
  const int cut = int(blocks.size());
  if (!blocks.empty()) segment(std::move(blocks), options_.background);
  return cut;
}

int SemanticMapper::finish() {
  wait();
  std::vector<Block> blocks;
  for (auto& [key, column] : columns_) {
    if (column.points.size() > column.segmented_at) blocks.push_back(cut_block(column, key));
  }
  const int cut = int(blocks.size());
  if (!blocks.empty()) segment(std::move(blocks), false);  // lands before finish() returns
  return cut;
}

void SemanticMapper::wait() {
  if (!in_flight_done_.valid()) return;
  in_flight_done_.get();  // rethrows what the network threw
  for (size_t i = 0; i < in_flight_.blocks.size(); ++i) {
    apply(in_flight_.blocks[i], in_flight_.labels[i]);
  }
  segment_ms_ += in_flight_.ms;
  segmentations_ += in_flight_.blocks.size();
  in_flight_ = {};
}

SemanticMapper::Block SemanticMapper::cut_block(Column& column, const std::pair<int, int>& key) {
  const int n = net_.config().points;
  // One block of the network's size: a random sample of the column's points (the density
  // the network was trained on); the sampled points take the predicted classes.
  Rng rng(derive_seed(std::uint64_t(key.first * 100003 + key.second), "semantic-block") +
          column.points.size());
  Block block;
  block.points = column.points;
  std::vector<std::uint32_t>& sample = block.points;
  for (size_t i = sample.size(); i > 1; --i) {
    std::swap(sample[i - 1], sample[size_t(rng.uniform() * double(i))]);
  }
  block.real = std::min(sample.size(), size_t(n));
  const float cx = float(key.first) + 0.5f, cy = float(key.second) + 0.5f;
  const Eigen::Vector3f extent = (hi_ - lo_).cwiseMax(Eigen::Vector3f::Constant(1e-3f));
  block.features.resize(size_t(n) * kSegFeatures);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud_.points()[sample[size_t(i) % block.real]].xyz;
    const Eigen::Vector3f q = (p - lo_).cwiseQuotient(extent);
    const float f[kSegFeatures] = {p.x() - cx, p.y() - cy, p.z(), q.x(), q.y(), q.z()};
    std::copy_n(f, kSegFeatures, &block.features[size_t(i) * kSegFeatures]);
  }
  sample.resize(block.real);
  column.segmented_at = column.points.size();
  return block;
}

void SemanticMapper::apply(const Block& block, const std::vector<std::uint8_t>& labels) {
  for (size_t i = 0; i < block.real; ++i) predicted_[block.points[i]] = labels[i];
}

void SemanticMapper::segment(std::vector<Block> blocks, bool background) {
  in_flight_.blocks = std::move(blocks);
  // The network reads only the pass's blocks and its own weights, and writes only the pass's
  // labels: safe beside the main thread, which touches neither until wait().
  auto run = [this] {
    const auto t0 = std::chrono::steady_clock::now();
    for (const Block& block : in_flight_.blocks) {
      in_flight_.labels.push_back(net_.predict(block.features));
    }
    in_flight_.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  if (background && worker_) {
    in_flight_done_ = worker_->submit(run);
    return;
  }
  std::promise<void> done;
  try {
    run();
    done.set_value();
  } catch (...) {
    done.set_exception(std::current_exception());
  }
  in_flight_done_ = done.get_future();
  wait();
}

void SemanticMapper::voxel_labels(const OccupancyGrid& grid, std::vector<std::uint8_t>& predicted,
                                  std::vector<std::uint8_t>& truth) const {
  // Votes per voxel, for occupied voxels only.
  std::unordered_map<size_t, std::array<std::uint32_t, 2 * kSegClassCount>> votes;
  const std::vector<LabelledPoint>& points = cloud_.points();
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3i key = grid.key_of(points[i].xyz.cast<double>());
    if (!grid.contains(key) || grid.state(key) != VoxelState::occupied) continue;
    auto& v = votes[grid.index(key)];
    if (predicted_[i] < kSegClassCount) ++v[predicted_[i]];
    if (points[i].label < kSegClassCount) ++v[kSegClassCount + points[i].label];
  }
  predicted.assign(grid.spec().voxel_count(), kSegIgnore);
  truth.assign(grid.spec().voxel_count(), kSegIgnore);
  for (const auto& vote : votes) {
    const auto& v = vote.second;  // not a structured binding: clang 14 cannot capture one
    auto majority = [&](int offset) {
      int best = -1;
      std::uint32_t most = 0;
      for (int c = 0; c < kSegClassCount; ++c) {
        if (v[size_t(offset + c)] > most) most = v[size_t(offset + c)], best = c;
      }
      return best < 0 ? kSegIgnore : std::uint8_t(best);
    };
    predicted[vote.first] = majority(0);
    truth[vote.first] = majority(kSegClassCount);
  }
}

std::vector<std::uint8_t> SemanticMapper::voxel_classes(const OccupancyGrid& grid) const {
  std::vector<std::uint8_t> predicted, truth;
  voxel_labels(grid, predicted, truth);
  return predicted;
}

nlohmann::json SemanticMapper::report(const OccupancyGrid& grid) const {
  std::vector<std::uint8_t> predicted, truth;
  voxel_labels(grid, predicted, truth);
  // Voxels with a true class and a prediction; those with a true class but no sampled point
  // are counted apart.
  std::vector<std::uint8_t> t, p;
  size_t unlabelled = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] >= kSegClassCount) continue;
    if (predicted[i] >= kSegClassCount) {
      ++unlabelled;
      continue;
    }
    t.push_back(truth[i]);
    p.push_back(predicted[i]);
  }
  SegScores s;
  s.add(t, p);
  s.finish();
  nlohmann::json iou = nlohmann::json::object(), confusion = nlohmann::json::array();
  for (int c = 0; c < kSegClassCount; ++c) {
    iou[seg_class_name(c)] = s.iou[c];
    confusion.push_back(std::vector<std::int64_t>(s.confusion[c], s.confusion[c] + kSegClassCount));
  }
  return {{"model", options_.model.filename().string()},
          {"network", net_.config().name},
          {"mean_iou", s.mean_iou},
          {"overall_accuracy", s.overall_accuracy},
          {"iou", iou},
          {"confusion", confusion},
          {"voxels_scored", s.points},
          {"voxels_without_prediction", unlabelled},
          {"points", cloud_.points().size()},
          {"segmentations", segmentations_},
          {"threads", options_.threads},
          {"ms_per_segmentation", segmentations_ ? segment_ms_ / double(segmentations_) : 0.0}};
}

void SemanticMapper::write_exports(const OccupancyGrid& grid,
                                   const std::filesystem::path& dir) const {
  std::vector<std::uint8_t> predicted, truth;
  voxel_labels(grid, predicted, truth);
  PointCloud cloud;
  const Eigen::Vector3i dims = grid.spec().dims;
  // Top-down: per column, the class of its highest labelled occupied voxel, kScale pixels a
  // voxel (as the metric map's top-down view).
  constexpr int kScale = 8;
  ColorImage top(dims.x() * kScale, dims.y() * kScale);
  for (auto& px : top.pixels) px = {128, 128, 128};
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const Eigen::Vector3i key(x, y, z);
        const std::uint8_t c = predicted[grid.index(key)];
        if (c >= kSegClassCount) continue;
        const Eigen::Vector3d centre = grid.centre_of(key);
        const Rgb8 colour = seg_class_colour(c);
        cloud.x_m.push_back(float(centre.x()));
        cloud.y_m.push_back(float(centre.y()));
        cloud.z_m.push_back(float(centre.z()));
        cloud.rgb.insert(cloud.rgb.end(), {colour.r, colour.g, colour.b});
        cloud.labels.push_back(c);
        for (int dv = 0; dv < kScale; ++dv)  // row 0 is the largest y
          for (int du = 0; du < kScale; ++du)
            top.at(x * kScale + du, (dims.y() - 1 - y) * kScale + dv) = colour;
      }
  write_ply(dir / "semantic_map.ply", cloud);
  write_color_png(dir / "semantic_map_top.png", top);
}

}  // namespace rescue

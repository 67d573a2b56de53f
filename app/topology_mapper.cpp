#include "app/topology_mapper.hpp"

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "app/image_files.hpp"
#include "app/semantic_mapper.hpp"
#include "app/truth_map.hpp"
#include "engine/atomic_file.hpp"
#include "perception/seg_dataset.hpp"

namespace rescue {

TopologyBuild build_mission_topology(const OccupancyGrid& grid,
                                     const std::vector<std::uint8_t>& voxel_classes,
                                     const std::vector<Eigen::Vector3d>& track_m,
                                     const TopologyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint8_t> classes = voxel_classes;
  fill_unclassified(grid, classes);
  TopologyBuild build{{},
                      TraversabilityMap::from_maps(grid, classes, options.traversability),
                      find_segments(grid, classes),
                      {},
                      0.0,
                      track_m};
  build.map.mark_driven(track_m, options.track_radius_m);
  build.map.update_margins();
  // Wall cells for the study's wall test: columns holding wall voxels that the traversability
  // also calls obstacles (a lone wall-labelled voxel of noise is neither).
  std::vector<std::uint8_t> walls = class_cells(grid, classes, int(SegClass::wall));
  for (size_t i = 0; i < walls.size(); ++i) walls[i] &= build.map.kind(i) == CellKind::obstacle;
  const Eigen::Vector2d start = track_m.empty() ? Eigen::Vector2d(Eigen::Vector2d::Zero())
                                                : Eigen::Vector2d(track_m.back().head<2>());
  build.topology = build_topology(build.segments, build.map, walls, start, options.graph);
  build.voxel_classes = std::move(classes);
  build.build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return build;
}

namespace {

// How many of the items (anything with a seg_class) there are of each class, every class named.
template <typename Items>
nlohmann::json count_by_class(const Items& items) {
  int counts[kSegClassCount] = {};
  for (const auto& item : items) ++counts[item.seg_class];
  nlohmann::json by_class = nlohmann::json::object();
  for (int c = 0; c < kSegClassCount; ++c) by_class[seg_class_name(c)] = counts[c];
  return by_class;
}

}  // namespace

nlohmann::json nodes_by_class(const Topology& topology) {
  return count_by_class(topology.nodes);
}

nlohmann::json topology_report(const TopologyBuild& build, const ArenaModel& model,
                               const TraversabilityMap& truth) {
  const Topology& t = build.topology;
  size_t crossing = 0, off_truth = 0;
  nlohmann::json not_drivable = nlohmann::json::array();  // node pairs, for looking them up
  for (const TopoEdge& e : t.edges) {
    const Eigen::Vector2d a = t.nodes[size_t(e.a)].position_m.head<2>();
    const Eigen::Vector2d b = t.nodes[size_t(e.b)].position_m.head<2>();
    crossing += crosses_true_wall(model, a, b);
    if (!truth.segment_drivable(a, b)) not_drivable.push_back({e.a, e.b});
  }
  for (const TopoNode& n : t.nodes) off_truth += !truth.free_at(n.position_m.head<2>());
  return {{"nodes", t.nodes.size()},
          {"nodes_by_class", count_by_class(t.nodes)},
          {"edges", t.edges.size()},
          {"edges_crossing_walls", crossing},
          {"edges_not_drivable", not_drivable.size()},
          {"edges_not_drivable_list", not_drivable},
          {"nodes_off_truth", off_truth},
          {"segments", count_by_class(build.segments)},
          {"candidate_edges", t.candidate_edges},
          {"rejected_blocked", t.rejected_blocked},
          {"rejected_crossing_walls", t.rejected_crossing_walls},
          {"kept_near_walls", t.kept_near_walls},
          {"mst_reruns", t.mst_reruns},
          {"floor_cells", t.floor_cells},
          {"floor_cells_covered", t.floor_cells_covered},
          {"connector_nodes", t.connector_nodes},
          {"detours_joined", t.detours_joined},
          {"build_ms", build.build_ms}};
}

namespace {

std::string graphml(const Topology& t) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\">\n"
       "  <key id=\"class\" for=\"node\" attr.name=\"class\" attr.type=\"string\"/>\n"
       "  <key id=\"x\" for=\"node\" attr.name=\"x_m\" attr.type=\"double\"/>\n"
       "  <key id=\"y\" for=\"node\" attr.name=\"y_m\" attr.type=\"double\"/>\n"
       "  <key id=\"z\" for=\"node\" attr.name=\"z_m\" attr.type=\"double\"/>\n"
       "  <key id=\"w\" for=\"edge\" attr.name=\"weight_m\" attr.type=\"double\"/>\n"
       "  <graph id=\"topology\" edgedefault=\"undirected\">\n";
  for (size_t i = 0; i < t.nodes.size(); ++i) {
    const TopoNode& n = t.nodes[i];
    s << "    <node id=\"n" << i << "\"><data key=\"class\">" << seg_class_name(n.seg_class)
      << "</data><data key=\"x\">" << n.position_m.x() << "</data><data key=\"y\">"
      << n.position_m.y() << "</data><data key=\"z\">" << n.position_m.z() << "</data></node>\n";
  }
  for (size_t i = 0; i < t.edges.size(); ++i) {
    const TopoEdge& e = t.edges[i];
    s << "    <edge id=\"e" << i << "\" source=\"n" << e.a << "\" target=\"n" << e.b
      << "\"><data key=\"w\">" << e.weight_m << "</data></edge>\n";
  }
  s << "  </graph>\n</graphml>\n";
  return s.str();
}

}  // namespace

namespace {
constexpr std::string_view kClassesMagic = "rescue-classes/1\n";
}  // namespace

void save_voxel_classes(const std::filesystem::path& path,
                        const std::vector<std::uint8_t>& classes) {
  std::string bytes(kClassesMagic);
  for (int k = 0; k < 8; ++k)
    bytes.push_back(char((std::uint64_t(classes.size()) >> (8 * k)) & 0xff));
  bytes.append(reinterpret_cast<const char*>(classes.data()), classes.size());
  write_file_atomic(path, bytes);
}

std::vector<std::uint8_t> load_voxel_classes(const std::filesystem::path& path,
                                             size_t voxel_count) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the classes file");
  std::string magic(kClassesMagic.size(), '\0');
  unsigned char count_bytes[8] = {};
  in.read(magic.data(), std::streamsize(magic.size()));
  in.read(reinterpret_cast<char*>(count_bytes), 8);
  if (!in || magic != kClassesMagic) {
    throw std::runtime_error(path.string() +
                             ": not a classes file (expected \"rescue-classes/1\")");
  }
  std::uint64_t count = 0;
  for (int k = 0; k < 8; ++k) count |= std::uint64_t(count_bytes[k]) << (8 * k);
  if (count != voxel_count) {
    throw std::runtime_error(path.string() + ": holds " + std::to_string(count) +
                             " voxels, the grid " + std::to_string(voxel_count));
  }
  std::vector<std::uint8_t> classes(voxel_count);
  in.read(reinterpret_cast<char*>(classes.data()), std::streamsize(voxel_count));
  if (in.gcount() != std::streamsize(voxel_count) || in.peek() != EOF) {
    throw std::runtime_error(path.string() + ": truncated or too long for " +
                             std::to_string(voxel_count) + " voxels");
  }
  return classes;
}

void paint_cell(ColorImage& image, const TraversabilityMap& map, const Eigen::Vector2i& cell,
                Rgb8 colour) {
  if (!map.contains(cell)) return;
  const int v0 = (map.spec().dims.y() - 1 - cell.y()) * kCellPixels;
  for (int dv = 0; dv < kCellPixels; ++dv) {
    for (int du = 0; du < kCellPixels; ++du)
      image.at(cell.x() * kCellPixels + du, v0 + dv) = colour;
  }
}

ColorImage traversability_image(const TraversabilityMap& map,
                                const std::vector<std::uint8_t>* reachable) {
  ColorImage trav(map.spec().dims.x() * kCellPixels, map.spec().dims.y() * kCellPixels);
  for (int y = 0; y < map.spec().dims.y(); ++y) {
    for (int x = 0; x < map.spec().dims.x(); ++x) {
      const size_t i = map.index({x, y});
      Rgb8 c{128, 128, 128};
      switch (map.kind(i)) {
        case CellKind::floor:
          c = seg_class_colour(int(SegClass::floor));
          break;
        case CellKind::inclined_ramp:
          c = seg_class_colour(int(SegClass::inclined_ramp));
          break;
        case CellKind::flat_ramp:
          c = seg_class_colour(int(SegClass::flat_ramp));
          break;
        case CellKind::obstacle:
          c = {200, 0, 0};
          break;
        case CellKind::unknown:
          break;
      }
      if (!map.free(i) && map.kind(i) != CellKind::obstacle) {
        c = {std::uint8_t(c.r / 2), std::uint8_t(c.g / 2), std::uint8_t(c.b / 2)};
      } else if (reachable && map.free(i) && !(*reachable)[i]) {
        // Free but cut off from the robot: halfway to white.
        c = {std::uint8_t((c.r + 255) / 2), std::uint8_t((c.g + 255) / 2),
             std::uint8_t((c.b + 255) / 2)};
      }
      paint_cell(trav, map, {x, y}, c);
    }
  }
  return trav;
}

nlohmann::json track_json(const std::vector<Eigen::Vector3d>& track_m) {
  nlohmann::json track = nlohmann::json::array();
  for (const Eigen::Vector3d& p : track_m) track.push_back({p.x(), p.y(), p.z()});
  return track;
}

void write_topology_exports(const std::filesystem::path& dir, const TopologyBuild& build,
                            const OccupancyGrid& grid, const std::vector<int>& path) {
  const std::vector<std::uint8_t>& voxel_classes = build.voxel_classes;
  const Topology& t = build.topology;
  nlohmann::json nodes = nlohmann::json::array(), edges = nlohmann::json::array();
  for (size_t i = 0; i < t.nodes.size(); ++i) {
    const TopoNode& n = t.nodes[i];
    nodes.push_back({{"id", i},
                     {"class", seg_class_name(n.seg_class)},
                     {"position_m", {n.position_m.x(), n.position_m.y(), n.position_m.z()}}});
  }
  for (const TopoEdge& e : t.edges)
    edges.push_back({{"a", e.a}, {"b", e.b}, {"weight_m", e.weight_m}});
  const nlohmann::json track = track_json(build.track_m);
  write_file_atomic(
      dir / "topology.json",
      nlohmann::json{{"nodes", nodes}, {"edges", edges}, {"path", path}, {"track_m", track}}.dump(
          2) +
          "\n");
  save_voxel_classes(dir / "semantic_classes.bin", voxel_classes);
  write_file_atomic(dir / "topology.graphml", graphml(t));

  // The picture: the top-down semantic map (as semantic_map_top.png), edges, path, nodes.
  constexpr int kScale = 8;
  const Eigen::Vector3i dims = grid.spec().dims;
  cv::Mat mat(dims.y() * kScale, dims.x() * kScale, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int z = 0; z < dims.z(); ++z) {
    for (int y = 0; y < dims.y(); ++y) {
      for (int x = 0; x < dims.x(); ++x) {
        const std::uint8_t c = voxel_classes[grid.index({x, y, z})];
        if (c >= kSegClassCount) continue;
        const Rgb8 colour = seg_class_colour(c);
        cv::rectangle(mat, cv::Rect(x * kScale, (dims.y() - 1 - y) * kScale, kScale, kScale),
                      cv::Scalar(colour.b, colour.g, colour.r), cv::FILLED);
      }
    }
  }
  const auto pixel = [&](const Eigen::Vector3d& p) {
    const double u = (p.x() - grid.spec().origin_m.x()) / grid.spec().resolution_m * kScale;
    const double v = (p.y() - grid.spec().origin_m.y()) / grid.spec().resolution_m * kScale;
    return cv::Point(int(u), int(dims.y() * kScale - v));
  };
  for (const TopoEdge& e : t.edges) {
    cv::line(mat, pixel(t.nodes[size_t(e.a)].position_m), pixel(t.nodes[size_t(e.b)].position_m),
             cv::Scalar(40, 40, 40), 2, cv::LINE_AA);
  }
  for (size_t k = 1; k < path.size(); ++k) {
    cv::line(mat, pixel(t.nodes[size_t(path[k - 1])].position_m),
             pixel(t.nodes[size_t(path[k])].position_m), cv::Scalar(0, 160, 0), 5, cv::LINE_AA);
  }
  for (const TopoNode& n : t.nodes) {
    const Rgb8 colour = seg_class_colour(n.seg_class);
    cv::circle(mat, pixel(n.position_m), 9, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
    cv::circle(mat, pixel(n.position_m), 7, cv::Scalar(colour.b, colour.g, colour.r), cv::FILLED,
               cv::LINE_AA);
  }
  ColorImage image(mat.cols, mat.rows);
  for (int v = 0; v < mat.rows; ++v) {
    for (int u = 0; u < mat.cols; ++u) {
      const cv::Vec3b p = mat.at<cv::Vec3b>(v, u);
      image.at(u, v) = {p[2], p[1], p[0]};
    }
  }
  write_color_png(dir / "topology.png", image);

  // The traversability the edges were checked against.
  const ColorImage trav = traversability_image(build.map);
  write_color_png(dir / "traversability.png", trav);
}

}  // namespace rescue

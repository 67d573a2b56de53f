#include "app/topology_cmd.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "app/navigator.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/topology.hpp"

namespace rescue {

nlohmann::json read_json_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not JSON (" + e.what() + ")");
  }
}

SavedMaps load_saved_maps(const std::filesystem::path& from) {
  SavedMaps saved;
  saved.grid.emplace(OccupancyGrid::load(from / "metric_map.grid"));
  saved.classes =
      load_voxel_classes(from / "semantic_classes.bin", saved.grid->spec().voxel_count());
  const std::filesystem::path topo_path = from / "topology.json";
  const nlohmann::json topo = read_json_file(topo_path);
  if (!topo.contains("track_m") || !topo["track_m"].is_array() || topo["track_m"].empty()) {
    throw std::runtime_error(topo_path.string() + ": field track_m: expected a list of [x, y, z]");
  }
  for (const nlohmann::json& p : topo["track_m"]) {
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() ||
        !p[2].is_number()) {
      throw std::runtime_error(topo_path.string() + ": field track_m: expected [x, y, z], got " +
                               p.dump());
    }
    saved.track.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  return saved;
}

int run_topology_command(const TopologyCommandOptions& options) {
  SavedMaps saved;
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  try {
    saved = load_saved_maps(options.from);
    if (options.goal_m) {
      goal = *options.goal_m;
    } else {
      const std::filesystem::path report_path = options.from / "report.json";
      const nlohmann::json report = read_json_file(report_path);
      const nlohmann::json* g = report.contains("navigation") && report["navigation"].is_object() &&
                                        report["navigation"].contains("goal_m")
                                    ? &report["navigation"]["goal_m"]
                                    : nullptr;
      if (!g || !g->is_array() || g->size() != 2) {
        throw std::runtime_error(report_path.string() +
                                 ": field navigation.goal_m: expected [x, y] (or give --goal)");
      }
      goal = Eigen::Vector2d((*g)[0].get<double>(), (*g)[1].get<double>());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rescue topology: %s\n", e.what());
    return 2;
  }

  const OccupancyGrid& grid = *saved.grid;
  const std::vector<Eigen::Vector3d>& track = saved.track;
  const TopologyBuild build = build_mission_topology(grid, saved.classes, track, options.topology);
  const Topology& t = build.topology;
  const std::vector<size_t> parts = connected_part_sizes(t.nodes.size(), t.edges);
  std::printf(
      "topology: %zu nodes, %zu edges, %zu connected parts (largest %zu), %zu connector "
      "nodes (%zu detours joined), %zu candidate edges (%zu refused by the footprint test); %.0f "
      "ms\n",
      t.nodes.size(), t.edges.size(), parts.size(), parts.empty() ? size_t(0) : parts[0],
      t.connector_nodes, t.detours_joined, t.candidate_edges, t.rejected_blocked, build.build_ms);

  // Plan as the navigator does, from where the track ends.
  Navigator navigator(ControllerParams{}, NavigationOptions{}, t, build.map, goal);
  const Eigen::Vector3d at = track.back();
  navigator.update(Pose2{at.x(), at.y(), 0.0}, 0.0);
  const nlohmann::json plan = navigator.report();
  const std::vector<int>& path = navigator.first_plan();
  const std::filesystem::path out = options.out.empty() ? options.from / "rebuilt" : options.out;
  write_topology_exports(out, build, grid, path);
  if (path.empty()) {
    std::printf("plan: goal (%.2f, %.2f) not planned: %s (nearest node to it: %d)\n", goal.x(),
                goal.y(), plan.value("end_reason", std::string("?")).c_str(),
                plan.value("nearest_node_to_goal", -1));
    std::printf("exports: %s\n", out.string().c_str());
    return 3;
  }
  std::printf("plan: %zu nodes, %.2f m from (%.2f, %.2f) to the goal (%.2f, %.2f)\n", path.size(),
              plan.value("planned_length_m", 0.0), at.x(), at.y(), goal.x(), goal.y());
  std::printf("exports: %s\n", out.string().c_str());
  return 0;
}

}  // namespace rescue

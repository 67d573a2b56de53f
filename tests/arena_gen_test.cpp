// The arena generator: reproducible, valid, and with a route a robot can drive.

#include <cmath>

#include <gtest/gtest.h>

#include "app/simulation.hpp"
#include "test_scenes.hpp"
#include "world/arena_file.hpp"
#include "world/arena_gen.hpp"
#include "world/arena_model.hpp"
#include "world/victim_figure.hpp"

namespace rescue {
namespace {

ArenaGenOptions options(std::uint64_t seed, double w = 7.2, double h = 6.0) {
  ArenaGenOptions o;
  o.seed = seed;
  o.width_m = w;
  o.height_m = h;
  return o;
}

// True if the floor point lies inside an element's footprint (a ramp, platform or wall).
bool on_element(const Arena& arena, const Eigen::Vector2d& p) {
  for (const ArenaElement& e : arena.elements) {
    if (const auto* w = std::get_if<WallElement>(&e)) {
      const Eigen::Vector2d d = w->to_m - w->from_m;
      const double t = std::clamp((p - w->from_m).dot(d) / d.squaredNorm(), 0.0, 1.0);
      if ((p - (w->from_m + t * d)).norm() < 0.3) return true;
      continue;
    }
    Eigen::Vector2d at, size;
    double heading = 0;
    if (const auto* r = std::get_if<InclinedRampElement>(&e)) {
      at = r->at_m, size = r->size_m, heading = r->heading_deg;
    } else {
      const auto& f = std::get<FlatRampElement>(e);
      at = f.at_m, size = f.size_m, heading = f.heading_deg;
    }
    const Eigen::Vector2d local = to_footprint_frame(at, heading, p);
    if (std::abs(local.x()) < size.x() / 2 && std::abs(local.y()) < size.y() / 2) return true;
  }
  return false;
}

TEST(ArenaGen, TheSameSeedGivesTheSameFileAndOtherSeedsDiffer) {
  const std::string a = arena_to_yaml(generate_arena(options(11)));
  EXPECT_EQ(a, arena_to_yaml(generate_arena(options(11))));
  EXPECT_NE(a, arena_to_yaml(generate_arena(options(12))));
}

TEST(ArenaGen, ArenasAreValidAndTheirRoutesStayOnTheFloor) {
  int inclines = 0, platforms = 0, walls = 0, victims = 0, boxes = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const double w = 4.8 + 1.2 * double(seed % 6), h = 3.6 + 1.2 * double(seed % 4);
    const Arena arena = generate_arena(options(seed, w, h));
    SCOPED_TRACE("seed " + std::to_string(seed));
    // The loader's checks (elements inside, start clear of everything) pass.
    ASSERT_NO_THROW(parse_arena(arena_to_yaml(arena), "generated"));
    EXPECT_NEAR(arena.size_m.x(), 1.2 * std::floor(w / 1.2 + 1e-9), 1e-9);
    ASSERT_FALSE(arena.route_m.empty());
    // Each leg runs along a row or a column of cell centres, over floor only.
    Eigen::Vector2d from = arena.robot.at_m;
    for (const Eigen::Vector2d& to : arena.route_m) {
      EXPECT_TRUE(std::abs(to.x() - from.x()) < 1e-9 || std::abs(to.y() - from.y()) < 1e-9);
      const int steps = int(std::lround((to - from).norm() / 0.1));
      for (int i = 0; i <= steps; ++i) {
        const Eigen::Vector2d p = from + (to - from) * (steps ? double(i) / steps : 0.0);
        ASSERT_FALSE(on_element(arena, p)) << p.transpose();
        for (const VictimPlacement& v : arena.victims) {
          ASSERT_GT((p - v.at_m).norm(), 0.6) << "route passes a victim at " << p.transpose();
        }
      }
      from = to;
    }
    EXPECT_FALSE(on_element(arena, arena.goal_m));
    for (const ArenaElement& e : arena.elements) {
      if (const auto* r = std::get_if<InclinedRampElement>(&e)) {
        const double deg = std::atan(r->rise_m / r->size_m.x()) * 180.0 / 3.14159265358979;
        EXPECT_GE(deg, 9.99);
        EXPECT_LE(deg, 20.01);
        ++inclines;
      }
      platforms += std::holds_alternative<FlatRampElement>(e);
      walls += std::holds_alternative<WallElement>(e);
    }
    victims += int(arena.victims.size());
    // Victims' boxes (low walls) touch no figure: points through each wall's whole volume.
    const ArenaModel model = compile_arena(arena);
    for (const ArenaElement& e : arena.elements) {
      const auto* wall = std::get_if<WallElement>(&e);
      if (!wall || wall->height_m >= arena.wall_height_m) continue;
      ++boxes;
      const Eigen::Vector2d along = wall->to_m - wall->from_m;
      const Eigen::Vector2d across = Eigen::Vector2d(-along.y(), along.x()).normalized();
      for (double t = 0; t <= 1.0; t += 0.05)
        for (double s : {-0.5, 0.0, 0.5})
          for (double z = 0.02; z < wall->height_m; z += 0.05) {
            const Eigen::Vector2d p = wall->from_m + t * along + s * wall->thickness_m * across;
            for (const VictimTruth& v : model.victims)
              ASSERT_FALSE(figure_contains(v.figure, {p.x(), p.y(), z}))
                  << "a box wall cuts victim " << v.victim_index << " at " << p.transpose();
          }
    }
  }
  // Every kind of element turns up across the seeds.
  EXPECT_GT(inclines, 40);
  EXPECT_GT(platforms, 20);
  EXPECT_GT(walls, 40);
  EXPECT_GT(victims, 80);
  EXPECT_GT(boxes, 10);  // about a third of victims in dead ends, where the figure clears it
}

TEST(ArenaGen, ARobotDrivesAGeneratedRouteToTheEnd) {
  const Arena arena = generate_arena(options(3, 6.0, 4.8));
  SimulationOptions sim;
  sim.camera_enabled = false;
  Simulation simulation(arena, test::p3at_params(), sim);
  EXPECT_EQ(simulation.run(simulation.route_time_budget_s()), StopReason::route_completed);
}

TEST(ArenaGen, RefusesAnUnusableSize) {
  EXPECT_THROW(generate_arena(options(1, -1.0, 5.0)), std::invalid_argument);
  EXPECT_THROW(generate_arena(options(1, 5.0, NAN)), std::invalid_argument);
  EXPECT_THROW(generate_arena(options(1, 1e6, 5.0)), std::invalid_argument);
}

}  // namespace
}  // namespace rescue

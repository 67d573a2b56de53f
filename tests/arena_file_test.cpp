// Arena files: the shipped arenas load and round-trip; every malformed case names the file,
// the line and what was expected.

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "engine/yaml_fields.hpp"
#include "test_scenes.hpp"
#include "world/arena_file.hpp"
#include "world/arena_model.hpp"

namespace rescue {
namespace {

const std::string kValid =
    "format: rescue-arena/1\n"                                              // 1
    "name: t\n"                                                             // 2
    "size: [6.0, 4.0]\n"                                                    // 3
    "elements:\n"                                                           // 4
    "  - wall: {from: [2.4, 0.0], to: [2.4, 2.4]}\n"                        // 5
    "  - inclined_ramp: {at: [1.8, 3.0], size: [1.2, 1.2], rise: 0.339}\n"  // 6
    "victims:\n"                                                            // 7
    "  - {at: [5.3, 3.4], heading: 30, pose: lying}\n"                      // 8
    "robot: {at: [0.6, 0.6], heading: 0}\n"                                 // 9
    "route: [[0.6, 0.6], [1.2, 1.2]]\n"                                     // 10
    "goal: [5.4, 3.4]\n";                                                   // 11

std::string error_of(const std::string& text) {
  try {
    parse_arena(text, "bad.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ArenaFile, ShippedArenasLoadAndMatchTheStudy) {
  const Arena small = load_arena_file(test::asset("arenas/small_6x4.yaml"));
  EXPECT_EQ(small.name, "small_6x4");
  EXPECT_EQ(small.size_m, Eigen::Vector2d(6.0, 4.0));
  EXPECT_GE(small.victims.size(), 3u);
  const Arena large = load_arena_file(test::asset("arenas/large_52x15.yaml"));
  EXPECT_EQ(large.size_m, Eigen::Vector2d(52.0, 15.0));
  EXPECT_GE(large.victims.size(), 8u);
  for (const Arena* arena : {&small, &large}) {
    bool has_flat_ramp = false, has_inclined_ramp = false;
    for (const ArenaElement& e : arena->elements) {
      if (const auto* ramp = std::get_if<InclinedRampElement>(&e)) {
        has_inclined_ramp = true;
        const double slope_deg = rad_to_deg(std::atan(ramp->rise_m / ramp->size_m.x()));
        EXPECT_TRUE(std::abs(slope_deg - 15.8) < 0.1 || std::abs(slope_deg - 8.4) < 0.1)
            << arena->name << " ramp of " << slope_deg << " deg";
      }
      has_flat_ramp |= std::holds_alternative<FlatRampElement>(e);
    }
    EXPECT_TRUE(has_flat_ramp && has_inclined_ramp) << arena->name;
    EXPECT_FALSE(arena->route_m.empty()) << arena->name;
  }
}

TEST(ArenaFile, LoadSaveLoadGivesTheSameArena) {
  for (const char* name : {"arenas/small_6x4.yaml", "arenas/large_52x15.yaml"}) {
    const Arena first = load_arena_file(test::asset(name));
    const std::string text = arena_to_yaml(first);
    const Arena second = parse_arena(text, "saved.yaml");
    EXPECT_EQ(first, second) << name;
    EXPECT_EQ(arena_to_yaml(second), text) << name;
  }
}

TEST(ArenaFile, CurledVictimsWithALookRoundTrip) {
  const Arena arena = parse_arena(
      test::replaced(kValid, "pose: lying", "pose: curled, height: 0.7, look: 41"), "t");
  ASSERT_EQ(arena.victims.size(), 1u);
  EXPECT_EQ(arena.victims[0].pose, VictimPose::curled);
  EXPECT_EQ(arena.victims[0].look, 41);
  EXPECT_EQ(parse_arena(arena_to_yaml(arena), "saved"), arena);
}

TEST(ArenaFile, SaveWritesAFileThatLoads) {
  const Arena arena = parse_arena(kValid, "t.yaml");
  const auto path = std::filesystem::temp_directory_path() / "rescue_arena_save_test.yaml";
  save_arena_file(path, arena);
  EXPECT_EQ(load_arena_file(path), arena);
  std::filesystem::remove(path);
}

TEST(ArenaFile, CompiledArenaCarriesGroundTruth) {
  const ArenaModel model = compile_arena(parse_arena(kValid, "t.yaml"));
  // floor, 4 perimeter walls, 1 wall, 1 ramp; instance ids unique and from 1.
  ASSERT_EQ(model.solids.size(), 7u);
  EXPECT_EQ(model.solids[0].cls, SemanticClass::floor);
  EXPECT_EQ(model.solids[5].cls, SemanticClass::wall);
  EXPECT_EQ(model.solids[6].cls, SemanticClass::inclined_ramp);
  for (size_t i = 0; i < model.solids.size(); ++i) EXPECT_EQ(model.solids[i].instance, int(i) + 1);
  ASSERT_EQ(model.victims.size(), 1u);
  EXPECT_EQ(model.victims[0].instance, 8);
  EXPECT_NEAR(model.victims[0].position_m.x(), 5.3 + 0.8 * 0.16 * std::cos(deg_to_rad(30)), 1e-9);
  // A victim on a ramp or platform stands on its surface.
  const Arena raised =
      parse_arena(test::replaced(kValid, "[5.3, 3.4], heading: 30", "[2.1, 3.0]"), "t.yaml");
  EXPECT_NEAR(compile_arena(raised).victims[0].figure.T_world_figure.translation().z(),
              0.339 * (0.3 / 1.2 + 0.5), 1e-9);
}

struct BadCase {
  const char* what;
  std::string text;
  const char* message;  // expected part of the error
};

TEST(ArenaFile, MalformedFilesGiveOneClearMessage) {
  const std::vector<BadCase> cases = {
      {"missing key", test::replaced(kValid, "goal: [5.4, 3.4]\n", ""),
       "bad.yaml:1: missing required field 'goal'"},
      {"unknown key", kValid + "colour: red\n", "bad.yaml:12: colour: unknown field"},
      {"unknown element key",
       test::replaced(kValid, "to: [2.4, 2.4]}", "to: [2.4, 2.4], hight: 2}"),
       "bad.yaml:5: elements[0].wall.hight: unknown field"},
      {"unknown element", test::replaced(kValid, "- wall:", "- door:"),
       "bad.yaml:5: elements[0]: unknown element 'door'"},
      {"wrong type", test::replaced(kValid, "size: [6.0, 4.0]", "size: big"),
       "bad.yaml:3: size: expected a list of 2 numbers, got 'big'"},
      {"wrong type in list", test::replaced(kValid, "size: [6.0, 4.0]", "size: [6.0, four]"),
       "bad.yaml:3: size[1]: expected a finite number, got 'four'"},
      {"non-finite", test::replaced(kValid, "rise: 0.339", "rise: .nan"),
       "bad.yaml:6: elements[1].inclined_ramp.rise: expected a finite number"},
      {"negative size", test::replaced(kValid, "size: [1.2, 1.2]", "size: [-1.2, 1.2]"),
       "bad.yaml:6: elements[1].inclined_ramp.size: expected two positive lengths"},
      {"zero arena", test::replaced(kValid, "size: [6.0, 4.0]", "size: [0, 4.0]"),
       "bad.yaml:3: size: expected two positive lengths"},
      {"element outside", test::replaced(kValid, "to: [2.4, 2.4]", "to: [2.4, 7.0]"),
       "bad.yaml:5: elements[0].wall.to: point [2.4, 7] lies outside the arena"},
      {"ramp outside", test::replaced(kValid, "at: [1.8, 3.0]", "at: [1.8, 3.6]"),
       "bad.yaml:6: elements[1].inclined_ramp: the footprint reaches"},
      {"robot on a wall",
       test::replaced(kValid, "robot: {at: [0.6, 0.6]", "robot: {at: [2.2, 0.6]"),
       "bad.yaml:9: robot.at: the robot start [2.2, 0.6] overlaps elements[0] (wall, line 5)"},
      {"robot at the edge",
       test::replaced(kValid, "robot: {at: [0.6, 0.6]", "robot: {at: [0.2, 0.6]"),
       "overlaps the perimeter wall"},
      {"robot on a victim", test::replaced(kValid, "[5.3, 3.4], heading: 30", "[0.9, 0.6]"),
       "bad.yaml:9: robot.at: the robot start [0.6, 0.6] overlaps victims[0]"},
      {"victim in a wall", test::replaced(kValid, "[5.3, 3.4], heading: 30", "[2.4, 1.0]"),
       "bad.yaml:8: victims[0].at: the victim stands inside elements[0] (wall)"},
      {"bad pose", test::replaced(kValid, "pose: lying", "pose: dancing"),
       "bad.yaml:8: victims[0].pose: expected lying, sitting or curled, got 'dancing'"},
      {"bad look", test::replaced(kValid, "pose: lying", "pose: curled, look: -3"),
       "bad.yaml:8: victims[0].look: expected an integer >= 0, got -3"},
      {"wrong format", test::replaced(kValid, "rescue-arena/1", "rescue-arena/9"),
       "bad.yaml:1: format: expected 'rescue-arena/1'"},
      {"route outside", test::replaced(kValid, "[1.2, 1.2]]", "[1.2, 9.2]]"),
       "bad.yaml:10: route[1]: point [1.2, 9.2] lies outside the arena"},
      {"bad yaml", test::replaced(kValid, "name: t\n", "name: [t\n"), "bad.yaml:3: not valid YAML"},
      {"not a map", "- 1\n- 2\n", "bad.yaml:1: expected a map of fields, got a list"},
      {"empty file", "", "bad.yaml: expected a map of fields, got nothing"},
      {"bad name", test::replaced(kValid, "name: t", "name: ../etc"),
       "bad.yaml:2: name: expected letters, digits"},
  };
  for (const BadCase& c : cases) {
    const std::string error = error_of(c.text);
    EXPECT_NE(error.find(c.message), std::string::npos)
        << c.what << ":\n  got:      " << error << "\n  expected: " << c.message;
  }
}

TEST(ArenaFile, UnreadableFileIsNamed) {
  try {
    load_arena_file("/nonexistent/arena.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/arena.yaml: cannot read the file");
  }
}

}  // namespace
}  // namespace rescue

#pragma once
// PNG files of camera frames (OpenCV), written atomically.

#include <filesystem>
#include <string>

#include "engine/image.hpp"
#include "engine/labels.hpp"

namespace rescue {

// The colour of each class in pictures (the source study's: floor/terrain yellow, wall red,
// inclined ramp blue, flat ramp pink; victims green; nothing black).
Rgb8 class_color(SemanticClass cls);

void write_color_png(const std::filesystem::path& path, const ColorImage& image);
// Draws a box outline (pixels [x0, x1) x [y0, y1), clipped) with a text label above it.
void draw_labelled_box(ColorImage& image, int x0, int y0, int x1, int y1, Rgb8 color,
                       const std::string& label);
// Reads a colour image file; ConfigError naming the file when it is missing or not an image.
ColorImage read_color_png(const std::filesystem::path& path);
// 16-bit PNG, depth in millimetres, 0 = invalid.
void write_depth_png(const std::filesystem::path& path, const DepthImage& depth);
// 8-bit colour rendering of depth between min and max range; invalid pixels black.
void write_depth_preview_png(const std::filesystem::path& path, const DepthImage& depth,
                             double min_m, double max_m);
// Labels coloured by class.
void write_class_png(const std::filesystem::path& path, const LabelImage& labels);
// 16-bit PNG of instance ids.
void write_instance_png(const std::filesystem::path& path, const LabelImage& labels);

}  // namespace rescue

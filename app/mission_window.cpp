#include "app/mission_window.hpp"

#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>
#endif

namespace rescue {

namespace {

// The window's OpenGL entry points, taken from its own context through glfwGetProcAddress:
// the program's gl* symbols belong to OSMesa (the off-screen renderer), not to the display.
using GlEnum = unsigned int;
struct WindowGl {
  void (*viewport)(int, int, int, int) = nullptr;
  void (*clear_color)(float, float, float, float) = nullptr;
  void (*clear)(unsigned int) = nullptr;
  void (*raster_pos)(float, float) = nullptr;
  void (*pixel_zoom)(float, float) = nullptr;
  void (*pixel_store)(GlEnum, int) = nullptr;
  void (*draw_pixels)(int, int, GlEnum, GlEnum, const void*) = nullptr;
  void (*flush)() = nullptr;
};

template <typename F>
void load(F& f, const char* name) {
  f = reinterpret_cast<F>(glfwGetProcAddress(name));
  if (!f) throw std::runtime_error(std::string("window: no OpenGL function ") + name);
}

std::string glfw_error() {
  const char* text = nullptr;
  const int code = glfwGetError(&text);
  return code == GLFW_NO_ERROR ? "unknown error" : (text ? text : "error " + std::to_string(code));
}

// Sanitizer builds only: LeakSanitizer names a leak's frames only in modules still loaded when
// the process exits, and GLFW and Mesa unload theirs (the GLX vendor library, swrast, the X
// extensions) in glfwTerminate, so a leak inside them is reported from "<unknown module>",
// which no suppression can match. This keeps every module loaded so far loaded for good.
void keep_loaded_modules_for_leak_reports() {
#if defined(__SANITIZE_ADDRESS__)
  std::vector<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        if (info->dlpi_name && info->dlpi_name[0])
          static_cast<std::vector<std::string>*>(out)->push_back(info->dlpi_name);
        return 0;
      },
      &names);
  for (const std::string& name : names)
    (void)dlopen(name.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
#endif
}

constexpr GlEnum kColorBufferBit = 0x4000, kRgb = 0x1907, kUnsignedByte = 0x1401,
                 kUnpackAlignment = 0x0CF5;

}  // namespace

struct MissionWindow::Impl {
  GLFWwindow* window = nullptr;
  WindowGl gl;
  int width = 0, height = 0;
  bool started = false;
  std::chrono::steady_clock::time_point wall_start;
  double sim_start_s = 0.0;
};

MissionWindow::MissionWindow(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (!glfwInit()) throw std::runtime_error("window: cannot start GLFW: " + glfw_error());
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  impl_->window = glfwCreateWindow(width, height, "rescue mission", nullptr, nullptr);
  if (!impl_->window) {
    const std::string reason = glfw_error();
    glfwTerminate();
    throw std::runtime_error("window: cannot open a window (is there a display?): " + reason);
  }
  impl_->width = width;
  impl_->height = height;
  glfwMakeContextCurrent(impl_->window);
  WindowGl& gl = impl_->gl;
  load(gl.viewport, "glViewport");
  load(gl.clear_color, "glClearColor");
  load(gl.clear, "glClear");
  load(gl.raster_pos, "glRasterPos2f");
  load(gl.pixel_zoom, "glPixelZoom");
  load(gl.pixel_store, "glPixelStorei");
  load(gl.draw_pixels, "glDrawPixels");
  load(gl.flush, "glFlush");
  glfwSwapInterval(0);
  keep_loaded_modules_for_leak_reports();
}

MissionWindow::~MissionWindow() {
  keep_loaded_modules_for_leak_reports();
  if (impl_->window) glfwDestroyWindow(impl_->window);
  glfwTerminate();
}

bool MissionWindow::open() const {
  return impl_->window && !glfwWindowShouldClose(impl_->window);
}

bool MissionWindow::show(const ColorImage& view, double sim_time_s) {
  if (!open()) return false;
  Impl& w = *impl_;
  const auto now = std::chrono::steady_clock::now();
  if (!w.started) {
    w.started = true;
    w.wall_start = now;
    w.sim_start_s = sim_time_s;
  }
  const auto due = w.wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(sim_time_s - w.sim_start_s));
  if (due > now) std::this_thread::sleep_until(due);
  // Release and bind again: the off-screen renderer made its OSMesa context current since (the
  // two share Mesa's dispatch), and GLX skips binding a context it believes still current.
  glfwMakeContextCurrent(nullptr);
  glfwMakeContextCurrent(w.window);
  const WindowGl& gl = w.gl;
  int fb_width = 0, fb_height = 0;
  glfwGetFramebufferSize(w.window, &fb_width, &fb_height);
  gl.viewport(0, 0, fb_width, fb_height);
  gl.clear_color(0.1f, 0.1f, 0.1f, 1.0f);
  gl.clear(kColorBufferBit);
  if (view.width == w.width && view.height == w.height) {
    // Image rows run top to bottom; OpenGL's from the bottom: start at the top-left corner and
    // draw downwards.
    gl.raster_pos(-1.0f, 1.0f);
    gl.pixel_zoom(float(fb_width) / float(w.width), -float(fb_height) / float(w.height));
    gl.pixel_store(kUnpackAlignment, 1);
    gl.draw_pixels(view.width, view.height, kRgb, kUnsignedByte, view.pixels.data());
  }
  gl.flush();
  glfwSwapBuffers(w.window);
  glfwPollEvents();
  ++frames_;
  return open();
}

}  // namespace rescue

#include "engine/offscreen_renderer.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GL/osmesa.h>

#include <array>
#include <stdexcept>
#include <vector>

namespace rescue {

namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in int a_label;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_projection;
out vec3 v_normal;
out vec3 v_color;
out float v_depth;
flat out int v_label;
void main() {
  vec4 eye = u_view * (u_model * vec4(a_position, 1.0));
  v_depth = -eye.z;
  v_normal = mat3(u_model) * a_normal;
  v_color = a_color;
  v_label = a_label;
  gl_Position = u_projection * eye;
}
)";

constexpr const char* kFullFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec3 v_color;
in float v_depth;
flat in int v_label;
uniform vec3 u_light_dir;
uniform float u_ambient;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_depth;
layout(location = 2) out int o_label;
void main() {
  float diffuse = max(dot(normalize(v_normal), u_light_dir), 0.0);
  o_color = vec4(v_color * (u_ambient + (1.0 - u_ambient) * diffuse), 1.0);
  o_depth = v_depth;
  o_label = v_label;
}
)";

constexpr const char* kDepthFragmentShader = R"(#version 330 core
in float v_depth;
layout(location = 0) out float o_depth;
void main() { o_depth = v_depth; }
)";

GLuint compile_shader(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::array<char, 2048> text{};
    glGetShaderInfoLog(shader, GLsizei(text.size()), nullptr, text.data());
    throw std::runtime_error(std::string("renderer: shader does not compile: ") + text.data());
  }
  return shader;
}

GLuint link_program(const char* vertex, const char* fragment) {
  const GLuint vs = compile_shader(GL_VERTEX_SHADER, vertex);
  const GLuint fs = compile_shader(GL_FRAGMENT_SHADER, fragment);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::array<char, 2048> text{};
    glGetProgramInfoLog(program, GLsizei(text.size()), nullptr, text.data());
    throw std::runtime_error(std::string("renderer: program does not link: ") + text.data());
  }
  return program;
}

// OpenGL projection for pinhole intrinsics, upside down: window row 0 (which glReadPixels
// returns first) holds image row 0, so read-back needs no flip. The flip mirrors the winding,
// hence glFrontFace(GL_CW).
Eigen::Matrix4f projection_matrix(const CameraIntrinsics& k, double near_m, double far_m) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / k.width;
  p(0, 2) = 1.0 - 2.0 * k.cx / k.width;
  p(1, 1) = -2.0 * k.fy / k.height;
  p(1, 2) = 1.0 - 2.0 * k.cy / k.height;
  p(2, 2) = -(far_m + near_m) / (far_m - near_m);
  p(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  p(3, 2) = -1.0;
  return p.cast<float>();
}

struct MeshBuffers {
  GLuint vao = 0;
  GLuint vbo = 0;
  GLsizei vertex_count = 0;
  Eigen::Matrix4f T_world_mesh = Eigen::Matrix4f::Identity();
};

struct Program {
  GLuint id = 0;
  GLint model = -1, view = -1, projection = -1, light_dir = -1, ambient = -1;
  void locate() {
    model = glGetUniformLocation(id, "u_model");
    view = glGetUniformLocation(id, "u_view");
    projection = glGetUniformLocation(id, "u_projection");
    light_dir = glGetUniformLocation(id, "u_light_dir");
    ambient = glGetUniformLocation(id, "u_ambient");
  }
};

template <typename Pixel>
void ensure_size(Image<Pixel>& image, int width, int height) {
  if (image.width != width || image.height != height) image = Image<Pixel>(width, height);
}

}  // namespace

struct OffscreenRenderer::Impl {
  int width = 0, height = 0;
  RenderSettings settings;
  OSMesaContext context = nullptr;
  std::array<unsigned char, 4> dummy_buffer{};  // the default framebuffer is never drawn to
  Program full, depth;
  GLuint full_fbo = 0, depth_fbo = 0;
  GLuint color_rb = 0, depth_value_rb = 0, label_rb = 0, z_rb = 0;
  GLuint depth_only_value_rb = 0, depth_only_z_rb = 0;
  std::vector<MeshBuffers> meshes;

  void make_current() {
    if (!OSMesaMakeCurrent(context, dummy_buffer.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      throw std::runtime_error("renderer: OSMesaMakeCurrent failed");
    }
  }

  GLuint renderbuffer(GLenum format) {
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, format, width, height);
    return rb;
  }

  void check_framebuffer(const char* which) {
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error(std::string("renderer: incomplete framebuffer: ") + which);
    }
  }

  void create_targets() {
    glGenFramebuffers(1, &full_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, full_fbo);
    color_rb = renderbuffer(GL_RGBA8);
    depth_value_rb = renderbuffer(GL_R32F);
    label_rb = renderbuffer(GL_R32I);
    z_rb = renderbuffer(GL_DEPTH_COMPONENT32F);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER,
                              depth_value_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_RENDERBUFFER, label_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, z_rb);
    const GLenum full_buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                   GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, full_buffers);
    check_framebuffer("colour + depth + label");

    glGenFramebuffers(1, &depth_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, depth_fbo);
    depth_only_value_rb = renderbuffer(GL_R32F);
    depth_only_z_rb = renderbuffer(GL_DEPTH_COMPONENT32F);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              depth_only_value_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                              depth_only_z_rb);
    const GLenum depth_buffers[] = {GL_COLOR_ATTACHMENT0};
    glDrawBuffers(1, depth_buffers);
    check_framebuffer("depth only");
  }
};

OffscreenRenderer::OffscreenRenderer(int width, int height, RenderSettings settings)
    : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("renderer: size must be positive");
  impl_->width = width;
  impl_->height = height;
  impl_->settings = settings;
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  impl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->context) {
    throw std::runtime_error("renderer: OSMesa cannot create an OpenGL 3.3 core context");
  }
  impl_->make_current();
  impl_->full.id = link_program(kVertexShader, kFullFragmentShader);
  impl_->full.locate();
  impl_->depth.id = link_program(kVertexShader, kDepthFragmentShader);
  impl_->depth.locate();
  impl_->create_targets();
  glViewport(0, 0, width, height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CW);  // counter-clockwise meshes, seen through the flipped projection
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
}

OffscreenRenderer::~OffscreenRenderer() {
  if (!impl_->context) return;
  impl_->make_current();
  for (MeshBuffers& m : impl_->meshes) {
    glDeleteBuffers(1, &m.vbo);
    glDeleteVertexArrays(1, &m.vao);
  }
  const GLuint rbs[] = {impl_->color_rb, impl_->depth_value_rb,      impl_->label_rb,
                        impl_->z_rb,     impl_->depth_only_value_rb, impl_->depth_only_z_rb};
  glDeleteRenderbuffers(6, rbs);
  glDeleteFramebuffers(1, &impl_->full_fbo);
  glDeleteFramebuffers(1, &impl_->depth_fbo);
  glDeleteProgram(impl_->full.id);
  glDeleteProgram(impl_->depth.id);
  OSMesaDestroyContext(impl_->context);
}

int OffscreenRenderer::add_mesh(const Mesh& mesh, const Transform& T_world_mesh) {
  impl_->make_current();
  MeshBuffers buffers;
  glGenVertexArrays(1, &buffers.vao);
  glBindVertexArray(buffers.vao);
  glGenBuffers(1, &buffers.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, buffers.vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh.vertices.size() * sizeof(MeshVertex)),
               mesh.vertices.data(), GL_STATIC_DRAW);
  const GLsizei stride = sizeof(MeshVertex);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(MeshVertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(MeshVertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(MeshVertex, color)));
  glEnableVertexAttribArray(3);
  glVertexAttribIPointer(3, 1, GL_INT, stride,
                         reinterpret_cast<void*>(offsetof(MeshVertex, label)));
  glBindVertexArray(0);
  buffers.vertex_count = GLsizei(mesh.vertices.size());
  buffers.T_world_mesh = T_world_mesh.matrix().cast<float>();
  impl_->meshes.push_back(buffers);
  return int(impl_->meshes.size()) - 1;
}

void OffscreenRenderer::set_mesh_pose(int mesh_id, const Transform& T_world_mesh) {
  impl_->meshes.at(size_t(mesh_id)).T_world_mesh = T_world_mesh.matrix().cast<float>();
}

void OffscreenRenderer::set_settings(const RenderSettings& settings) {
  impl_->settings = settings;
}

int OffscreenRenderer::width() const {
  return impl_->width;
}
int OffscreenRenderer::height() const {
  return impl_->height;
}

std::string OffscreenRenderer::gl_description() const {
  impl_->make_current();
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");
}

void OffscreenRenderer::render(const CameraIntrinsics& intrinsics, const Transform& T_world_camera,
                               RenderMode mode, RenderOutput& out) {
  Impl& r = *impl_;
  if (intrinsics.width != r.width || intrinsics.height != r.height) {
    throw std::invalid_argument("renderer: intrinsics size differs from the render size");
  }
  r.make_current();
  // GL eye frame: x right, y up, z backwards; the optical frame has y down, z forward.
  Transform T_gl_optical = Transform::Identity();
  T_gl_optical.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix4f view = (T_gl_optical * T_world_camera.inverse()).matrix().cast<float>();
  const Eigen::Matrix4f projection =
      projection_matrix(intrinsics, r.settings.near_m, r.settings.far_m);
  const bool full = mode == RenderMode::color_depth_label;
  const Program& program = full ? r.full : r.depth;
  glBindFramebuffer(GL_FRAMEBUFFER, full ? r.full_fbo : r.depth_fbo);
  glUseProgram(program.id);
  glUniformMatrix4fv(program.view, 1, GL_FALSE, view.data());
  glUniformMatrix4fv(program.projection, 1, GL_FALSE, projection.data());
  if (full) {
    const Eigen::Vector3f light = r.settings.light_dir_world.normalized().cast<float>();
    glUniform3f(program.light_dir, light.x(), light.y(), light.z());
    glUniform1f(program.ambient, r.settings.ambient);
    const Rgb8 bg = r.settings.background;
    const GLfloat color_clear[] = {bg.r / 255.f, bg.g / 255.f, bg.b / 255.f, 1.f};
    const GLfloat depth_clear[] = {0.f, 0.f, 0.f, 0.f};
    const GLint label_clear[] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, color_clear);
    glClearBufferfv(GL_COLOR, 1, depth_clear);
    glClearBufferiv(GL_COLOR, 2, label_clear);
  } else {
    const GLfloat depth_clear[] = {0.f, 0.f, 0.f, 0.f};
    glClearBufferfv(GL_COLOR, 0, depth_clear);
  }
  glClear(GL_DEPTH_BUFFER_BIT);
  for (const MeshBuffers& m : r.meshes) {
    glUniformMatrix4fv(program.model, 1, GL_FALSE, m.T_world_mesh.data());
    glBindVertexArray(m.vao);
    glDrawArrays(GL_TRIANGLES, 0, m.vertex_count);
  }
  glBindVertexArray(0);

  ensure_size(out.depth, r.width, r.height);
  glReadBuffer(full ? GL_COLOR_ATTACHMENT1 : GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, r.width, r.height, GL_RED, GL_FLOAT, out.depth.pixels.data());
  if (!full) {
    out.color = ColorImage();
    out.labels = LabelImage();
    return;
  }
  ensure_size(out.labels, r.width, r.height);
  glReadBuffer(GL_COLOR_ATTACHMENT2);
  glReadPixels(0, 0, r.width, r.height, GL_RED_INTEGER, GL_INT, out.labels.pixels.data());
  static_assert(sizeof(Rgb8) == 3, "colour pixels are read back as packed RGB");
  ensure_size(out.color, r.width, r.height);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, r.width, r.height, GL_RGB, GL_UNSIGNED_BYTE, out.color.pixels.data());
}

}  // namespace rescue

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "render_internal.hpp"

namespace apple::sim {
namespace {

[[noreturn]] void egl_fail(const char* call) {
  throw std::runtime_error(fmt::format("offscreen rendering: {} failed (EGL error 0x{:x}); apple needs Mesa's EGL "
                                       "(libegl-mesa0) for headless rendering",
                                       call, eglGetError()));
}

// The process's EGL display. Initialized once and never terminated: eglTerminate would destroy the
// contexts of every other World of the process.
EGLDisplay egl_display() {
  static const EGLDisplay display = [] {
    EGLDisplay d = EGL_NO_DISPLAY;
    const auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display != nullptr) d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d == EGL_NO_DISPLAY) d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (d == EGL_NO_DISPLAY) egl_fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
    EGLint major = 0, minor = 0;
    if (eglInitialize(d, &major, &minor) == EGL_FALSE) egl_fail("eglInitialize");
    return d;
  }();
  return display;
}

}  // namespace

OffscreenRenderer::OffscreenRenderer(const mjModel* model) {
  EGLDisplay display = egl_display();
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE,   8, EGL_GREEN_SIZE, 8,
                                      EGL_BLUE_SIZE,    8,               EGL_DEPTH_SIZE, 24, EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT,   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &count) == EGL_FALSE || count < 1) egl_fail("eglChooseConfig");
  if (eglBindAPI(EGL_OPENGL_API) == EGL_FALSE) egl_fail("eglBindAPI(EGL_OPENGL_API)");
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT) egl_fail("eglCreateContext");
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) == EGL_FALSE) {
    eglDestroyContext(display, context);
    egl_fail("eglMakeCurrent");
  }
  display_ = display;
  context_ = context;
  mjv_defaultScene(&scene_);
  mjv_makeScene(model, &scene_, 2000);
  mjv_defaultOption(&option_);
  // Visual geoms only: groups 0-2. Group 3 holds the goods' collision geoms (capsule and foot),
  // which lie inside their visual cylinders.
  std::copy_n(kVisibleGroups, mjNGROUP, option_.geomgroup);
  mjr_defaultContext(&context_mj_);
  mjr_makeContext(model, &context_mj_, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_mj_);
  if (context_mj_.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&context_mj_);
    mjv_freeScene(&scene_);
    eglDestroyContext(display, context);
    throw std::runtime_error("offscreen rendering: MuJoCo has no offscreen framebuffer in this EGL context");
  }
}

OffscreenRenderer::~OffscreenRenderer() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_);
  mjr_freeContext(&context_mj_);
  mjv_freeScene(&scene_);
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
}

void OffscreenRenderer::render(const mjModel* model, mjData* data, int camera_id, int width, int height,
                               std::span<float> depth_m, std::span<unsigned char> rgb) {
  if (width > context_mj_.offWidth || height > context_mj_.offHeight) {
    throw std::invalid_argument(fmt::format("render {} x {} exceeds the offscreen buffer {} x {}", width, height,
                                            context_mj_.offWidth, context_mj_.offHeight));
  }
  const auto pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_FALSE) egl_fail("eglMakeCurrent");
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FIXED;
  camera.fixedcamid = camera_id;
  mjv_updateScene(model, data, &option_, nullptr, &camera, mjCAT_ALL, &scene_);
  // Depth only: lighting does not change the depth buffer but is most of llvmpipe's work
  // (19 -> 8 ms per 640 x 480 frame of the default scenario).
  if (rgb.empty()) scene_.nlight = 0;
  scene_.flags[mjRND_SKYBOX] = rgb.empty() ? 0 : 1;
  const mjrRect viewport{0, 0, width, height};
  mjr_render(viewport, &scene_, &context_mj_);
  depth_raw_.resize(depth_m.empty() ? 0 : pixels);
  rgb_raw_.resize(rgb.empty() ? 0 : 3 * pixels);
  mjr_readPixels(rgb.empty() ? nullptr : rgb_raw_.data(), depth_m.empty() ? nullptr : depth_raw_.data(), viewport,
                 &context_mj_);
  // OpenGL rows run bottom-up; the depth buffer holds the window depth d of a standard perspective
  // projection with near n and far f: z = n f / (f - d (f - n)).
  const double extent = model->stat.extent;
  const double n = model->vis.map.znear * extent, f = model->vis.map.zfar * extent;
  const auto w = static_cast<std::size_t>(width);
  for (std::size_t row = 0; row < static_cast<std::size_t>(height); ++row) {
    const std::size_t gl_row = static_cast<std::size_t>(height) - 1 - row;
    if (!depth_m.empty()) {
      for (std::size_t col = 0; col < w; ++col) {
        const double d = depth_raw_[gl_row * w + col];
        depth_m[row * w + col] = d >= 1.0 ? std::numeric_limits<float>::infinity()
                                          : static_cast<float>(n * f / (f - d * (f - n)));
      }
    }
    if (!rgb.empty()) {
      std::copy_n(rgb_raw_.begin() + static_cast<std::ptrdiff_t>(3 * gl_row * w), 3 * w,
                  rgb.begin() + static_cast<std::ptrdiff_t>(3 * row * w));
    }
  }
}

void ray_cast_depth(const mjModel* model, const mjData* data, int camera_id, int width, int height,
                    std::span<float> depth_m) {
  // MuJoCo camera frame: x right, y up, looking along -z; fovy is the vertical field of view.
  const mjtNum* p = data->cam_xpos + 3 * camera_id;
  const mjtNum* R = data->cam_xmat + 9 * camera_id;  // row-major, columns = camera axes in world
  const double fy = 0.5 * height / std::tan(0.5 * model->cam_fovy[camera_id] * 3.14159265358979323846 / 180.0);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const double x = (col + 0.5 - 0.5 * width) / fy;
      const double y = -(row + 0.5 - 0.5 * height) / fy;
      mjtNum dir_cam[3] = {x, y, -1.0};
      mjtNum dir[3];
      for (int i = 0; i < 3; ++i) dir[i] = R[3 * i] * dir_cam[0] + R[3 * i + 1] * dir_cam[1] + R[3 * i + 2] * dir_cam[2];
      int geom = -1;
      const mjtNum t = mj_ray(model, data, p, dir, kVisibleGroups, 1, model->cam_bodyid[camera_id], &geom);
      // With dir_cam's z component = -1, the ray parameter t is the depth along the viewing axis.
      depth_m[static_cast<std::size_t>(row * width + col)] =
          t < 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(t);
    }
  }
}

}  // namespace apple::sim

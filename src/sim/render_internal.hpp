#pragma once
// Offscreen rendering of a MuJoCo scene through EGL (Mesa, surfaceless platform: no display, no X).
// MuJoCo 2.2.2 loads its OpenGL entry points through eglGetProcAddress once an EGL context is
// current, so the same mjr_* calls as on a desktop work headless.

#include <mujoco/mujoco.h>

#include <cstdint>
#include <span>
#include <vector>

namespace apple::sim {

/// The geom groups of what cameras and rays see (mj_ray's geomgroup, mjvOption::geomgroup): the
/// visual groups 0-2. Group 3 holds collision-only geoms (the goods' capsule and foot).
inline constexpr mjtByte kVisibleGroups[mjNGROUP] = {1, 1, 1, 0, 0, 0};

class OffscreenRenderer {
 public:
  /// Creates an EGL context and MuJoCo's render context for `model`. Throws std::runtime_error
  /// naming the EGL call that failed when no offscreen OpenGL is available.
  explicit OffscreenRenderer(const mjModel* model);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// Renders camera `camera_id` at width x height (at most the model's offwidth x offheight).
  /// depth_m (width*height, row 0 at the top): metric distance along the camera's viewing axis, or
  /// +inf where nothing is within the far plane; rgb (width*height*3, row 0 at the top) if not empty.
  void render(const mjModel* model, mjData* data, int camera_id, int width, int height,
              std::span<float> depth_m, std::span<unsigned char> rgb);

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  mjvScene scene_{};
  mjrContext context_mj_{};
  mjvOption option_{};
  std::vector<float> depth_raw_;
  std::vector<unsigned char> rgb_raw_;
};

/// The reference implementation: the same depth image by one mj_ray per pixel (slow: MuJoCo 2.2.2
/// tests every geom on every ray). Pixel (col, row) looks through its centre. The camera's own body
/// is excluded: the palm camera sits inside the palm's collision cylinder, which the renderer culls.
void ray_cast_depth(const mjModel* model, const mjData* data, int camera_id, int width, int height,
                    std::span<float> depth_m);

}  // namespace apple::sim

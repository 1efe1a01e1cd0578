// The frame's instance table (runtime/src/instance_table.h): one entry per drawn voxel instance, in the frame
// plan's order. Every voxel pass finds each instance's transforms, id and tint here, whether it draws one
// instance or many at once. Needs pixel_ray.glsl included first (instance_pixel_ray).
#include "gpu_contracts.glsl"
struct FrameInstance {
  mat4 model_view;       // normalized object space -> camera-relative view space
  mat3 normal_to_view;   // inverse transpose of model_view's upper 3x3
  mat3 view_to_object;   // inverse of model_view's upper 3x3 (double on the CPU)
  vec4 camera_object;    // xyz: the eye in normalized object space; w: the pre-pass occlusion margin
  vec4 tint;             // rgb: multiplies the albedo (linear)
  ivec4 rect;            // the screen rectangle [xy, zw) its passes stay inside
  vec4 smoothing;        // x: Eq. 1's distance unit (its bounding radius), y: the smoothing's depth tolerance
  uvec4 ids;             // x: object id; y: first bit of its points in the appended-point bits (~0: none);
                         // z: 1 where the eye is outside the proxy (its back faces may be occlusion-tested);
                         // w: its object's first slot in the frame's material table (NO_MATERIAL: none)
};
layout(std430, binding = BINDING_FRAME_INSTANCES) readonly buffer FrameInstances { FrameInstance frame_instances[]; };

// The ray of a pixel in instance `i`'s normalized space. The voxel programs run pixel_ray() with the view's
// own uniforms (identity rotation, eye at the origin), which gives the camera's ray in view space; mapping it
// with the instance's inverse model-view gives the ray in the instance's normalized space.
void instance_pixel_ray(uint i, vec2 pixel_centre, out vec3 origin, out vec3 direction) {
  vec3 view_origin, view_direction;
  pixel_ray(pixel_centre, view_origin, view_direction);
  origin = frame_instances[i].camera_object.xyz + frame_instances[i].view_to_object * view_origin;
  direction = frame_instances[i].view_to_object * view_direction;
}

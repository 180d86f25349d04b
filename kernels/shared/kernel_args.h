// The kernel interface table: every kernel's arguments and the path state's buffers, written once.
//
// This header is read by the kernels (OpenCL C 1.2) and by the host (C++20), after
// shared/device_types.h. Each list is an X-macro of entries X(role, type, name); the kernels
// declare and pass their arguments with SWELL_PARAMS and SWELL_PASS (below), and the host makes
// of each list a struct of named fields that binds them in order (host/render/kernel_args.h), so
// neither side can leave one out, add one or put two in another order. The test
// KernelArgs.* (tests/kernel_args_test.cpp) builds every program with -cl-kernel-arg-info and
// checks each kernel's arguments, names, order and address spaces against these lists.
//
// The roles (`type` is the OpenCL C element or value type; the host ignores a buffer's):
//   constant     __constant const type*: the frame constants
//   in           __global const type*: a buffer the kernel only reads
//   out          __global type*: a buffer the kernel writes (and may read)
//   value        type, by value: uint, int, ulong, float, float4 or uint2
//   local        __local type*: work-group scratch, sized by the host (cl::Local)
//   scene        the scene's buffers (SWELL_SCENE_BUFFERS), as one DeviceScene on the host
//   kind_queues  one __global uint* queue per kind (SWELL_ALL_KINDS: diffuse_queue, ...), as the
//                host's array of SWELL_NUM_KINDS buffers (PathBuffers::kind_queues)
#ifndef SWELL_KERNEL_ARGS_H
#define SWELL_KERNEL_ARGS_H

// The scene's buffers (host/render/device_scene.h, DeviceScene's members of the same names), in
// the order the kernels take them and SceneView holds them (kernels/scene_view.h). textures: the
// texture table (TextureDesc), which the materials index. texels: the float textures' texels and
// the environment map's, linear RGB, the .w of an environment texel the density with which
// environment sampling picks a point in it (environment.h). texels8: the 8-bit textures' texels,
// and texel_decode the table that decodes them (device_types.h, SWELL_TEXELS_SRGB8). env_cdf:
// environment sampling's cumulative distributions, env_height entries for the rows (the
// marginal), then env_width entries for each row (the conditionals). delta_lights: the punctual lights that the emitter table's entries with a
// negative triangle name. tangents: the vertex tangents of the normal-mapped triangles
// (TriangleUVs::tangents). vertex_colors: glTF COLOR_0 of the triangles whose colours are not all
// 1 (ShadingTriangle::uvs, SWELL_UVS_COLORS_ONLY).
#define SWELL_SCENE_BUFFERS(S)  \
  S(ShadingTriangle, triangles) \
  S(Material, materials)        \
  S(Emitter, emitters)          \
  S(DeltaLight, delta_lights)   \
  S(VertexNormals, normals)     \
  S(TriangleUVs, uvs)           \
  S(TextureDesc, textures)      \
  S(float4, texels)             \
  S(uint, texels8)              \
  S(float, texel_decode)        \
  S(float, env_cdf)             \
  S(VertexTangents, tangents)   \
  S(VertexColors, vertex_colors)

// The path state, structure of arrays (host/render/pipeline.h, PathBuffers, allocates each with
// these names; kernels/shared/path_state.h says what the w components hold). P(type, name,
// entries, when): `entries` per path slot, per_sample (RenderSettings::samples_per_slot in the
// wavefront, 1 in the megakernel) or per_slot; `when` the integrator that needs it: all, wavefront,
// or unsorted (the wavefront without material queues). Besides these, the wavefront has two sets
// of SWELL_PATH_RAYS, this bounce's and the next's, and with material queues one uint queue per
// kind.
#define SWELL_PATH_BUFFERS(P)                         \
  P(float4, radiance, per_sample, all)                \
  P(uint2, path_keys, per_sample, wavefront)          \
  P(float4, hits, per_slot, wavefront)                \
  P(float4, shadow_origin, per_slot, wavefront)       \
  P(float4, shadow_direction, per_slot, wavefront)    \
  P(float4, shadow_contribution, per_slot, wavefront) \
  P(uint, shadow_entry, per_slot, wavefront)          \
  P(uint, identity, per_slot, unsorted)
#define SWELL_PATH_RAYS(P) P(float4, origin) P(float4, direction) P(float4, throughput)

// The kernels of swell.cl: K(name, Signature), the signature being the argument list
// SWELL_ARGS_<Signature> below (the host's <Signature>Args). The shading kernels, one per
// material kind, share one.
#define SWELL_SHADE_KERNEL_ENTRY_(K, NAME, name, vertex) K(shade_##name, Shade)
#define SWELL_KERNELS(K)                             \
  K(raygen, Raygen)                                  \
  K(intersect, Intersect)                            \
  K(intersect_sorted, IntersectSorted)               \
  SWELL_MATERIAL_KINDS(SWELL_SHADE_KERNEL_ENTRY_, K) \
  K(shade_escaped, ShadeEscaped)                     \
  K(shadow, Shadow)                                  \
  K(shadow_cutouts, ShadowCutouts)                   \
  K(accumulate, Accumulate)                          \
  K(aov, Aov)                                        \
  K(megakernel, Megakernel)                          \
  K(finish_paths, FinishPaths)
// Every signature once, for the host's structs.
#define SWELL_SIGNATURES(S)                                                                        \
  S(Raygen)                                                                                        \
  S(Intersect)                                                                                     \
  S(IntersectSorted) S(Shade) S(ShadeEscaped) S(Shadow) S(Accumulate) S(Megakernel) S(FinishPaths) \
      S(Aov) S(ShadowCutouts)

// raygen.cl: camera rays for `count` samples, the batch's entries first_entry .. (global sample
// first_sample + entry), into the ray state from entry first_slot.
#define SWELL_ARGS_Raygen(X)                                                            \
  X(constant, FrameConstants, fc)                                                       \
  X(value, ulong, first_sample)                                                         \
  X(value, uint, first_entry) X(value, uint, count) X(out, float4, ray_origin)          \
      X(out, float4, ray_direction) X(out, float4, throughput) X(out, uint2, path_keys) \
          X(out, float4, radiance) X(value, uint, first_slot)

// intersect.cl: the closest hits of the rays queue[0 .. count) of the state.
#define SWELL_ARGS_Intersect(X)                                                                   \
  X(in, BvhNode, nodes)                                                                           \
  X(in, TriangleBlock, blocks)                                                                    \
  X(in, uint, queue) X(value, uint, count) X(in, float4, ray_origin) X(in, float4, ray_direction) \
      X(out, float4, hits)

// intersect_sorted.cl: the closest hits of the state's rays 0 .. count, each path into the queue
// of the kind of material its ray hit, counted in queue_counts[count_index + kind].
#define SWELL_ARGS_IntersectSorted(X)                                                       \
  X(constant, FrameConstants, fc)                                                           \
  X(in, BvhNode, nodes)                                                                     \
  X(in, TriangleBlock, blocks) X(scene, SceneView, scene)                                   \
      X(value, uint, count) X(in, float4, ray_origin) X(in, float4, ray_direction)          \
          X(out, float4, hits) X(kind_queues, uint, queues) X(out, uint, queue_counts)      \
              X(value, int, count_index) X(out, float4, radiance) X(local, uint, group_scratch)

// shade.cl, every shade_<kind>: the paths queue[0 .. count) of this bounce's state (ray_*,
// throughput) shaded; the ones that continue written, packed, to the next bounce's state (next_*)
// and their shadow rays to the shadow arrays, counted in queue_counts[count_index] and
// [count_index + 1]; group_scratch is the queue appends' scratch (queue_append.h).
#define SWELL_ARGS_Shade(X)                                                                      \
  X(constant, FrameConstants, fc)                                                                \
  X(scene, SceneView, scene)                                                                     \
  X(in, uint, queue) X(value, uint, count) X(in, float4, hits) X(in, float4, ray_origin)         \
      X(in, float4, ray_direction) X(in, float4, throughput) X(out, float4, next_origin)         \
          X(out, float4, next_direction) X(out, float4, next_throughput) X(in, uint2, path_keys) \
              X(out, float4, radiance) X(out, float4, shadow_origin)                             \
                  X(out, float4, shadow_direction) X(out, float4, shadow_contribution)           \
                      X(out, uint, shadow_entry) X(out, uint, queue_counts)                      \
                          X(value, int, count_index) X(local, uint, group_scratch)

// shade_escaped.cl: the environment seen by the paths queue[0 .. count), which then end.
#define SWELL_ARGS_ShadeEscaped(X)                                                                \
  X(constant, FrameConstants, fc)                                                                 \
  X(scene, SceneView, scene)                                                                      \
  X(in, uint, queue) X(value, uint, count) X(in, float4, ray_origin) X(in, float4, ray_direction) \
      X(in, float4, throughput) X(out, float4, radiance)

// shadow.cl: the shadow rays 0 .. count; an unblocked one adds its contribution to
// radiance[entries[i]].
#define SWELL_ARGS_Shadow(X)                                              \
  X(in, BvhNode, nodes)                                                   \
  X(in, TriangleBlock, blocks)                                            \
  X(in, uint, entries) X(value, uint, count) X(in, float4, shadow_origin) \
      X(in, float4, shadow_direction) X(in, float4, shadow_contribution) X(out, float4, radiance)

// shadow.cl, shadow_cutouts: the same for a scene with cut-outs (a MASK or BLEND material), whose
// alpha test reads the scene (alpha.h).
#define SWELL_ARGS_ShadowCutouts(X)                                                      \
  X(in, BvhNode, nodes)                                                                  \
  X(in, TriangleBlock, blocks) X(scene, SceneView, scene) X(in, uint, entries)           \
      X(value, uint, count) X(in, float4, shadow_origin) X(in, float4, shadow_direction) \
          X(in, float4, shadow_contribution) X(out, float4, radiance)

// accumulate.cl: the radiance of the batch's `count` samples from first_sample into the film.
#define SWELL_ARGS_Accumulate(X)                                              \
  X(value, ulong, first_sample)                                               \
  X(value, uint, count)                                                       \
  X(value, uint, num_pixels) X(in, float4, radiance) X(out, float4, film_sum) \
      X(out, uint, film_count) X(out, uint, counters)

// aov.cl: the AOVs of the batch's `count` samples from first_sample into the AOV film (two float4
// per pixel), only where the render has AOVs (--aov).
#define SWELL_ARGS_Aov(X)                                                               \
  X(constant, FrameConstants, fc)                                                       \
  X(in, BvhNode, nodes)                                                                 \
  X(in, TriangleBlock, blocks) X(scene, SceneView, scene) X(value, ulong, first_sample) \
      X(value, uint, count) X(value, uint, num_pixels) X(out, float4, aov_film)

// megakernel.cl: `count` whole paths from sample first_sample, their radiance into radiance[i].
#define SWELL_ARGS_Megakernel(X)                                                        \
  X(constant, FrameConstants, fc)                                                       \
  X(in, BvhNode, nodes)                                                                 \
  X(in, TriangleBlock, blocks) X(scene, SceneView, scene) X(value, ulong, first_sample) \
      X(value, uint, count) X(out, float4, radiance)

// megakernel.cl: the state's paths 0 .. count run to their end.
#define SWELL_ARGS_FinishPaths(X)                                                      \
  X(constant, FrameConstants, fc)                                                      \
  X(in, BvhNode, nodes)                                                                \
  X(in, TriangleBlock, blocks) X(scene, SceneView, scene) X(value, uint, count)        \
      X(in, float4, ray_origin) X(in, float4, ray_direction) X(in, float4, throughput) \
          X(in, uint2, path_keys) X(out, float4, radiance) X(out, uint, counters)

#ifdef __OPENCL_C_VERSION__
// The kernel side: SWELL_PARAMS(Signature) is the parameter list of SWELL_ARGS_<Signature>, for a
// kernel's or a device function's declaration, and SWELL_PASS(Signature) the same names, to pass
// them on. Each entry expands with a leading comma, which SWELL_DROP_FIRST removes.
#define SWELL_DROP_FIRST_(first, ...) __VA_ARGS__
#define SWELL_DROP_FIRST(...) SWELL_DROP_FIRST_(__VA_ARGS__)
#define SWELL_PARAMS(Signature) SWELL_DROP_FIRST(SWELL_ARGS_##Signature(SWELL_PARAM_))
#define SWELL_PASS(Signature) SWELL_DROP_FIRST(SWELL_ARGS_##Signature(SWELL_PASS_))

#define SWELL_PARAM_(role, type, name) SWELL_PARAM_##role(type, name)
#define SWELL_PARAM_constant(type, name) , __constant const type* name
#define SWELL_PARAM_in(type, name) , __global const type* name
#define SWELL_PARAM_out(type, name) , __global type* name
#define SWELL_PARAM_value(type, name) , type name
#define SWELL_PARAM_local(type, name) , __local type* name
#define SWELL_PARAM_scene(type, name) SWELL_SCENE_BUFFERS(SWELL_SCENE_PARAM_)
#define SWELL_PARAM_kind_queues(type, name) SWELL_ALL_KINDS(SWELL_QUEUE_PARAM_, ~)
#define SWELL_SCENE_PARAM_(type, name) , __global const type* name
#define SWELL_QUEUE_PARAM_(A, NAME, name, vertex) , __global uint* name##_queue

#define SWELL_PASS_(role, type, name) SWELL_PASS_##role(name)
#define SWELL_PASS_constant(name) , name
#define SWELL_PASS_in(name) , name
#define SWELL_PASS_out(name) , name
#define SWELL_PASS_value(name) , name
#define SWELL_PASS_local(name) , name
#define SWELL_PASS_scene(name) SWELL_SCENE_BUFFERS(SWELL_SCENE_PASS_)
#define SWELL_PASS_kind_queues(name) SWELL_ALL_KINDS(SWELL_QUEUE_PASS_, ~)
#define SWELL_SCENE_PASS_(type, name) , name
#define SWELL_QUEUE_PASS_(A, NAME, name, vertex) , name##_queue
#endif  // __OPENCL_C_VERSION__

#endif  // SWELL_KERNEL_ARGS_H

// The OpenCL program swell builds: one file per stage of the wavefront, in the order a path
// meets them, plus the megakernel that runs whole paths with the same device functions.
//
//   raygen         camera rays for a batch of pixel samples                  (raygen.cl)
//   intersect      closest hit for every ray in the queue                    (intersect.cl)
//   intersect_sorted  the same, then the queue split by the kind of material hit, for scenes
//                  with more than one kind                                   (intersect_sorted.cl)
//   shade_diffuse  emission, roulette, light sampling, diffuse bounce        (shade.cl)
//   shade_glossy   the same for glossy and mirror materials, any lobe mix    (shade.cl)
//   shade_glass    the same for glass materials                              (shade.cl)
//   shade_escaped  the environment seen by rays that left the scene          (shade_escaped.cl)
//   shadow         any-hit test of the shadow rays the shade kernels queued  (shadow.cl)
//   accumulate     each path's radiance into the film                        (accumulate.cl)
//   aov            with --aov: each sample's albedo, normal and depth into the AOV film (aov.cl)
#include "accumulate.cl"
#include "aov.cl"
#include "intersect.cl"
#include "intersect_sorted.cl"
#include "megakernel.cl"
#include "raygen.cl"
#include "shade.cl"
#include "shade_escaped.cl"
#include "shadow.cl"

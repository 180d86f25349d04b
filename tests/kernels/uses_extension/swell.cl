// A kernel that needs an OpenCL extension (cl_khr_fp64, for double): scripts/gpu_targets.sh must
// reject it, which the GpuTargets.RejectsAKernelThatNeedsAnExtension test checks.
__kernel void accumulate_in_double(__global const float* in, __global double* out) {
  size_t i = get_global_id(0);
  out[i] += (double)in[i];
}

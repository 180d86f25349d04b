#!/usr/bin/env bash
# Compiles swell's kernels offline for two GPU targets, without a GPU: NVIDIA (PTX for sm_70 and
# up, through clang and libclc's OpenCL library) and AMD (gfx90a code objects, the same way).
# It fails when the kernels do not compile as OpenCL C 1.2 with every extension switched off,
# when a builtin stays unresolved after linking the OpenCL library, or when NVIDIA's assembler
# (ptxas, from the CUDA toolkit, used only if it is installed) rejects the PTX. It then prints
# what each kernel costs a GPU: registers, and the per-work-item stack that lives in slow
# local/scratch memory there.
#
# This is not NVIDIA's or AMD's own OpenCL compiler, and nothing runs: it shows that the kernels
# assume no CPU and need no extension, and what they would ask of a GPU.
#   scripts/gpu_targets.sh [output folder]     (default out/gpu_targets/; needs clang-15,
#                                               llvm-15 and libclc-15, which test.sh installs)
# SWELL_KERNEL_DIR compiles another folder's swell.cl (the test suite checks that a kernel using
# an extension fails).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
kernels="${SWELL_KERNEL_DIR:-$root/kernels}"
out="${1:-$root/out/gpu_targets}"
width="${SWELL_BVH_WIDTH:-8}"
block="${SWELL_BLOCK_SIZE:-8}"
llvm=/usr/lib/llvm-15/bin
clc=/usr/lib/clc
for tool in "$llvm/clang" "$llvm/llvm-link" "$llvm/opt" "$llvm/llc" "$llvm/llvm-nm"; do
  [ -x "$tool" ] || { echo "gpu_targets: $tool not found: apt-get install clang-15 llvm-15" >&2; exit 1; }
done
for lib in nvptx64--nvidiacl.bc amdgcn--amdhsa.bc; do
  [ -f "$clc/$lib" ] || { echo "gpu_targets: $clc/$lib not found: apt-get install libclc-15" >&2; exit 1; }
done
mkdir -p "$out"

# OpenCL C 1.2 with all extensions off (-cl-ext=-all): a double, a 64-bit atomic or any other
# extension in the kernels is a compile error here. Warnings are errors too.
compile() {  # target triple, extra clang flags, libclc library, output stem
  "$llvm/clang" -cl-std=CL1.2 -Xclang -cl-ext=-all -Xclang -finclude-default-header -Werror \
    -target "$1" $2 -DSWELL_BVH_WIDTH="$width" -DSWELL_BLOCK_SIZE="$block" -I "$kernels" \
    -O2 -emit-llvm -c "$kernels/swell.cl" -o "$out/$4.bc"
  # --only-needed: just the builtins the kernels call. The libraries' target triples are spelled
  # differently from clang's (nvptx64-unknown-nvidiacl, amdgcn-unknown-amdhsa); that is harmless.
  "$llvm/llvm-link" --only-needed "$out/$4.bc" "$clc/$3" -o "$out/$4-linked.bc" 2>/dev/null
  "$llvm/opt" -O2 "$out/$4-linked.bc" -o "$out/$4-opt.bc"
}

# NVIDIA: PTX, where an unresolved builtin would remain as an .extern .func declaration.
# ptx NAME EXTRA_FLAGS: compiles, lowers to $out/NAME.ptx and fails on unresolved builtins.
ptx() {
  compile nvptx64-nvidia-nvcl "$2" nvptx64--nvidiacl.bc "$1"
  "$llvm/llc" -mcpu=sm_70 "$out/$1-opt.bc" -o "$out/$1.ptx"
  if grep -n "^\.extern \.func" "$out/$1.ptx" >&2; then
    echo "gpu_targets: builtins left unresolved in $1.ptx (above)" >&2
    exit 1
  fi
}
ptx swell ""

ptxas="$(command -v ptxas || true)"
[ -z "$ptxas" ] && [ -x /usr/local/cuda/bin/ptxas ] && ptxas=/usr/local/cuda/bin/ptxas
if [ -n "$ptxas" ]; then
  "$ptxas" -arch=sm_90 -v "$out/swell.ptx" -o "$out/swell-sm_90.cubin" 2>"$out/ptxas.log" || {
    cat "$out/ptxas.log" >&2
    echo "gpu_targets: ptxas rejected the PTX" >&2
    exit 1
  }
fi

# The 8-lane shading code that CPU devices run (-DSWELL_SHADE_LANES=8, kernels/lanes.h) must be
# plain OpenCL C 1.2 too, though a GPU shades one path per work-item: the same check, for NVIDIA.
ptx swell-lanes8 "-DSWELL_SHADE_LANES=8"

# Scenes with cut-outs (MASK or BLEND materials) build the program with -DSWELL_ALPHA_TEST
# (host/render/device_scene.h, has_cutouts): their any-hit traversal and shadow_cutouts kernel
# must compile too.
ptx swell-alpha "-DSWELL_ALPHA_TEST=1"

# AMD: a code object; an unresolved builtin would be an undefined symbol.
# amd NAME EXTRA_FLAGS: compiles $out/NAME.s and NAME.o, and fails on undefined symbols.
amd() {
  compile amdgcn-amd-amdhsa "-mcpu=gfx90a -nogpulib $2" amdgcn--amdhsa.bc "$1-amdgcn"
  "$llvm/llc" -mtriple=amdgcn-amd-amdhsa -mcpu=gfx90a "$out/$1-amdgcn-opt.bc" -o "$out/$1.s"
  "$llvm/llc" -mtriple=amdgcn-amd-amdhsa -mcpu=gfx90a -filetype=obj "$out/$1-amdgcn-opt.bc" \
    -o "$out/$1.o"
  undefined="$("$llvm/llvm-nm" -u "$out/$1.o")"
  if [ -n "$undefined" ]; then
    echo "$undefined" >&2
    echo "gpu_targets: undefined symbols in the AMD code object $1.o (above)" >&2
    exit 1
  fi
}
amd swell-gfx90a ""
amd swell-alpha-gfx90a "-DSWELL_ALPHA_TEST=1"

# The report: per kernel, NVIDIA sm_90 registers and stack (from ptxas), AMD gfx90a VGPRs, SGPRs
# and scratch (from the code object's metadata).
/usr/bin/python3 - "$out" "${ptxas:+$out/ptxas.log}" <<'EOF' | tee "$out/report.md"
import re, sys
out, ptxas_log = sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else ""
nv = {}
if ptxas_log:
    kernel = None
    for line in open(ptxas_log):
        m = re.search(r"Compiling entry function '(\w+)'", line)
        if m:
            kernel = m.group(1)
        m = re.search(r"(\d+) bytes stack frame", line)
        if m and kernel:
            nv.setdefault(kernel, {})["stack"] = int(m.group(1))
        m = re.search(r"Used (\d+) registers", line)
        if m and kernel:
            nv.setdefault(kernel, {})["regs"] = int(m.group(1))
amd, kernel = {}, None
for line in open(f"{out}/swell-gfx90a.s"):
    m = re.match(r"\s+\.name:\s+(\w+)\s*$", line)
    if m:
        kernel = m.group(1)
    for key in ("private_segment_fixed_size", "sgpr_count", "vgpr_count"):
        m = re.match(rf"\s+\.{key}:\s+(\d+)", line)
        if m and kernel:
            amd.setdefault(kernel, {})[key] = int(m.group(1))
kernels = sorted(amd)
print("| kernel | NVIDIA sm_90 registers | NVIDIA stack (bytes) | AMD gfx90a VGPRs | AMD SGPRs | AMD scratch (bytes) |")
print("|---|---:|---:|---:|---:|---:|")
for k in kernels:
    n, a = nv.get(k, {}), amd[k]
    print(f"| {k} | {n.get('regs', 'no ptxas')} | {n.get('stack', '')} | {a.get('vgpr_count')} | "
          f"{a.get('sgpr_count')} | {a.get('private_segment_fixed_size')} |")
missing = {"raygen", "intersect", "intersect_sorted", "shade_diffuse", "shade_glossy", "shade_glass",
           "shadow", "accumulate", "megakernel"} - set(kernels)
if missing:
    sys.exit(f"gpu_targets: kernels missing from the AMD code object: {sorted(missing)}")
EOF
echo "gpu_targets: all kernels compile for nvptx64 (sm_70+, also with 8 shading lanes and with the alpha test) and amdgcn (gfx90a, also with the alpha test); report in $out/report.md"

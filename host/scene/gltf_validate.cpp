#include "scene/gltf_validate.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "core/error.h"

namespace swell {
namespace {

uint32_t read_u32(const std::string& bytes, size_t offset) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + offset, 4);  // GLB is little-endian, as is every target here
  return v;
}

std::string four_cc(const std::string& bytes, size_t offset) {
  std::string s;
  for (size_t i = 0; i < 4; ++i) {
    const unsigned char c = static_cast<unsigned char>(bytes[offset + i]);
    if (c >= 0x20 && c < 0x7F) {
      s += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      s += hex;
    }
  }
  return s;
}

constexpr uint32_t kGlbJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kGlbBin = 0x004E4942;   // "BIN\0"

// Bytes per component of a TINYGLTF_COMPONENT_TYPE_*, 0 for none.
size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;  // 5130 (DOUBLE) is not glTF 2.0's
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "an unknown type";
  }
}

// One component at p, as glTF 2.0 section 3.11 maps normalised integers to floats.
double read_component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// A contiguous run of `count` elements of `element_size` bytes, `stride` apart, from byte `offset`
// of buffer view `view`: the bytes it starts at, after checking that it lies within the view and
// the view within its buffer. `what` names the run ("/accessors/3", "/accessors/3/sparse/indices").
const unsigned char* view_range(const tinygltf::Model& model, int view, size_t offset, size_t count,
                                size_t element_size, size_t stride, const std::string& what,
                                const std::string& name) {
  auto fail = [&](const std::string& why) { throw Error(name + ": " + what + ": " + why); };
  if (view < 0 || static_cast<size_t>(view) >= model.bufferViews.size()) {
    fail("bufferView " + std::to_string(view) + " does not exist (the file has " +
         std::to_string(model.bufferViews.size()) + ")");
  }
  const tinygltf::BufferView& bv = model.bufferViews[static_cast<size_t>(view)];
  const std::string bv_name = "/bufferViews/" + std::to_string(view);
  if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model.buffers.size()) {
    throw Error(name + ": " + bv_name + ": buffer " + std::to_string(bv.buffer) +
                " does not exist (the file has " + std::to_string(model.buffers.size()) + ")");
  }
  const size_t buffer_size = model.buffers[static_cast<size_t>(bv.buffer)].data.size();
  if (bv.byteOffset > buffer_size || bv.byteLength > buffer_size - bv.byteOffset) {
    throw Error(name + ": " + bv_name + ": its " + std::to_string(bv.byteLength) +
                " bytes from byte " + std::to_string(bv.byteOffset) + " run past the " +
                std::to_string(buffer_size) + " bytes of /buffers/" + std::to_string(bv.buffer));
  }
  // The last element ends at offset + stride * (count - 1) + element_size; compared by parts, so
  // that no product can wrap.
  const size_t length = bv.byteLength;
  bool past = offset > length || element_size > length - offset;
  if (!past && count > 1) {
    const size_t room = length - offset - element_size;
    past = stride > 0 && count - 1 > room / stride;
  }
  if (past) {
    fail("its " + std::to_string(count) + " elements of " + std::to_string(element_size) +
         " bytes, " + std::to_string(stride) + " apart from byte " + std::to_string(offset) +
         ", run past the " + std::to_string(length) + " bytes of " + bv_name);
  }
  return model.buffers[static_cast<size_t>(bv.buffer)].data.data() + bv.byteOffset + offset;
}

// At most this many elements in an accessor without a buffer view (all zeros, before sparse
// values), whose count nothing else bounds: 2^26, four times DamagedHelmet's vertices a hundred
// times over, keeps a corrupt count from allocating gigabytes.
constexpr size_t kMaxZeroAccessor = size_t{1} << 26;

void apply_sparse(const tinygltf::Model& model, const tinygltf::Accessor& a, size_t element_size,
                  AccessorValues& out, const std::string& pointer, const std::string& name) {
  const auto& sp = a.sparse;
  const std::string where = pointer + "/sparse";
  if (sp.count <= 0 || static_cast<size_t>(sp.count) > a.count) {
    throw Error(name + ": " + where + ": count " + std::to_string(sp.count) +
                " must be at least 1 and at most the accessor's count " + std::to_string(a.count));
  }
  const size_t n = static_cast<size_t>(sp.count);
  const int itype = sp.indices.componentType;
  if (itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    throw Error(name + ": " + where + "/indices: componentType " + std::to_string(itype) +
                " is not an unsigned integer type (5121, 5123 or 5125)");
  }
  if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) {
    throw Error(name + ": " + where + ": a negative byteOffset");
  }
  const size_t isize = component_size(itype);
  const unsigned char* ip =
      view_range(model, sp.indices.bufferView, static_cast<size_t>(sp.indices.byteOffset), n, isize,
                 isize, where + "/indices", name);
  const unsigned char* vp =
      view_range(model, sp.values.bufferView, static_cast<size_t>(sp.values.byteOffset), n,
                 element_size, element_size, where + "/values", name);
  const size_t csize = component_size(a.componentType);
  for (size_t i = 0; i < n; ++i) {
    const double index = read_component(ip + i * isize, itype, false);
    if (!(index < static_cast<double>(a.count))) {
      throw Error(name + ": " + where + "/indices: index " +
                  std::to_string(static_cast<uint64_t>(index)) + " (element " + std::to_string(i) +
                  ") is past the accessor's " + std::to_string(a.count) + " elements");
    }
    const size_t e = static_cast<size_t>(index);
    for (int c = 0; c < out.components; ++c) {
      out.values[e * static_cast<size_t>(out.components) + static_cast<size_t>(c)] = read_component(
          vp + i * element_size + static_cast<size_t>(c) * csize, a.componentType, a.normalized);
    }
  }
}

}  // namespace

bool has_glb_magic(const std::string& bytes) {
  return bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
}

void validate_glb(const std::string& bytes, const std::string& name) {
  const size_t size = bytes.size();
  auto fail = [&](const std::string& why) { throw Error(name + ": binary glTF (GLB): " + why); };
  if (size < 12) {
    fail("truncated: the file has " + std::to_string(size) +
         " bytes, less than the 12 of the header");
  }
  if (!has_glb_magic(bytes)) {
    fail("wrong magic '" + four_cc(bytes, 0) + "' at byte 0 (a GLB file begins with 'glTF')");
  }
  const uint32_t version = read_u32(bytes, 4);
  if (version != 2) fail("version " + std::to_string(version) + " at byte 4; swell reads glTF 2");
  const uint32_t length = read_u32(bytes, 8);
  if (length > size) {
    fail("truncated: the header (byte 8) gives a length of " + std::to_string(length) +
         " bytes, the file has " + std::to_string(size));
  }
  if (length < size) {
    fail("the header (byte 8) gives a length of " + std::to_string(length) +
         " bytes, but the file has " + std::to_string(size));
  }
  size_t offset = 12;
  for (int chunk = 0; offset < length; ++chunk) {
    if (length - offset < 8) {
      fail("truncated: chunk " + std::to_string(chunk) + " at byte " + std::to_string(offset) +
           " has " + std::to_string(length - offset) + " bytes, less than its 8-byte header");
    }
    const uint32_t chunk_length = read_u32(bytes, offset);
    const uint32_t type = read_u32(bytes, offset + 4);
    if (chunk_length > length - offset - 8) {
      fail("chunk " + std::to_string(chunk) + " at byte " + std::to_string(offset) +
           " gives a length of " + std::to_string(chunk_length) + " bytes, past the end of the " +
           std::to_string(length) + "-byte file");
    }
    if (chunk == 0 && type != kGlbJson) {
      fail("the first chunk (byte " + std::to_string(offset) + ") is of type '" +
           four_cc(bytes, offset + 4) + "', not 'JSON'");
    }
    if (chunk == 0 && chunk_length == 0) fail("the JSON chunk is empty");
    if (chunk == 1 && type != kGlbBin) {
      fail("the second chunk (byte " + std::to_string(offset) + ") is of type '" +
           four_cc(bytes, offset + 4) + "', not 'BIN'");
    }
    // Chunks are padded to 4 bytes (section 4.4.3.1); later chunks of other types are ignored.
    offset += 8 + static_cast<size_t>(chunk_length);
    offset = std::min<size_t>(length, (offset + 3) & ~size_t{3});
    if (chunk >= 1) break;
  }
}

std::pair<const unsigned char*, size_t> buffer_view_bytes(const tinygltf::Model& model, int view,
                                                          const std::string& what,
                                                          const std::string& name) {
  size_t length = 0;
  if (view >= 0 && static_cast<size_t>(view) < model.bufferViews.size()) {
    length = model.bufferViews[static_cast<size_t>(view)].byteLength;
  }
  return {view_range(model, view, 0, 1, length, length, what, name), length};
}

std::string accessor_pointer(int index) {
  return "/accessors/" + std::to_string(index);
}

AccessorValues read_accessor(const tinygltf::Model& model, int index, const AccessorUse& use,
                             const std::string& name) {
  if (index < 0 || static_cast<size_t>(index) >= model.accessors.size()) {
    throw Error(name + ": " + use.what + " names accessor " + std::to_string(index) +
                ", but the file has " + std::to_string(model.accessors.size()));
  }
  const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(index)];
  const std::string pointer = accessor_pointer(index);
  auto fail = [&](const std::string& why) {
    throw Error(name + ": " + pointer + " (" + use.what + "): " + why);
  };
  if (std::find(use.types.begin(), use.types.end(), a.type) == use.types.end()) {
    std::string expected;
    for (size_t i = 0; i < use.types.size(); ++i) {
      expected += (i == 0 ? "" : i + 1 == use.types.size() ? " or " : ", ");
      expected += type_name(use.types[i]);
    }
    fail(std::string("type is ") + type_name(a.type) + ", expected " + expected);
  }
  const size_t csize = component_size(a.componentType);
  if (csize == 0) {
    fail("componentType " + std::to_string(a.componentType) +
         " is not one of glTF 2.0's (5120, 5121, 5122, 5123, 5125, 5126)");
  }
  if (use.integer_only && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                           a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                           a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT || a.normalized)) {
    fail("componentType " + std::to_string(a.componentType) + (a.normalized ? " normalised" : "") +
         " is not an unsigned integer type (5121, 5123 or 5125), as indices must be");
  }
  if (a.count == 0) fail("count is 0 (at least 1)");
  AccessorValues out;
  out.components = type_components(a.type);
  out.count = a.count;
  const size_t element_size = csize * static_cast<size_t>(out.components);
  const unsigned char* p = nullptr;
  size_t stride = element_size;
  if (a.bufferView >= 0) {
    if (static_cast<size_t>(a.bufferView) < model.bufferViews.size()) {
      const size_t bs = model.bufferViews[static_cast<size_t>(a.bufferView)].byteStride;
      if (bs != 0) {
        // Section 3.6.2.4: byteStride in [4, 252], a multiple of 4, and at least an element.
        if (bs < element_size || bs > 252 || bs % 4 != 0) {
          fail("its /bufferViews/" + std::to_string(a.bufferView) + " has byteStride " +
               std::to_string(bs) + ", which must be a multiple of 4 in [4, 252] and at least " +
               "the element's " + std::to_string(element_size) + " bytes");
        }
        stride = bs;
      }
    }
    p = view_range(model, a.bufferView, a.byteOffset, a.count, element_size, stride, pointer, name);
  } else if (a.count > kMaxZeroAccessor) {
    fail("count " + std::to_string(a.count) + " without a bufferView is more than the " +
         std::to_string(kMaxZeroAccessor) + " swell reads");
  }
  out.values.assign(a.count * static_cast<size_t>(out.components), 0.0);
  if (p) {
    for (size_t e = 0; e < a.count; ++e) {
      for (int c = 0; c < out.components; ++c) {
        out.values[e * static_cast<size_t>(out.components) + static_cast<size_t>(c)] =
            read_component(p + e * stride + static_cast<size_t>(c) * csize, a.componentType,
                           a.normalized);
      }
    }
  }
  if (a.sparse.isSparse) apply_sparse(model, a, element_size, out, pointer, name);
  return out;
}

}  // namespace swell

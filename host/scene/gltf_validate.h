// Checks of a glTF 2.0 file beside tinygltf, which parses the JSON and the GLB container but checks
// little of what the numbers in them point at: a buffer view past its buffer, an accessor past its
// buffer view, an index past the vertices. Each error names the file and the JSON pointer of the
// object at fault ("model.gltf: /accessors/3: ..."), as RFC 6901 writes it.
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace swell {

// Whether the bytes begin with the GLB magic "glTF".
bool has_glb_magic(const std::string& bytes);

// The GLB container (glTF 2.0, section 4.4, "Binary glTF Layout"): the 12-byte header (magic
// "glTF", version 2, the length of the whole file), then a JSON chunk and an optional BIN chunk,
// each an 8-byte header (length, type) and its data, within the file. Throws swell::Error naming
// `name` and the byte offset of the field at fault (a truncated file, a wrong magic, version or
// chunk type, a chunk length past the end).
void validate_glb(const std::string& bytes, const std::string& name);

// The values of an accessor, as glTF reads them (section 3.6.2): `components` per element,
// element-major; normalised integer components mapped to [0, 1] or [-1, 1] (section 3.11), other
// integers as they are; sparse values substituted at their indices (section 3.6.2.3).
struct AccessorValues {
  int components = 0;
  size_t count = 0;
  std::vector<double> values;  // count * components
  double at(size_t element, int component) const {
    return values[element * static_cast<size_t>(components) + static_cast<size_t>(component)];
  }
};

// What one use of an accessor allows, for the checks and the messages.
struct AccessorUse {
  std::string what;           // "POSITION of /meshes/0/primitives/1", for messages
  std::vector<int> types;     // TINYGLTF_TYPE_* accepted
  bool integer_only = false;  // indices: unsigned integer components, not normalised
};

// Reads accessor `index` for `use`. Throws swell::Error "name: /accessors/N: ..." when the index is
// not an accessor, its type or component type is not one `use` accepts, its buffer view or buffer
// does not exist, its elements (with the buffer view's byteStride) run past the buffer view, the
// buffer view past its buffer, or a sparse index is past the accessor's count; and
// "name: <use.what> names accessor N, but the file has M" for an index out of range.
AccessorValues read_accessor(const tinygltf::Model& model, int index, const AccessorUse& use,
                             const std::string& name);

// The bytes of buffer view `view` (an image's), after checking that the view exists and lies
// within its buffer; `what` names the reference ("/images/2/bufferView").
std::pair<const unsigned char*, size_t> buffer_view_bytes(const tinygltf::Model& model, int view,
                                                          const std::string& what,
                                                          const std::string& name);

// The JSON pointer of accessor i, "/accessors/i".
std::string accessor_pointer(int index);

}  // namespace swell

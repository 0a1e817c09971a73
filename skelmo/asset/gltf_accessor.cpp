// Reading glTF accessors defensively: every index, offset and count is checked before a byte is
// read, so that a corrupt file gives an error naming the element, never a crash.
#include <cmath>
#include <cstring>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"

namespace skelmo {
namespace {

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
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "other";
  }
}

int component_size(int component_type) {
  switch (component_type) {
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
      return 0;
  }
}

double read_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const int8_t v = *reinterpret_cast<const int8_t*>(p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0 : *p;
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
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Reads `count` elements of `components` components from a buffer view, checking the ranges.
void read_view(const tinygltf::Model& model, int view_index, size_t offset, size_t count,
               int components, int component_type, bool normalized, const std::string& where,
               std::vector<double>& out) {
  if (view_index < 0 || view_index >= int(model.bufferViews.size()))
    throw InputError(where + ": bufferView " + std::to_string(view_index) + " out of range (" +
                     std::to_string(model.bufferViews.size()) + " buffer views)");
  const auto& view = model.bufferViews[view_index];
  const std::string at = where + ": bufferView " + std::to_string(view_index);
  if (view.buffer < 0 || view.buffer >= int(model.buffers.size()))
    throw InputError(at + ": buffer " + std::to_string(view.buffer) + " out of range (" +
                     std::to_string(model.buffers.size()) + " buffers)");
  const auto& data = model.buffers[view.buffer].data;
  if (view.byteLength > data.size() || view.byteOffset > data.size() - view.byteLength)
    throw InputError(at + ": bytes [" + std::to_string(view.byteOffset) + ", " +
                     std::to_string(view.byteOffset + view.byteLength) + ") exceed buffer " +
                     std::to_string(view.buffer) + " of " + std::to_string(data.size()) +
                     " bytes (missing or truncated buffer?)");
  const size_t element = size_t(components) * component_size(component_type);
  const size_t stride = view.byteStride ? view.byteStride : element;
  if (stride < element)
    throw InputError(at + ": byteStride " + std::to_string(stride) +
                     " is smaller than an element (" + std::to_string(element) + " bytes)");
  // Compared without overflow: count and offsets come from the file.
  if (count > 0 && (offset > view.byteLength || count - 1 > (view.byteLength - offset) / stride ||
                    offset + stride * (count - 1) + element > view.byteLength))
    throw InputError(where + ": " + std::to_string(count) + " elements from byte " +
                     std::to_string(offset) + " exceed bufferView " + std::to_string(view_index) +
                     " of " + std::to_string(view.byteLength) + " bytes");
  out.reserve(out.size() + count * components);
  const unsigned char* base = data.data() + view.byteOffset + offset;
  const size_t size = component_size(component_type);
  for (size_t i = 0; i < count; ++i)
    for (int c = 0; c < components; ++c)
      out.push_back(read_component(base + i * stride + c * size, component_type, normalized));
}

std::vector<double> read_accessor(const tinygltf::Model& model, int index, int type,
                                  const std::string& where) {
  if (index < 0 || index >= int(model.accessors.size()))
    throw InputError(where + ": accessor " + std::to_string(index) + " out of range (" +
                     std::to_string(model.accessors.size()) + " accessors)");
  const auto& a = model.accessors[index];
  const std::string at = where + " (accessor " + std::to_string(index) + ")";
  if (type >= 0 && a.type != type)
    throw InputError(at + ": type " + type_name(a.type) + ", expected " + type_name(type));
  if (component_size(a.componentType) == 0)
    throw InputError(at + ": unknown componentType " + std::to_string(a.componentType));
  const int components = tinygltf::GetNumComponentsInType(a.type);
  if (components <= 0) throw InputError(at + ": unknown type " + std::to_string(a.type));
  std::vector<double> values;
  if (a.bufferView < 0) {
    if (a.count > (size_t(1) << 26))
      throw InputError(at + ": " + std::to_string(a.count) + " elements without a bufferView");
    values.assign(a.count * components, 0.0);  // glTF: an accessor without a view is zeros
  } else
    read_view(model, a.bufferView, a.byteOffset, a.count, components, a.componentType, a.normalized,
              at, values);
  if (a.sparse.isSparse) {
    const auto& s = a.sparse;
    std::vector<double> indices, sparse_values;
    read_view(model, s.indices.bufferView, s.indices.byteOffset, s.count, 1,
              s.indices.componentType, false, at + " sparse indices", indices);
    read_view(model, s.values.bufferView, s.values.byteOffset, s.count, components, a.componentType,
              a.normalized, at + " sparse values", sparse_values);
    for (size_t i = 0; i < indices.size(); ++i) {
      if (indices[i] >= a.count)
        throw InputError(at + ": sparse index " + std::to_string(size_t(indices[i])) +
                         " out of range (count " + std::to_string(a.count) + ")");
      for (int c = 0; c < components; ++c)
        values[size_t(indices[i]) * components + c] = sparse_values[i * components + c];
    }
  }
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw InputError(at + ": element " + std::to_string(i / components) +
                       " is not a finite number (NaN or Inf)");
  return values;
}

}  // namespace

std::vector<float> read_floats(const tinygltf::Model& model, int accessor, int type,
                               const std::string& where) {
  const auto values = read_accessor(model, accessor, type, where);
  for (double v : values)
    if (std::fabs(v) > 3.0e38)
      throw InputError(where + " (accessor " + std::to_string(accessor) +
                       "): a value does not fit a float");
  return std::vector<float>(values.begin(), values.end());
}

std::vector<uint32_t> read_uints(const tinygltf::Model& model, int accessor, int type,
                                 const std::string& where) {
  if (accessor >= 0 && accessor < int(model.accessors.size()) &&
      model.accessors[accessor].componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
    throw InputError(where + " (accessor " + std::to_string(accessor) +
                     "): float components, expected integers");
  const auto values = read_accessor(model, accessor, type, where);
  // Signed components (BYTE, SHORT) may be negative: converting those is undefined (fuzz_gltf).
  for (size_t i = 0; i < values.size(); ++i)
    if (values[i] < 0)
      throw InputError(where + " (accessor " + std::to_string(accessor) + "): value " +
                       std::to_string(i) + " is " + std::to_string(int64_t(values[i])) +
                       ", expected an index (not negative)");
  return std::vector<uint32_t>(values.begin(), values.end());
}

int accessor_count(const tinygltf::Model& model, int accessor, const std::string& where) {
  if (accessor < 0 || accessor >= int(model.accessors.size()))
    throw InputError(where + ": accessor " + std::to_string(accessor) + " out of range (" +
                     std::to_string(model.accessors.size()) + " accessors)");
  return int(model.accessors[accessor].count);
}

Transform node_transform(const tinygltf::Node& node, const std::string& where) {
  auto finite = [&](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x)) throw InputError(where + ": " + what + " is not finite (NaN or Inf)");
  };
  // The spec's lengths (glTF 2.0, node): a field of another length would be dropped and the
  // rest pose would move.
  auto length = [&](const std::vector<double>& v, size_t n, const char* what) {
    if (!v.empty() && v.size() != n)
      throw InputError(where + ": " + what + " has " + std::to_string(v.size()) +
                       " numbers; it must have " + std::to_string(n));
  };
  length(node.matrix, 16, "matrix");
  length(node.translation, 3, "translation");
  length(node.rotation, 4, "rotation");
  length(node.scale, 3, "scale");
  finite(node.matrix, "matrix");
  finite(node.translation, "translation");
  finite(node.rotation, "rotation");
  finite(node.scale, "scale");
  if (node.matrix.size() == 16) {
    Eigen::Matrix4f m;
    for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = float(node.matrix[i]);  // column-major
    return Transform::from_matrix(m);
  }
  Transform t;
  if (node.translation.size() == 3)
    t.translation = Eigen::Vector3d(node.translation.data()).cast<float>();
  if (node.rotation.size() == 4) {
    t.rotation = Eigen::Quaternionf(float(node.rotation[3]), float(node.rotation[0]),
                                    float(node.rotation[1]), float(node.rotation[2]));
    if (t.rotation.norm() < 1e-6f) throw InputError(where + ": rotation is a zero quaternion");
    t.rotation.normalize();
  }
  if (node.scale.size() == 3) t.scale = Eigen::Vector3d(node.scale.data()).cast<float>();
  return t;
}

std::vector<Eigen::Matrix4f> GltfSource::node_globals(const std::vector<Transform>& locals) const {
  std::vector<Eigen::Matrix4f> global(locals.size(), Eigen::Matrix4f::Identity());
  for (int n : node_order) {
    const Eigen::Matrix4f local = locals[n].matrix();
    global[n] = node_parent[n] < 0 ? local : Eigen::Matrix4f(global[node_parent[n]] * local);
  }
  return global;
}

}  // namespace skelmo

#include "skelmo/asset/import.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "skelmo/asset/assimp_import.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/core/error.h"

namespace skelmo {

std::string readable_formats() {
  return "glb gltf, and through Assimp: " + assimp_extensions();
}

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

}  // namespace

bool rigged_extension(const std::string& extension) {
  const std::string ext = lower(extension);
  for (const char* e : {".glb", ".gltf"})
    if (ext == e) return true;
  for (const char* e : {".fbx", ".dae", ".x", ".smd", ".md5mesh", ".ms3d", ".b3d", ".iqm"})
    if (ext == e) return assimp_reads(ext);
  return false;
}

Asset import_asset(const std::string& path, const ImportOptions& options) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  std::error_code ec;
  // A missing file, a folder or a FIFO: the glTF path's checks word it, whatever the extension.
  if (ext == ".glb" || ext == ".gltf" || !std::filesystem::is_regular_file(path, ec))
    return import_gltf(path, options);
  if (!ext.empty() && assimp_reads(ext)) return import_assimp(path, options);
  throw InputError(path + ": " + (ext.empty() ? "no extension" : "unknown format '" + ext + "'") +
                   " (SkelMo reads " + readable_formats() + ")");
}

}  // namespace skelmo

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"
#include "skelmo/core/limits.h"

// The files an asset is read from, whatever its format: the asset itself and what it refers to
// (glTF uris, Assimp's textures and external files), confined to the asset's folder.
namespace skelmo {

namespace {
// "more than the run.limits.file_bytes limit of 2147483648 bytes"
std::string file_bytes_limit() {
  return "more than the run.limits.file_bytes limit of " + std::to_string(limits().file_bytes) +
         " bytes";
}
}  // namespace

void check_asset_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(
        path + (std::filesystem::exists(path, ec) ? ": not a regular file" : ": cannot open file"));
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read its size");
  if (size > uintmax_t(limits().file_bytes))
    throw InputError(path + ": " + std::to_string(size) + " bytes, " + file_bytes_limit());
  if (size == 0) throw InputError(path + ": empty file");
}

// The file's bytes: a regular file within run.limits.file_bytes (the GLB's own limit is 4 GiB).
std::vector<unsigned char> read_asset_bytes(const std::string& path) {
  check_asset_file(path);
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)))
    throw InputError(path + ": cannot read file");
  return bytes;
}

std::string confinement_problem(const std::filesystem::path& folder, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path file = fs::weakly_canonical(path, ec);
  const auto [end, _] = std::mismatch(folder.begin(), folder.end(), file.begin(), file.end());
  if (ec || end != folder.end())
    return "outside the asset's folder " + folder.string() + ": refused";
  if (!fs::is_regular_file(file, ec)) return "not a regular file: refused";
  const uintmax_t size = fs::file_size(file, ec);
  if (ec) return "cannot read its size";
  if (size > uintmax_t(limits().file_bytes))
    return std::to_string(size) + " bytes, " + file_bytes_limit() + ": refused";
  return "";
}

std::filesystem::path asset_folder(const std::string& path) {
  return std::filesystem::weakly_canonical(std::filesystem::absolute(path)).parent_path();
}

}  // namespace skelmo

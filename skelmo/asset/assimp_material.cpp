#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>

#include "skelmo/asset/assimp_scene.h"
#include "skelmo/core/error.h"
#include "skelmo/core/log.h"

namespace skelmo::assimp {
namespace {

namespace fs = std::filesystem;

// The image bytes of a material's texture path: embedded ("*N" or by name), or a file next to
// the asset. Empty (with a warning) when it is missing or not an image OpenCV decodes.
std::vector<unsigned char> texture_bytes(Builder& b, const std::string& texture,
                                         const std::string& where) {
  std::vector<unsigned char> bytes;
  if (const aiTexture* t = b.scene.GetEmbeddedTexture(texture.c_str())) {
    if (t->mHeight == 0) {
      const auto* p = reinterpret_cast<const unsigned char*>(t->pcData);
      bytes.assign(p, p + t->mWidth);
    } else {  // uncompressed aiTexel rows: b, g, r, a, as OpenCV's BGRA
      cv::Mat bgra(int(t->mHeight), int(t->mWidth), CV_8UC4, t->pcData);
      cv::imencode(".png", bgra, bytes);
    }
  } else {
    std::string name = texture;
    std::replace(name.begin(), name.end(), '\\', '/');
    const bool absolute = fs::path(name).is_absolute() ||
                          (name.size() > 1 && name[1] == ':' && std::isalpha(name[0]));
    fs::path file = fs::path(b.path).parent_path() / name;
    // Authoring tools write absolute paths of the machine the asset was made on: the file is then
    // looked for by its name in the asset's folder.
    if (absolute && !confinement_problem(b.folder, name).empty()) {
      file = b.folder / fs::path(name).filename();
      log::get("asset")->warn("{}: texture '{}' is an absolute path: reading {} instead", where,
                              texture, file.string());
    }
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      log::get("asset")->warn("{}: texture '{}' not found: using the base colour only", where,
                              file.string());
      return {};
    }
    const std::string problem = confinement_problem(b.folder, file.string());
    if (!problem.empty()) throw InputError(where + ": texture '" + texture + "': " + problem);
    bytes = read_asset_bytes(file.string());
  }
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (decoded.empty()) {
    log::get("asset")->warn("{}: texture '{}' is not an image SkelMo decodes: base colour only",
                            where, texture);
    return {};
  }
  const bool png = bytes.size() > 3 && bytes[0] == 0x89 && bytes[1] == 'P';
  const bool jpeg = bytes.size() > 2 && bytes[0] == 0xFF && bytes[1] == 0xD8;
  if (!png && !jpeg) cv::imencode(".png", decoded, bytes);  // glTF images are PNG or JPEG
  return bytes;
}

}  // namespace

// One glTF material per Assimp material: the base colour and its texture (embedded in the model
// as glTF.image bytes, as the glTF loader keeps them).
void add_materials(Builder& b) {
  for (unsigned m = 0; m < b.scene.mNumMaterials; ++m) {
    const aiMaterial& source = *b.scene.mMaterials[m];
    const std::string where = b.path + ": material " + std::to_string(m);
    tinygltf::Material material;
    material.name = source.GetName().C_Str();
    aiColor4D color(1, 1, 1, 1);
    if (source.Get(AI_MATKEY_BASE_COLOR, color) != AI_SUCCESS)
      source.Get(AI_MATKEY_COLOR_DIFFUSE, color);
    material.pbrMetallicRoughness.baseColorFactor = {color.r, color.g, color.b, color.a};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 1.0;
    aiString texture;
    if (source.GetTexture(aiTextureType_BASE_COLOR, 0, &texture) == AI_SUCCESS ||
        source.GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS) {
      std::vector<unsigned char> bytes = texture_bytes(b, texture.C_Str(), where);
      if (!bytes.empty()) {
        tinygltf::Image image;
        image.name = texture.C_Str();
        image.image = std::move(bytes);
        image.as_is = true;
        b.model.images.push_back(image);
        tinygltf::Texture t;
        t.source = int(b.model.images.size()) - 1;
        b.model.textures.push_back(t);
        material.pbrMetallicRoughness.baseColorTexture.index = int(b.model.textures.size()) - 1;
      }
    }
    b.model.materials.push_back(material);
  }
}

}  // namespace skelmo::assimp

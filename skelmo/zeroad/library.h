#pragma once
// `skelmo import 0ad`: the game's art archive -> one animated GLB per character (a skinned mesh
// under art/meshes/skeletal/ with every clip its actors play) and index.json (datasets/README.md,
// "Imported characters"). What cannot be converted is listed in the index with the reason.
//
// Species held out for an independent evaluation (kReservedSpecies) are never read unless asked
// for by name: neither their meshes nor their clips nor their textures.
#include <string>
#include <vector>

namespace skelmo::zeroad {

// Species -> family, matched in order on the mesh path (lower case); the first match wins.
struct SpeciesRule {
  const char* pattern;  // a substring of the mesh entry
  const char* species;
  const char* family;
};
const std::vector<SpeciesRule>& species_rules();
struct Species {
  std::string species, family;
};
// The species and family of a mesh entry; an unknown mesh is its own species, family "other".
Species species_of(const std::string& mesh_entry);

// Giraffes, crocodiles, peacocks, elephants (all kinds), sharks and walruses.
const std::vector<std::string>& reserved_species();

struct ImportRequest {
  std::string archive;                // the public.zip
  std::string out;                    // the folder for the GLBs and index.json
  std::vector<std::string> species;   // import only these (empty: every unreserved species)
  std::vector<std::string> reserved;  // reserved species to import too, by name
};

struct ImportReport {
  int characters = 0, clips = 0;
  int skipped_characters = 0, skipped_clips = 0;
  int reserved_characters = 0;  // held out, not read
  std::string index;            // path of index.json
};

// The default archive: $SKELMO_0AD_ROOT or /usr/share/games/0ad, then mods/public/public.zip.
std::string default_archive(const std::string& root = "");

// Writes <out>/<name>.glb per character (atomically) and <out>/index.json last. InputError when
// the archive cannot be read or `out` cannot be written; each character or clip that cannot be
// converted is listed in the index instead.
ImportReport import_library(const ImportRequest& request);

}  // namespace skelmo::zeroad

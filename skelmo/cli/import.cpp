// skelmo import 0ad [--root DIR] --out datasets/0ad [--species a,b] [--reserved x]
// Real characters from the game 0 A.D.'s art (Debian's 0ad-data; scripts/setup.sh --real-data):
// one animated GLB per character and an index.json, read from the archive in place.
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/core/log.h"
#include "skelmo/zeroad/library.h"

namespace skelmo::cli {
namespace {

struct ImportArgs {
  std::string root, out = "datasets/0ad";
  std::vector<std::string> species, reserved;
};

void run_import(const ImportArgs& args) {
  zeroad::ImportRequest request;
  request.archive = zeroad::default_archive(args.root);
  request.out = args.out;
  request.species = args.species;
  request.reserved = args.reserved;
  const auto report = zeroad::import_library(request);
  log::get("import")->info(
      "{} characters with {} clips -> {} ({} characters and {} clips not converted, listed with "
      "the reason; {} characters of reserved species not read)",
      report.characters, report.clips, report.index, report.skipped_characters,
      report.skipped_clips, report.reserved_characters);
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto* command = app.add_subcommand("import", "convert a library of rigged art into GLBs");
  command->require_subcommand(1);
  auto* zeroad = command->add_subcommand(
      "0ad", "the game 0 A.D.'s characters and animations (Debian 0ad-data, CC-BY-SA 3.0)");
  auto args = std::make_shared<ImportArgs>();
  zeroad
      ->add_option("--root", args->root,
                   "the game's data folder or its public.zip (default $SKELMO_0AD_ROOT or "
                   "/usr/share/games/0ad)")
      ->type_name("DIR");
  zeroad->add_option("--out", args->out, "folder for the GLBs and index.json")
      ->capture_default_str();
  zeroad->add_option("--species", args->species, "import only these species")->delimiter(',');
  zeroad
      ->add_option("--reserved", args->reserved,
                   "also import these species held out for an independent evaluation (giraffe, "
                   "crocodile, peacock, elephant, shark, walrus)")
      ->delimiter(',');
  zeroad->callback([args] { run_import(*args); });
}

}  // namespace skelmo::cli

// zenith landmark ids | print
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "commands.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/landmark/generator.hpp"
#include "zenith/landmark/landmark_map.hpp"

namespace zenith::cli {

namespace {

int RunIds(const ParsedArgs& args) {
  const long long count = args.GetInt("count", 0);
  const long long min_distance = args.GetInt("min-distance", 2);
  const long long min_weight = args.GetInt("min-dots", 1);
  const auto ids = SelectIds(static_cast<int>(count), static_cast<int>(min_distance),
                             static_cast<int>(min_weight));
  if (static_cast<long long>(ids.size()) < count) {
    throw InputError("only " + std::to_string(ids.size()) + " IDs have pairwise distance >= " +
                     std::to_string(min_distance) + " (asked for " + std::to_string(count) + ")");
  }
  for (int id : ids) std::cout << id << "\n";
  return 0;
}

std::string Extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

int RunPrint(const ParsedArgs& args) {
  std::vector<int> ids;
  for (const auto& text : args.positionals()) ids.push_back(static_cast<int>(ParseInt("ID", text)));
  if (const auto id = args.GetOptional("id"))
    ids.insert(ids.begin(), static_cast<int>(ParseInt("--id", *id)));
  if (ids.empty()) throw UsageError("give --id N (or several IDs as arguments with --sheet)");
  for (int id : ids) {
    if (!IsValidId(id)) {
      throw UsageError(
          "ID " + std::to_string(id) +
          " is not a valid landmark ID (no corner bit 1, 8, 4096, 32768; at least one data bit)");
    }
  }
  const std::string type_name = args.GetOr("type", "default");
  std::optional<LandmarkMap> map;
  if (const auto path = args.GetOptional("map")) map = LoadLandmarkMap(*path);
  LandmarkType type = LandmarkTypeFromArgs(args, map ? &*map : nullptr);
  if (args.Has("mirrored")) type.mirrored = true;
  const std::string out = args.Get("out");
  const std::string ext = Extension(out);
  std::vector<Drawing> pages;
  if (const auto sheet = args.GetOptional("sheet")) {
    Paper paper;
    if (*sheet == "A4" || *sheet == "a4")
      paper = Paper::kA4;
    else if (*sheet == "letter")
      paper = Paper::kLetter;
    else
      throw UsageError("--sheet: expected A4 or letter");
    pages = DrawSheets(ids, type, type_name, paper);
  } else {
    if (ids.size() > 1) throw UsageError("several IDs need --sheet A4|letter");
    pages.push_back(DrawLandmark(ids.front(), type, type_name));
  }
  const double dpi = args.GetDouble("dpi", 600.0);
  if (ext == "pdf") {
    WriteFileAtomic(out, DrawingsToPdf(pages));
  } else if (ext == "svg" || ext == "png") {
    if (pages.size() > 1)
      throw UsageError(std::to_string(pages.size()) + " pages do not fit in one ." + ext +
                       "; use .pdf");
    WriteFileAtomic(out, ext == "svg" ? DrawingToSvg(pages.front())
                                      : EncodePngWithDpi(DrawingToImage(pages.front(), dpi), dpi));
  } else {
    throw UsageError("--out: expected a .svg, .pdf or .png file name");
  }
  std::cerr << "wrote " << out << " (" << ids.size() << " landmark" << (ids.size() > 1 ? "s" : "")
            << ", " << pages.size() << " page" << (pages.size() > 1 ? "s" : "") << ", pitch "
            << type.pitch_m * 1000 << " mm, dot " << type.dot_diameter_m * 1000 << " mm)\n";
  return 0;
}

}  // namespace

std::vector<CommandSpec> LandmarkCommands() {
  return {
      {"landmark ids",
       "choose landmark IDs with a minimum Hamming distance",
       "",
       false,
       {{"count", "N", "how many IDs", true, 1, kValidIdCount},
        {"min-distance", "D", "minimum number of differing data dots (default 2)", false, 1, 12},
        {"min-dots", "W", "minimum number of data dots per ID (default 1)", false, 1, 12}},
       "With --min-distance 2 a single missed or spurious dot turns a landmark into an ID that\n"
       "is not in the installation, instead of into another landmark. Prints one ID a line.",
       RunIds},
      {"landmark print",
       "draw landmarks at exact scale as SVG, PDF or PNG",
       "[ID...]",
       false,
       {{"id", "N", "the landmark ID"},
        {"type", "T", "landmark type: default (50 mm pitch), led08, or one from --map"},
        {"map", "MAP", "take the landmark type from this map"},
        {"mirrored", "", "draw the mirrored pattern"},
        {"sheet", "A4|letter", "lay out many IDs on pages (IDs as arguments)"},
        {"dpi", "DPI", "resolution of PNG output (default 600)", false, 72, 4800},
        {"out", "FILE", "output .svg, .pdf or .png", true}},
       "Print at 100 % scale (no 'fit to page'). The printed face is what the camera sees;\n"
       "never mirror it when mounting.",
       RunPrint},
  };
}

}  // namespace zenith::cli

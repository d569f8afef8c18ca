#include "codegen/output_folder.h"

#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "engine/lang/diagnostics.h"

namespace pneumo::codegen {

namespace fs = std::filesystem;

namespace {

// Staging folders are named so: never counted as the user's files.
constexpr const char* kStagingPrefix = ".pneumo-staging-";

bool isStaging(const fs::path& entry) {
  return entry.filename().string().rfind(kStagingPrefix, 0) == 0;
}

// The files a manifest lists (relative paths, one a line; '#' lines are comments).
std::set<std::string> readManifest(const fs::path& manifest) {
  std::set<std::string> files;
  std::ifstream in(manifest);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') files.insert(line);
  }
  return files;
}

void writeManifest(const fs::path& dir, const std::vector<std::string>& files) {
  const fs::path manifest = dir / kManifestName,
                 temporary = dir / (std::string(kManifestName) + ".tmp");
  {
    std::ofstream out(temporary, std::ios::binary);
    out << "# The files pneumo codegen wrote in this folder. A new run into this folder replaces "
           "or\n"
           "# removes these and only these; it refuses to replace any other file.\n";
    for (const std::string& f : files) out << f << "\n";
    out.close();
    if (!out)
      throw std::runtime_error("cannot write '" + temporary.string() + "' (is the device full?)");
  }
  std::error_code ec;
  fs::rename(temporary, manifest, ec);
  if (ec) throw std::runtime_error("cannot write '" + manifest.string() + "': " + ec.message());
}

}  // namespace

std::string OutputFolder::problem(const std::string& directory, bool force) {
  std::error_code ec;
  const fs::path dir(directory);
  const fs::file_status status = fs::status(dir, ec);
  if (!fs::exists(status)) return "";
  if (!fs::is_directory(status))
    return "-o '" + directory + "' is not a folder: codegen writes a folder of files";
  if (force || fs::exists(dir / kManifestName, ec)) return "";
  std::vector<std::string> found;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!isStaging(it->path())) found.push_back(it->path().filename().string());
  }
  if (found.empty()) return "";
  std::sort(found.begin(), found.end());
  std::string names;
  for (std::size_t k = 0; k < found.size() && k < 3; ++k) names += (k ? ", " : "") + found[k];
  if (found.size() > 3) names += ", ...";
  return "-o '" + directory + "' is a folder with files (" + names +
         ") that pneumo did not write (it has no " + kManifestName +
         "): choose a new or empty folder, or give --force to write beside them (a file " +
         "pneumo would replace is refused even then)";
}

OutputFolder::OutputFolder(std::string directory, bool force) : dir_(std::move(directory)) {
  if (std::string why = problem(dir_, force); !why.empty()) throw lang::ModelError({}, why);
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw lang::ModelError({}, "cannot create the folder '" + dir_ + "': " + ec.message());
  previous_ = readManifest(fs::path(dir_) / kManifestName);
  std::string name = (fs::path(dir_) / (std::string(kStagingPrefix) + "XXXXXX")).string();
  if (!::mkdtemp(name.data())) {
    throw lang::ModelError({}, "cannot write in the folder '" + dir_ + "': " +
                                   std::error_code(errno, std::generic_category()).message());
  }
  staging_ = name;
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
}

std::vector<std::string> OutputFolder::commit() {
  const fs::path dir(dir_), staging(staging_);
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(staging)) {
    if (entry.is_regular_file())
      files.push_back(fs::relative(entry.path(), staging).generic_string());
  }
  std::sort(files.begin(), files.end());
  // Nothing moves while one file would replace a file of the user's.
  std::vector<std::string> refused;
  for (const std::string& f : files) {
    std::error_code ec;
    const bool exists = fs::exists(fs::symlink_status(dir / f, ec));
    if (f == kManifestName || (exists && !previous_.count(f))) refused.push_back(f);
  }
  if (!refused.empty()) {
    std::string names;
    for (std::size_t k = 0; k < refused.size() && k < 5; ++k)
      names += (k ? ", '" : "'") + (dir / refused[k]).string() + "'";
    if (refused.size() > 5) names += " and " + std::to_string(refused.size() - 5) + " more";
    throw lang::ModelError(
        {}, "codegen would replace " + names + ", which pneumo did not write (not listed in " +
                (dir / kManifestName).string() +
                "); nothing was written: move those files away or choose another folder");
  }
  // Listed before they move, so that a run cut short leaves no file the manifest does not know.
  std::set<std::string> all = previous_;
  all.insert(files.begin(), files.end());
  writeManifest(dir, std::vector<std::string>(all.begin(), all.end()));
  for (const std::string& f : files) {
    std::error_code ec;
    fs::create_directories((dir / f).parent_path(), ec);
    if (!ec) fs::rename(staging / f, dir / f, ec);
    if (ec)
      throw lang::ModelError({}, "cannot write '" + (dir / f).string() + "': " + ec.message());
  }
  // Files an earlier run wrote that this one did not (an FMU's files after a run without --fmu).
  for (const std::string& f : previous_) {
    std::error_code ec;
    if (!std::binary_search(files.begin(), files.end(), f) &&
        fs::is_regular_file(fs::symlink_status(dir / f, ec))) {
      fs::remove(dir / f, ec);
      // Its folders too, once empty (fs::remove leaves a folder that still holds files).
      for (fs::path up = fs::path(f).parent_path(); !ec && !up.empty(); up = up.parent_path()) {
        if (!fs::remove(dir / up, ec)) break;
      }
    }
  }
  writeManifest(dir, files);
  return files;
}

}  // namespace pneumo::codegen

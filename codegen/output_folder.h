// The folder `pneumo codegen -o DIR` writes, so that no file of the user's is overwritten:
// the code is generated into a staging folder inside DIR, then each file is moved into place,
// and DIR/pneumo-manifest.txt lists what pneumo wrote. A later run may replace or remove the
// files of that list and only those.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace pneumo::codegen {

// The manifest's name in the output folder.
inline constexpr const char* kManifestName = "pneumo-manifest.txt";

class OutputFolder {
 public:
  // Why directory cannot be written ("" when it can): not a folder, or a folder with files but
  // without a manifest of its own (unless force).
  static std::string problem(const std::string& directory, bool force);

  // Creates directory (when absent) and a fresh staging folder in it. Throws
  // std::runtime_error when it cannot.
  OutputFolder(std::string directory, bool force);
  // Removes the staging folder (and what is left in it).
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where to generate.
  const std::string& staging() const { return staging_; }
  // Moves every file of the staging folder into the folder, writes the manifest and removes
  // the files of the previous manifest that were not generated again. Before moving anything,
  // refuses (lang::ModelError naming them) files that would replace one the previous manifest
  // does not list. Returns the files written, relative to the folder.
  std::vector<std::string> commit();

 private:
  std::string dir_, staging_;
  std::set<std::string> previous_;
};

}  // namespace pneumo::codegen

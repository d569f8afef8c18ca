#include "engine/regress/reference_results.h"

#include <fnmatch.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <system_error>

#include "engine/lang/csv_table.h"

namespace pneumo::regress {

namespace fs = std::filesystem;

std::vector<ReferenceFolder> findReferenceFolders(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw lang::ModelError({}, "--reference " + root +
                                   ": not a folder (give the folder that holds one folder per "
                                   "example class, e.g. REF/Lib/Examples/Step/Step.csv)");
  }
  std::vector<ReferenceFolder> found;
  fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec);
  if (ec) throw lang::ModelError({}, "--reference " + root + ": cannot be read: " + ec.message());
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) throw lang::ModelError({}, "--reference " + root + ": cannot be read: " + ec.message());
    if (!it->is_directory(ec)) continue;
    const fs::path folder = it->path();
    if (!fs::is_regular_file(folder / "comparisonSignals.txt", ec)) continue;
    std::string className;
    for (const fs::path& part : fs::relative(folder, root, ec)) {
      if (!className.empty()) className.push_back('.');
      className.append(part.string());
    }
    if (className.empty() || className == ".") continue;
    const std::string name = folder.filename().string();
    found.push_back({className, folder.string(), (folder / (name + ".csv")).string(),
                     (folder / "comparisonSignals.txt").string()});
  }
  std::sort(found.begin(), found.end(), [](const ReferenceFolder& a, const ReferenceFolder& b) {
    return a.className < b.className;
  });
  return found;
}

bool classSelected(const std::string& className, const std::string& pattern) {
  if (pattern.find_first_of("*?[") != std::string::npos)
    return fnmatch(pattern.c_str(), className.c_str(), 0) == 0;
  return className == pattern ||
         (className.size() > pattern.size() && className.compare(0, pattern.size(), pattern) == 0 &&
          className[pattern.size()] == '.');
}

namespace {

std::string trimmed(std::string_view text) {
  const std::size_t a = text.find_first_not_of(" \t\r");
  if (a == std::string_view::npos) return {};
  const std::size_t b = text.find_last_not_of(" \t\r");
  return std::string(text.substr(a, b - a + 1));
}

}  // namespace

std::vector<std::string> readComparisonSignals(lang::SourceManager& sources,
                                               const std::string& path) {
  const lang::SourceFile* file = sources.load(path);
  std::vector<std::string> names;
  std::set<std::string> seen;
  bool sawTime = false;
  const auto lines = static_cast<std::uint32_t>(file->lineStarts.size());
  for (std::uint32_t line = 1; line <= lines; ++line) {
    std::string name = trimmed(file->lineText(line));
    if (name.empty()) continue;
    const lang::SourceLoc loc{file, line, 1};
    if (!sawTime) {
      if (name != "time") {
        throw lang::ModelError(loc,
                               "the first line of comparisonSignals.txt must be 'time' "
                               "(then one signal name a line), not '" +
                                   name + "'");
      }
      sawTime = true;
      continue;
    }
    if (!seen.insert(name).second)
      throw lang::ModelError(loc, "the signal '" + name + "' is listed twice");
    names.push_back(std::move(name));
  }
  if (names.empty()) {
    throw lang::ModelError({}, path + ": no signal to compare: list one signal name a line "
                                      "after 'time'");
  }
  return names;
}

Trajectory readReferenceCsv(lang::SourceManager& sources, const std::string& path,
                            const std::vector<std::string>& signals) {
  const lang::SourceFile* file = sources.load(path);
  if (trimmed(file->text).empty()) {
    throw lang::ModelError({}, path + ": the reference result is empty (it needs a header "
                                      "\"time\",\"SIGNAL\",... and rows of numbers)");
  }
  const lang::CsvTable table = lang::readCsvTable(*file, lang::CsvHeader::Required);
  if (table.header.empty() || table.header[0].text != "time") {
    throw lang::ModelError(table.header.empty() ? lang::SourceLoc{file, 1, 1} : table.header[0].loc,
                           "the first column of a reference result must be \"time\"");
  }
  Trajectory ref;
  std::vector<std::size_t> columnOf;
  for (const std::string& signal : signals) {
    std::size_t c = 1;
    while (c < table.header.size() && table.header[c].text != signal) ++c;
    if (c == table.header.size()) {
      throw lang::ModelError(table.header[0].loc,
                             "the comparison signal '" + signal +
                                 "' is not a column of this reference result (its header "
                                 "lists the columns; comparisonSignals.txt the signals)");
    }
    columnOf.push_back(c);
    ref.names.push_back(signal);
  }
  ref.columns.assign(signals.size(), {});
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& row = table.rows[r];
    if (!ref.time.empty() && row[0] < ref.time.back()) {
      char text[96];
      std::snprintf(text, sizeof text, "time goes back: %.17g after %.17g", row[0],
                    ref.time.back());
      throw lang::ModelError(table.rowLoc[r], text);
    }
    ref.time.push_back(row[0]);
    for (std::size_t s = 0; s < columnOf.size(); ++s) ref.columns[s].push_back(row[columnOf[s]]);
  }
  if (ref.time.size() < 2 || !(ref.time.back() > ref.time.front()))
    throw lang::ModelError({}, path + ": a reference result needs rows over a time span");
  return ref;
}

}  // namespace pneumo::regress

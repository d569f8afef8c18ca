#include "engine/lang/csv_table.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace pneumo::lang {

namespace {

bool blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trimmed(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && blank(s[a])) ++a;
  while (b > a && blank(s[b - 1])) --b;
  return s.substr(a, b - a);
}

// The line without the byte order mark (line 1 only), and the columns the mark takes.
std::string_view lineWithoutBom(const SourceFile& file, std::uint32_t line, std::uint32_t& skip) {
  std::string_view text = file.lineText(line);
  skip = 0;
  if (line == 1 && text.substr(0, 3) == "\xEF\xBB\xBF") {
    skip = 3;
    text.remove_prefix(3);
  }
  return text;
}

bool commentOrBlank(std::string_view text) {
  std::string_view t = trimmed(text);
  return t.empty() || t[0] == '#';
}

}  // namespace

std::vector<CsvCell> csvCells(const SourceFile& file, std::uint32_t line) {
  std::uint32_t skip = 0;
  const std::string_view text = lineWithoutBom(file, line, skip);
  std::vector<CsvCell> cells;
  std::size_t k = 0;
  while (true) {
    std::size_t start = k;
    while (start < text.size() && blank(text[start])) ++start;
    CsvCell cell;
    cell.loc = {&file, line, static_cast<std::uint32_t>(skip + start + 1)};
    std::size_t end = start;
    if (start < text.size() && text[start] == '"') {
      // A quoted cell: up to the closing quote, then up to the next comma.
      std::size_t q = start + 1;
      for (; q < text.size(); ++q) {
        if (text[q] != '"') {
          cell.text += text[q];
        } else if (q + 1 < text.size() && text[q + 1] == '"') {
          cell.text += '"';
          ++q;
        } else {
          break;
        }
      }
      end = text.find(',', q < text.size() ? q : text.size());
      if (end == std::string_view::npos) end = text.size();
    } else {
      end = text.find(',', start);
      if (end == std::string_view::npos) end = text.size();
      cell.text = std::string(trimmed(text.substr(start, end - start)));
    }
    cells.push_back(std::move(cell));
    if (end >= text.size()) break;
    k = end + 1;
  }
  return cells;
}

bool parseFiniteNumber(std::string_view text, double& value) {
  const std::string cell(trimmed(text));
  if (cell.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size() || !std::isfinite(v)) return false;
  value = v;
  return true;
}

CsvTable readCsvTable(const SourceFile& file, const CsvLayout& layout) {
  CsvTable table;
  bool first = true;
  for (std::uint32_t line = 1; line <= file.lineStarts.size(); ++line) {
    std::uint32_t skip = 0;
    if (commentOrBlank(lineWithoutBom(file, line, skip))) continue;
    std::vector<CsvCell> cells = csvCells(file, line);
    // The first cell that is not a finite number, if any.
    std::vector<double> row;
    row.reserve(cells.size());
    const CsvCell* bad = nullptr;
    const bool corner = layout.cornerLabel && table.rows.empty();
    for (const CsvCell& cell : cells) {
      double v = 0.0;
      if (corner && row.empty()) {
        row.push_back(v);
        continue;
      }
      if (!parseFiniteNumber(cell.text, v)) {
        bad = &cell;
        break;
      }
      row.push_back(v);
    }
    if (first) {
      first = false;
      if (layout.header == CsvHeader::Required || bad) {
        table.header = std::move(cells);
        continue;
      }
    }
    const std::size_t width = !table.header.empty() ? table.header.size()
                              : !table.rows.empty() ? table.rows.front().size()
                                                    : cells.size();
    if (!layout.raggedRows && cells.size() != width) {
      throw ModelError({&file, line, 1}, "this row has " + std::to_string(cells.size()) +
                                             " cells, the " +
                                             (table.header.empty() ? "first row " : "header ") +
                                             std::to_string(width));
    }
    if (bad) throw ModelError(bad->loc, "'" + bad->text + "' is not a finite number");
    table.rowLoc.push_back(cells.front().loc);
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace pneumo::lang

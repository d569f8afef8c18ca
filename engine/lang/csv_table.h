// Numeric CSV tables (measured data, --guess trajectories, interpolation tables): one reader of
// comma-separated cells that knows where every cell is, so that each user's checks of meaning
// (time increasing, a column named time, ...) can point at file:line:col.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/lang/diagnostics.h"

namespace pneumo::lang {

// One cell: its text without surrounding blanks (and without quotes), and where it starts.
struct CsvCell {
  std::string text;
  SourceLoc loc;
};

// The cells of 1-based line `line` of file, split at commas. A cell that starts with a double
// quote runs to the closing quote and may hold commas ("" inside it is one quote). A UTF-8 byte
// order mark at the start of the file and a CR before the newline are not part of any cell.
std::vector<CsvCell> csvCells(const SourceFile& file, std::uint32_t line);

// The number a whole cell spells, if it is a finite number (blanks around it allowed).
bool parseFiniteNumber(std::string_view text, double& value);

// Whether the first line that is not blank or a comment names the columns.
enum class CsvHeader {
  Required,     // always: the first line is the header
  IfNotNumeric  // when it is not a row of numbers
};

// A header of names (empty when there is none) and rows of finite numbers, all of one width.
struct CsvTable {
  std::vector<CsvCell> header;
  std::vector<std::vector<double>> rows;
  // Where each row starts (its first cell).
  std::vector<SourceLoc> rowLoc;
};

// What a reader expects of a table's layout beyond its header.
struct CsvLayout {
  CsvHeader header = CsvHeader::Required;
  // The first row of numbers starts with a label cell (a 2-D grid's corner, left of the column
  // breakpoints and above the row breakpoints): any text, read as 0.
  bool cornerLabel = false;
  // Rows may differ in width (a 1-D table whose users check the columns they read); otherwise
  // every row is as wide as the header (or the first row, without a header).
  bool raggedRows = false;
};

// Reads file as a numeric table. Blank lines and lines whose first non-blank is '#' are skipped;
// a file without rows gives an empty table (the user says what it needs). Throws ModelError at
// the cell for a cell that is not a finite number, and at the row for a row whose width differs
// from the header's (or from the first row's, without a header) unless layout.raggedRows.
CsvTable readCsvTable(const SourceFile& file, const CsvLayout& layout);
inline CsvTable readCsvTable(const SourceFile& file, CsvHeader header) {
  return readCsvTable(file, CsvLayout{header});
}

}  // namespace pneumo::lang

// The numeric CSV reader: cells with their locations, headers, and the errors at file:line:col.
#include <gtest/gtest.h>

#include "engine/lang/csv_table.h"

namespace pneumo::lang {
namespace {

std::string errorOf(const std::string& text, CsvHeader header = CsvHeader::Required) {
  SourceFile file("t.csv", text);
  try {
    readCsvTable(file, header);
  } catch (const ModelError& e) {
    return e.loc().str() + ": " + e.message();
  }
  return "no error";
}

TEST(CsvTable, HeaderRowsAndLocations) {
  SourceFile file("t.csv", "# comment\ntime, x ,\"y, quoted\"\n\n0,1.5,-2\n  1 ,2e3,3\n");
  CsvTable t = readCsvTable(file, CsvHeader::Required);
  ASSERT_EQ(t.header.size(), 3u);
  EXPECT_EQ(t.header[1].text, "x");
  EXPECT_EQ(t.header[1].loc.col, 7u);
  EXPECT_EQ(t.header[2].text, "y, quoted");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], (std::vector<double>{0.0, 1.5, -2.0}));
  EXPECT_EQ(t.rows[1], (std::vector<double>{1.0, 2000.0, 3.0}));
  EXPECT_EQ(t.rowLoc[1].str(), "t.csv:5:3");
}

TEST(CsvTable, BadCellIsReportedAtItsColumn) {
  EXPECT_EQ(errorOf("t,x\n0,1\n1, abc\n"), "t.csv:3:4: 'abc' is not a finite number");
  EXPECT_EQ(errorOf("t,x\n0,inf\n"), "t.csv:2:3: 'inf' is not a finite number");
  EXPECT_EQ(errorOf("t,x\n0,1.5e\n"), "t.csv:2:3: '1.5e' is not a finite number");
  EXPECT_EQ(errorOf("t,x\n0,\n"), "t.csv:2:3: '' is not a finite number");
}

TEST(CsvTable, RaggedRowNamesBothWidths) {
  EXPECT_EQ(errorOf("t,x,y\n0,1,2\n1,2\n"), "t.csv:3:1: this row has 2 cells, the header 3");
  EXPECT_EQ(errorOf("0,1\n1,2,3\n", CsvHeader::IfNotNumeric),
            "t.csv:2:1: this row has 3 cells, the first row 2");
}

TEST(CsvTable, EmptyFileGivesAnEmptyTable) {
  SourceFile empty("t.csv", "");
  CsvTable t = readCsvTable(empty, CsvHeader::Required);
  EXPECT_TRUE(t.header.empty());
  EXPECT_TRUE(t.rows.empty());
  SourceFile comments("t.csv", "# only\n\n   \n");
  EXPECT_TRUE(readCsvTable(comments, CsvHeader::IfNotNumeric).rows.empty());
}

TEST(CsvTable, ByteOrderMarkAndCrlfAreNotPartOfCells) {
  SourceFile file("t.csv", "\xEF\xBB\xBFtime,x\r\n0,1\r\n1,2\r\n");
  CsvTable t = readCsvTable(file, CsvHeader::Required);
  ASSERT_EQ(t.header.size(), 2u);
  EXPECT_EQ(t.header[0].text, "time");
  EXPECT_EQ(t.header[1].text, "x");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1], (std::vector<double>{1.0, 2.0}));
}

TEST(CsvTable, OptionalHeaderOnlyWhenTheFirstLineIsNotNumbers) {
  SourceFile numbers("t.csv", "0,1\n1,2\n");
  CsvTable t = readCsvTable(numbers, CsvHeader::IfNotNumeric);
  EXPECT_TRUE(t.header.empty());
  EXPECT_EQ(t.rows.size(), 2u);
  SourceFile named("t.csv", "u,y\n0,1\n");
  t = readCsvTable(named, CsvHeader::IfNotNumeric);
  EXPECT_EQ(t.header.size(), 2u);
  EXPECT_EQ(t.rows.size(), 1u);
}

TEST(CsvTable, GridCornerLabelIsReadAsZero) {
  SourceFile grid("t.csv", "x\\y,0,1\n0,1,2\n1,3,4\n");
  CsvTable t = readCsvTable(grid, {.header = CsvHeader::IfNotNumeric, .cornerLabel = true});
  EXPECT_TRUE(t.header.empty());
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0], (std::vector<double>{0.0, 0.0, 1.0}));
  EXPECT_EQ(t.rows[2], (std::vector<double>{1.0, 3.0, 4.0}));
  // Only the first row has a label; a grid row is as wide as the breakpoint row.
  SourceFile labelled("t.csv", "x\\y,0,1\nz,1,2\n");
  try {
    readCsvTable(labelled, {.header = CsvHeader::IfNotNumeric, .cornerLabel = true});
    FAIL() << "a label outside the corner was read";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.loc().str() + ": " + e.message(), "t.csv:2:1: 'z' is not a finite number");
  }
  SourceFile short_("t.csv", "c,0,1\n0,1\n");
  try {
    readCsvTable(short_, {.header = CsvHeader::IfNotNumeric, .cornerLabel = true});
    FAIL() << "a short grid row was read";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.loc().str() + ": " + e.message(),
              "t.csv:2:1: this row has 2 cells, the first row 3");
  }
}

TEST(CsvTable, RaggedRowsWhenTheLayoutAllowsThem) {
  SourceFile file("t.csv", "t,y\n0,1,7\n1,2\n");
  CsvTable t = readCsvTable(file, {.header = CsvHeader::IfNotNumeric, .raggedRows = true});
  EXPECT_EQ(t.header.size(), 2u);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], (std::vector<double>{0.0, 1.0, 7.0}));
  EXPECT_EQ(t.rows[1], (std::vector<double>{1.0, 2.0}));
  // A bad cell is still an error.
  SourceFile bad("t.csv", "0,1\n1,x,2\n");
  EXPECT_THROW(readCsvTable(bad, {.header = CsvHeader::IfNotNumeric, .raggedRows = true}),
               ModelError);
}

}  // namespace
}  // namespace pneumo::lang

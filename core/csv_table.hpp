// A CSV file read back by column name (what eval's samples.csv holds):
// RFC 4180 quoting, one header row.
#pragma once

#include <string>
#include <vector>

namespace meshlm {

class CsvTable {
 public:
  // Throws naming the file when it cannot be read, or naming the line where
  // a row has more or fewer fields than the header.
  static CsvTable from_file(const std::string& path);
  static CsvTable from_text(const std::string& text, const std::string& source);

  std::size_t rows() const { return rows_.size(); }
  bool has_column(const std::string& name) const;
  // Field `name` of row `row` ("" where empty); throws naming the column and
  // the file when there is no such column.
  const std::string& at(std::size_t row, const std::string& name) const;
  // The same as a number: NaN where empty or not a number.
  double number(std::size_t row, const std::string& name) const;

 private:
  std::size_t column(const std::string& name) const;
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace meshlm

#include "core/csv_table.hpp"

#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace meshlm {

namespace {

// Splits `text` into records of fields; a quoted field may hold commas,
// doubled quotes and line breaks.
std::vector<std::vector<std::string>> parse(const std::string& text, const std::string& source) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, any = false;
  long line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    any = true;
    if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
    } else if (c == '\n') {
      record.push_back(std::move(field));
      field.clear();
      records.push_back(std::move(record));
      record.clear();
      any = false;
      ++line;
    } else if (c != '\r') {
      field += c;
    }
  }
  MESHLM_CHECK(!quoted, source << ":" << line << ": a quoted field is not closed");
  if (any) {
    record.push_back(std::move(field));
    records.push_back(std::move(record));
  }
  return records;
}

}  // namespace

CsvTable CsvTable::from_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  MESHLM_CHECK(in.good(), path << ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return from_text(text.str(), path);
}

CsvTable CsvTable::from_text(const std::string& text, const std::string& source) {
  CsvTable t;
  t.source_ = source;
  auto records = parse(text, source);
  MESHLM_CHECK(!records.empty(), source << ": no header row");
  t.header_ = std::move(records.front());
  for (std::size_t r = 1; r < records.size(); ++r) {
    MESHLM_CHECK(records[r].size() == t.header_.size(), source << ": record " << r + 1 << " has " << records[r].size()
                                                               << " fields, the header " << t.header_.size());
    t.rows_.push_back(std::move(records[r]));
  }
  return t;
}

bool CsvTable::has_column(const std::string& name) const {
  for (const auto& h : header_)
    if (h == name) return true;
  return false;
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  MESHLM_FAIL(source_ << ": no column '" << name << "'");
  return header_.size();  // not reached
}

const std::string& CsvTable::at(std::size_t row, const std::string& name) const {
  MESHLM_CHECK(row < rows_.size(), source_ << ": row " << row << " of " << rows_.size());
  return rows_[row][column(name)];
}

double CsvTable::number(std::size_t row, const std::string& name) const {
  const std::string& s = at(row, name);
  if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() ? v : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace meshlm

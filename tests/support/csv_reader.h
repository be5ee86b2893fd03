// A strict RFC 4180 CSV reader for the tests (batch summaries): records separated by CRLF,
// fields by commas, a field quoted with '"' when it holds a comma, a quote or a line end,
// a quote inside a quoted field doubled. Anything else (a bare LF, a quote inside an
// unquoted field, text after a closing quote, a missing final CRLF) throws
// std::runtime_error, so a test that reads a document with it checks its syntax too.
#ifndef PKBARRIER_TESTS_SUPPORT_CSV_READER_H_
#define PKBARRIER_TESTS_SUPPORT_CSV_READER_H_

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace pkbarrier::testing {

inline std::vector<std::vector<std::string>> ReadCsv(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  std::size_t i = 0;
  const std::size_t n = text.size();
  if (n == 0) return records;
  while (true) {
    if (i < n && text[i] == '"') {  // a quoted field
      ++i;
      while (true) {
        if (i >= n) throw std::runtime_error("csv: unterminated quoted field");
        if (text[i] == '"') {
          if (i + 1 < n && text[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += text[i++];
      }
    } else {
      while (i < n && text[i] != ',' && text[i] != '\r' && text[i] != '\n') {
        if (text[i] == '"') throw std::runtime_error("csv: a quote inside an unquoted field");
        field += text[i++];
      }
    }
    record.push_back(field);
    field.clear();
    if (i < n && text[i] == ',') {
      ++i;
      continue;
    }
    if (i + 1 < n && text[i] == '\r' && text[i + 1] == '\n') {
      records.push_back(record);
      record.clear();
      i += 2;
      if (i == n) return records;
      continue;
    }
    throw std::runtime_error("csv: expected a comma or CRLF at byte " + std::to_string(i));
  }
}

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_CSV_READER_H_

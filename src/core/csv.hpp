// Owns: the one CSV writer of every table silodem writes (discharge.csv, snapshot.csv, tables/*.csv): a
// header row, then rows of numbers at a stated number of significant digits, non-finite values as "nan".
#pragma once
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <string_view>

namespace dem {

constexpr int kTableDigits = 9;  // significant digits of the analysis tables (tables/*.csv)

class CsvWriter {
 public:
  // `digits` significant digits (printf %.*g: integers below 10^digits print exactly).
  CsvWriter(std::initializer_list<std::string_view> columns, int digits) : digits_(digits) {
    bool first = true;
    for (auto c : columns) {
      if (!first) text_ += ',';
      text_ += c;
      first = false;
    }
    text_ += '\n';
  }
  void row(std::initializer_list<double> values) {
    bool first = true;
    for (const double v : values) {
      if (!first) text_ += ',';
      append(v);
      first = false;
    }
    text_ += '\n';
  }
  const std::string& str() const { return text_; }

 private:
  void append(double v) {
    if (!std::isfinite(v)) {
      text_ += "nan";
      return;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits_, v);
    text_ += buf;
  }
  int digits_;
  std::string text_;
};

}  // namespace dem

// Owns: a strict little reader of the .vtp files silodem writes (raw appended data, header_type UInt64) for
// the tests: every DataArray's type, components, offset and bytes, checked for a gapless block. Not here: VTK.
#pragma once
#include <cstdint>
#include <cstring>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem::test {

struct VtpArray {
  std::string type;  // "Float64", "Int32", ...
  int components = 1;
  uint64_t offset = 0;  // into the appended block (after the '_')
  std::string bytes;    // the values, without the UInt64 byte count
};

struct VtpFile {
  std::string header;                      // the XML before the appended block
  std::map<std::string, VtpArray> arrays;  // by Name; the unnamed Points array as "Points"
  // The integer attribute `name` of the <Piece> element.
  int64_t piece(const std::string& name) const {
    std::smatch m;
    if (!std::regex_search(header, m, std::regex("<Piece [^>]*" + name + "=\"([0-9]+)\"")))
      throw std::runtime_error("no Piece attribute " + name);
    return std::stoll(m[1]);
  }
  template <class T>
  std::vector<T> values(const std::string& name, const std::string& type) const {
    const VtpArray& a = arrays.at(name);
    if (a.type != type) throw std::runtime_error(name + " is " + a.type + ", not " + type);
    if (a.bytes.size() % sizeof(T) != 0) throw std::runtime_error(name + ": byte count not a multiple");
    std::vector<T> out(a.bytes.size() / sizeof(T));
    std::memcpy(out.data(), a.bytes.data(), a.bytes.size());
    return out;
  }
};

// Parses `text`; throws std::runtime_error when the layout is not the one documented in src/run/vtp.hpp:
// arrays stored back to back in the order of their elements, the block closed right after the last one.
inline VtpFile parse_vtp(const std::string& text) {
  const std::string open = "<AppendedData encoding=\"raw\">\n_";
  const std::string close = "\n  </AppendedData>\n</VTKFile>\n";
  const auto at = text.find(open);
  if (at == std::string::npos) throw std::runtime_error("no raw AppendedData");
  if (text.size() < at + open.size() + close.size() || text.compare(text.size() - close.size(), close.size(), close))
    throw std::runtime_error("the file does not end with the appended block's closing tags");
  VtpFile f;
  f.header = text.substr(0, at);
  if (f.header.find("header_type=\"UInt64\"") == std::string::npos ||
      f.header.find("byte_order=\"LittleEndian\"") == std::string::npos)
    throw std::runtime_error("not UInt64 headers, little-endian");
  const std::string block = text.substr(at + open.size(), text.size() - close.size() - at - open.size());
  const std::regex element("<DataArray ([^>]*)/>");
  uint64_t next = 0;
  for (auto it = std::sregex_iterator(f.header.begin(), f.header.end(), element); it != std::sregex_iterator(); ++it) {
    const std::string attrs = (*it)[1];
    auto attr = [&attrs](const std::string& key) {
      std::smatch m;
      return std::regex_search(attrs, m, std::regex("\\b" + key + "=\"([^\"]*)\"")) ? m[1].str() : std::string();
    };
    if (attr("format") != "appended") throw std::runtime_error("an array not in the appended block: " + attrs);
    VtpArray a;
    a.type = attr("type");
    a.components = std::stoi(attr("NumberOfComponents"));
    a.offset = std::stoull(attr("offset"));
    if (a.offset != next) throw std::runtime_error("offset " + attr("offset") + " != " + std::to_string(next));
    uint64_t bytes = 0;
    if (block.size() < a.offset + sizeof bytes) throw std::runtime_error("block too short for a byte count");
    std::memcpy(&bytes, block.data() + a.offset, sizeof bytes);
    if (block.size() - a.offset - sizeof bytes < bytes) throw std::runtime_error("block too short for the data");
    a.bytes = block.substr(a.offset + sizeof bytes, bytes);
    next = a.offset + sizeof bytes + bytes;
    const std::string name = attr("Name").empty() ? "Points" : attr("Name");
    if (!f.arrays.emplace(name, a).second) throw std::runtime_error("two arrays named " + name);
  }
  if (next != block.size()) throw std::runtime_error("bytes after the last array");
  return f;
}

}  // namespace dem::test

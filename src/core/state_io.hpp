// Owns: StateWriter and StateReader, the one byte format of saved state (little-endian; each value its bytes,
// texts and arrays length-prefixed), its bounds-checked reading, and the walk convention. Not here: what any
// piece saves (each piece's walk), the checkpoint file around it (run/checkpoint.cpp).
#pragma once
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/errors.hpp"

namespace dem {

static_assert(std::endian::native == std::endian::little, "saved state is little-endian");

// The walk convention. Every piece of state that outlives a session has one member
//   template <class V> void walk(V& v);
// that names its fields in file order, each by one call on v. V is StateWriter (saves: the walk only reads the
// piece) or StateReader (loads: every read is bounds-checked and a failure names the field), so one function
// both saves and loads and a field cannot be saved and forgotten on load. Checks that need more than the bytes
// (a count that must match the config, a grid that must fit) go inside `if constexpr (V::kLoading)` and refuse
// with v.fail(reason). The calls, each (name, field[, ...]):
//   value  a trivially copyable value, its bytes     flag    one byte, 0 or 1
//   text   u64 length + bytes                        choice  an enum stored as its value, at most `last`
//   array  u8 element size, u64 length, elements     span    n elements whose count came earlier
//   list   u64 count, then each(entry) per entry     piece   a nested piece's walk
// A piece behind a virtual interface (RunObserver) walks in two overrides, save_state(StateWriter&) const and
// load_state(StateReader&), each one line calling the same walk.
class StateWriter {
 public:
  static constexpr bool kLoading = false;
  template <class T>
  void value(const char*, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void flag(const char* name, const bool& b) { value<uint8_t>(name, b ? 1 : 0); }
  void text(const char* name, const std::string& s) {
    value<uint64_t>(name, s.size());
    out_.append(s);
  }
  template <class E>
  void choice(const char* name, const E& e, E /*last*/) {
    value(name, e);
  }
  template <class T, class A>
  void array(const char* name, const std::vector<T, A>& a) {
    value<uint8_t>(name, sizeof(T));
    value<uint64_t>(name, a.size());
    span(name, a.data(), a.size());
  }
  template <class T>
  void span(const char*, const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (n) out_.append(reinterpret_cast<const char*>(data), n * sizeof(T));
  }
  template <class E, class Each>
  void list(const char* name, const std::vector<E>& entries, std::size_t /*min_bytes*/, Each each) {
    value<uint64_t>(name, entries.size());
    for (const E& e : entries) each(const_cast<E&>(e));  // each only reads here (the walk is shared)
  }
  template <class P>
  void piece(const char*, const P& p) {
    const_cast<P&>(p).walk(*this);  // a writer's walk only reads the piece
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Reads fields in the walk's order. Every refusal is a CheckpointError "<source>: <context>: <reason>".
class StateReader {
 public:
  static constexpr bool kLoading = true;
  // `source` names the file, `context` the part of it ("corrupt checkpoint", "... analysis observer state").
  StateReader(std::string_view bytes, std::string source, std::string context)
      : b_(bytes), source_(std::move(source)), context_(std::move(context)) {}
  [[noreturn]] void fail(const std::string& reason) const {
    throw CheckpointError(source_ + ": " + context_ + ": " + reason);
  }
  template <class T>
  void value(const char* name, T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (remaining() < sizeof v) fail(std::string("ends inside ") + name);
    std::memcpy(&v, b_.data() + pos_, sizeof v);
    pos_ += sizeof v;
  }
  void flag(const char* name, bool& b) {
    uint8_t raw = 0;
    value(name, raw);
    if (raw > 1) fail(std::string(name) + " is " + std::to_string(raw) + ", neither 0 nor 1");
    b = raw != 0;
  }
  void text(const char* name, std::string& s) {
    uint64_t n = 0;
    value(name, n);
    if (n > remaining()) fail(std::string(name) + " length exceeds the file");
    s.assign(b_.substr(pos_, n));
    pos_ += n;
  }
  template <class E>
  void choice(const char* name, E& e, E last) {
    std::underlying_type_t<E> raw{};
    value(name, raw);
    if (static_cast<uint64_t>(raw) > static_cast<uint64_t>(last))  // a negative raw wraps above last
      fail("unknown " + std::string(name) + " " + std::to_string(raw));
    e = static_cast<E>(raw);
  }
  template <class T, class A>
  void array(const char* name, std::vector<T, A>& a) {
    uint8_t elem = 0;
    value(name, elem);
    if (elem != sizeof(T))
      fail(std::string(name) + " has " + std::to_string(elem) + "-byte elements, expected " +
           std::to_string(sizeof(T)) + " (another silodem version?)");
    uint64_t n = 0;
    value(name, n);
    need(name, n, sizeof(T));
    a.resize(n);
    span(name, a.data(), n);
  }
  template <class T>
  void span(const char* name, T* data, std::size_t n) {
    need(name, n, sizeof(T));
    if (n) std::memcpy(data, b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  template <class E, class Each>
  void list(const char* name, std::vector<E>& entries, std::size_t min_bytes, Each each) {
    uint64_t n = 0;
    value((std::string(name) + " count").c_str(), n);
    need(name, n, min_bytes);
    entries.resize(n);
    for (E& e : entries) each(e);
  }
  template <class P>
  void piece(const char*, P& p) {
    p.walk(*this);
  }
  // Refuses `count` entries of `bytes_each` when the rest of the file cannot hold them: call it before
  // allocating for a count read from the file.
  void need(const char* name, uint64_t count, std::size_t bytes_each) const {
    if (bytes_each && count > remaining() / bytes_each) fail(std::string(name) + " count exceeds the file");
  }
  std::size_t remaining() const { return b_.size() - pos_; }
  // Refuses bytes left after the walk.
  void expect_end() const {
    if (pos_ != b_.size()) fail("unread bytes after the last field");
  }

 private:
  std::string_view b_;
  std::size_t pos_ = 0;
  std::string source_, context_;
};

// A piece's bytes by its walk, and the piece back from them (CheckpointError "<source>: <context>: ...").
template <class P>
std::string state_bytes(const P& p) {
  StateWriter w;
  w.piece("", p);
  return std::move(w.bytes());
}
template <class P>
void load_state_bytes(P& p, std::string_view bytes, const std::string& source, const std::string& context) {
  StateReader r(bytes, source, context);
  r.piece("", p);
  r.expect_end();
}

}  // namespace dem

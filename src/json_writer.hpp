#pragma once
// JSON written as it goes, for the results that `batch` prints by the
// thousand: nlohmann::json's layout (dump(indent): one line without spaces,
// or its pretty form) without building a document first. Numbers are the
// shortest text that reads back as the same double (std::to_chars), with
// ".0" on integral values as nlohmann prints them. Keys come out in the
// order they are written.
#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace grasplmi::detail {

class JsonWriter {
 public:
  /// `indent < 0`: one line, no spaces; else nlohmann's pretty layout.
  explicit JsonWriter(int indent) : indent_(indent) { out_.reserve(2048); }

  void begin_object() { open('{'); }
  void end_object() { close('}'); }
  void begin_array() { open('['); }
  void end_array() { close(']'); }
  void key(std::string_view name) {
    start_item();
    quoted(name);
    out_ += indent_ >= 0 ? ": " : ":";
    after_key_ = true;
  }

  /// A number as the results print it: null where not finite, no -0.
  void number(double v) {
    if (!std::isfinite(v)) return null();
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, v == 0.0 ? 0.0 : v).ptr;
    const std::string_view t(text, static_cast<size_t>(end - text));
    scalar(t);
    if (t.find_first_of(".e") == std::string_view::npos) out_ += ".0";
  }
  void integer(long long v) {
    char text[24];
    scalar(std::string_view(text, static_cast<size_t>(std::to_chars(text, text + sizeof text, v).ptr - text)));
  }
  void boolean(bool v) { scalar(v ? "true" : "false"); }
  void string(std::string_view v) {
    start_item();
    quoted(v);
  }
  void null() { scalar("null"); }

  template <typename Vector>
  void numbers(const Vector& v) {
    begin_array();
    for (Eigen::Index i = 0; i < v.size(); ++i) number(v[i]);
    end_array();
  }

  const std::string& text() const { return out_; }

 private:
  struct Open {
    bool empty = true;
  };

  // Before a key, or a value that no key precedes: the separator and,
  // pretty, the new line at the container's depth.
  void start_item() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (open_.empty()) return;
    if (!open_.back().empty) out_ += ',';
    open_.back().empty = false;
    new_line(open_.size());
  }
  // A string in quotes: as it is where nothing in it needs escaping (the
  // format's own names), else as nlohmann escapes it.
  void quoted(std::string_view v) {
    bool plain = true;
    for (const char c : v) plain = plain && c != '"' && c != '\\' && static_cast<unsigned char>(c) >= 0x20;
    if (!plain) {
      out_ += nlohmann::json(v).dump();
      return;
    }
    out_ += '"';
    out_ += v;
    out_ += '"';
  }
  void scalar(std::string_view text) {
    start_item();
    out_ += text;
  }
  void open(char bracket) {
    start_item();
    out_ += bracket;
    open_.push_back({});
  }
  void close(char bracket) {
    const bool empty = open_.back().empty;
    open_.pop_back();
    if (!empty) new_line(open_.size());
    out_ += bracket;
  }
  void new_line(size_t depth) {
    if (indent_ < 0) return;
    out_ += '\n';
    out_.append(depth * static_cast<size_t>(indent_), ' ');
  }

  int indent_;
  bool after_key_ = false;
  std::vector<Open> open_;
  std::string out_;
};

}  // namespace grasplmi::detail

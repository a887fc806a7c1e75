#pragma once
// A parsed simdjson value behind the part of nlohmann::json's interface that
// the problem reader uses, so that one reader (src/problem_io.cpp) reads
// either. simdjson parses a problem several times faster than nlohmann;
// nlohmann stays the reference: where a document gives simdjson any
// trouble, or the reader an error or a warning, it is read again through
// nlohmann, so that messages (and their order) are nlohmann's.
#include <simdjson.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace grasplmi::detail {

class SimdjsonValue {
 public:
  using element_type = simdjson::dom::element_type;

  /// A null value: what the reader passes for a field that is absent.
  SimdjsonValue() = default;
  explicit SimdjsonValue(simdjson::dom::element e) : e_(e), present_(true) {}

  bool is_null() const { return !present_ || type() == element_type::NULL_VALUE; }
  bool is_boolean() const { return present_ && type() == element_type::BOOL; }
  bool is_number() const { return is_number_integer() || (present_ && type() == element_type::DOUBLE); }
  bool is_number_integer() const {
    return present_ && (type() == element_type::INT64 || type() == element_type::UINT64);
  }
  bool is_string() const { return present_ && type() == element_type::STRING; }
  bool is_array() const { return present_ && type() == element_type::ARRAY; }
  bool is_object() const { return present_ && type() == element_type::OBJECT; }

  /// As nlohmann counts: entries of an array or object, 0 for null, else 1.
  size_t size() const {
    if (is_array()) return counted(e_.get_array().value_unsafe());
    if (is_object()) return counted(e_.get_object().value_unsafe());
    return is_null() ? 0 : 1;
  }
  bool empty() const { return size() == 0; }

  bool contains(std::string_view key) const { return !(*this)[key].absent(); }
  /// The member `key` where there is one (the last of that name).
  std::optional<SimdjsonValue> find(std::string_view key) const {
    SimdjsonValue v = (*this)[key];
    if (v.absent()) return std::nullopt;
    return v;
  }
  /// The member `key`, the last of that name as nlohmann keeps it (null
  /// where there is none).
  SimdjsonValue operator[](std::string_view key) const {
    SimdjsonValue found;
    if (!is_object()) return found;
    const simdjson::dom::object object = e_.get_object().value_unsafe();
    for (const auto field : object)
      if (field.key == key) found = SimdjsonValue(field.value);
    return found;
  }

  template <typename T>
  T get() const {
    if constexpr (std::is_same_v<T, double>) {
      return e_.get_double().value_unsafe();
    } else if constexpr (std::is_same_v<T, bool>) {
      return e_.get_bool().value_unsafe();
    } else if constexpr (std::is_same_v<T, long long>) {
      return static_cast<long long>(type() == element_type::UINT64 ? static_cast<long long>(e_.get_uint64().value_unsafe())
                                                                   : e_.get_int64().value_unsafe());
    } else {
      static_assert(std::is_same_v<T, std::string>);
      return std::string(e_.get_string().value_unsafe());
    }
  }
  /// (Only in error messages, which come from the nlohmann reading.)
  std::string dump() const { return "a value"; }

  /// An array's entries in order (none for anything else).
  class ArrayIterator {
   public:
    ArrayIterator() = default;  // (the empty range's)
    explicit ArrayIterator(simdjson::dom::array::iterator it) : it_(it), in_array_(true) {}
    SimdjsonValue operator*() const { return SimdjsonValue(*it_); }
    ArrayIterator& operator++() {
      ++it_;
      return *this;
    }
    bool operator!=(const ArrayIterator& o) const { return in_array_ && it_ != o.it_; }

   private:
    simdjson::dom::array::iterator it_;
    bool in_array_ = false;
  };
  ArrayIterator begin() const { return is_array() ? ArrayIterator(e_.get_array().value_unsafe().begin()) : ArrayIterator(); }
  ArrayIterator end() const { return is_array() ? ArrayIterator(e_.get_array().value_unsafe().end()) : ArrayIterator(); }

  /// An object's members in document order, as nlohmann's items() gives
  /// them (key(), value()).
  struct Member {
    simdjson::dom::key_value_pair field;
    std::string_view key() const { return field.key; }
    SimdjsonValue value() const { return SimdjsonValue(field.value); }
  };
  class MemberIterator {
   public:
    explicit MemberIterator(simdjson::dom::object::iterator it) : it_(it) {}
    Member operator*() const { return Member{*it_}; }
    MemberIterator& operator++() {
      ++it_;
      return *this;
    }
    bool operator!=(const MemberIterator& o) const { return it_ != o.it_; }

   private:
    simdjson::dom::object::iterator it_;
  };
  struct Members {
    simdjson::dom::object object;
    MemberIterator begin() const { return MemberIterator(object.begin()); }
    MemberIterator end() const { return MemberIterator(object.end()); }
  };
  /// (an object's; the reader asks for no other's)
  Members items() const { return Members{e_.get_object().value_unsafe()}; }

 private:
  element_type type() const { return e_.type(); }
  // simdjson's size() stops at 0xFFFFFF (the tape keeps 24 bits of it):
  // there, the entries are counted.
  template <typename Container>
  static size_t counted(const Container& c) {
    const size_t n = c.size();
    if (n < 0xFFFFFF) return n;
    size_t entries = 0;
    for (auto it = c.begin(); it != c.end(); ++it) ++entries;
    return entries;
  }
  bool absent() const { return !present_; }

  simdjson::dom::element e_;
  bool present_ = false;
};

}  // namespace grasplmi::detail

#pragma once
// Appends the fields of a text row (a CSV line) to a string without a format string or a
// call per character: decisions.csv has a row per frame, and formatting it with fmt cost
// more than the switch model itself (issue 26's profile). The row is built on the stack and
// appended in one piece when the TextRow ends (or when it outgrows its room), so do not
// use the string otherwise while a TextRow on it is alive.
#include <charconv>
#include <concepts>
#include <cstring>
#include <string>
#include <string_view>

namespace edgep4 {

class TextRow {
 public:
  explicit TextRow(std::string& out) : out_(out) {}
  ~TextRow() { spill(); }
  TextRow(const TextRow&) = delete;
  TextRow& operator=(const TextRow&) = delete;

  TextRow& operator<<(std::string_view text) {
    if (text.size() > room()) {
      spill();
      if (text.size() > sizeof row_) {
        out_.append(text);
        return *this;
      }
    }
    std::memcpy(row_ + used_, text.data(), text.size());
    used_ += text.size();
    return *this;
  }
  TextRow& operator<<(char c) {
    if (room() == 0) spill();
    row_[used_++] = c;
    return *this;
  }
  template <std::integral T>
    requires(!std::same_as<T, char> && !std::same_as<T, bool>)
  TextRow& operator<<(T value) {
    if (room() < kWidestNumber) spill();
    used_ = static_cast<std::size_t>(std::to_chars(row_ + used_, row_ + sizeof row_, value).ptr - row_);
    return *this;
  }

 private:
  static constexpr std::size_t kWidestNumber = 24;  // -9223372036854775808 and more
  std::size_t room() const { return sizeof row_ - used_; }
  void spill() {
    out_.append(row_, used_);
    used_ = 0;
  }

  std::string& out_;
  char row_[256];
  std::size_t used_ = 0;
};

}  // namespace edgep4

#pragma once
// The message of a setting out of its range, shared by every IsValid(why)
// and every parser: "<field>: expected <expected>, got <value>".

#include <string>
#include <string_view>

namespace sera::models {

/// "<field>: expected <expected>, got <value>" (value as an ostream prints it).
std::string FieldGot(std::string_view field, std::string_view expected, double value);

/// The IsValid(std::string* why) idiom: stores `text` in *why (when given) and returns false.
inline bool FailWith(std::string* why, std::string text) {
  if (why) *why = std::move(text);
  return false;
}
/// FailWith(why, FieldGot(field, expected, value)).
inline bool FailWith(std::string* why, std::string_view field, std::string_view expected, double value) {
  return FailWith(why, FieldGot(field, expected, value));
}

}  // namespace sera::models

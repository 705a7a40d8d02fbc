#include "sera/models/field_error.h"

#include <sstream>

namespace sera::models {

std::string FieldGot(std::string_view field, std::string_view expected, double value) {
  std::ostringstream s;
  s << field << ": expected " << expected << ", got " << value;
  return s.str();
}

}  // namespace sera::models

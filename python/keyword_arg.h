#pragma once
// A keyword argument that names itself when its value has the wrong type.
// pybind11 alone answers sera.tune(population="ten") with "incompatible
// function arguments" and the whole signature; declared as
// Keyword<std::optional<int>, "population">, the same call raises
//   TypeError: population: expected Optional[int], got str ('ten')
//
//   m.def("tune", [](Keyword<std::optional<int>, "population"> population) {
//     return Tune(population.value); }, py::arg("population") = py::none());

#include <algorithm>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>

#include <pybind11/pybind11.h>

namespace sera::python {

/// The name of a keyword as a template argument ("population").
template <std::size_t N>
struct KeywordName {
  constexpr KeywordName(const char (&name)[N]) { std::copy_n(name, N, text); }
  char text[N];
};

/// A value of type T (what pybind11 would convert the argument to) that
/// carries its keyword's name in its type.
template <class T, KeywordName Name>
struct Keyword {
  T value{};
  operator const T&() const { return value; }
};

/// The integer type of T or of std::optional<T> (void for other types),
/// whose range a refused Python int is told.
template <class T>
struct IntegerOf {
  using type = std::conditional_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, T, void>;
};
template <class T>
struct IntegerOf<std::optional<T>> : IntegerOf<T> {};

/// What a Keyword<T> expected, for its TypeError.
template <class T>
std::string Expected(pybind11::handle source, const char* type_name) {
  using Integer = typename IntegerOf<T>::type;
  if constexpr (!std::is_void_v<Integer>) {
    if (PyLong_Check(source.ptr()) && !PyBool_Check(source.ptr()))
      return "an integer in [" + std::to_string(std::numeric_limits<Integer>::min()) + ", " +
             std::to_string(std::numeric_limits<Integer>::max()) + "]";
  }
  return type_name;
}

/// Copies an optional keyword's value into its setting when it was given.
template <class T>
void SetIf(const std::optional<T>& value, T& field) {
  if (value) field = *value;
}

}  // namespace sera::python

namespace pybind11::detail {

template <class T, sera::python::KeywordName Name>
struct type_caster<sera::python::Keyword<T, Name>> {
  using Argument = sera::python::Keyword<T, Name>;
  PYBIND11_TYPE_CASTER(Argument, make_caster<T>::name);

  bool load(handle source, bool convert) {
    make_caster<T> inner;
    if (!inner.load(source, convert)) {
      std::string shown = pybind11::repr(source).cast<std::string>();
      if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
      throw type_error(std::string(Name.text) + ": expected " +
                       sera::python::Expected<T>(source, make_caster<T>::name.text) + ", got " +
                       pybind11::str(pybind11::type::handle_of(source).attr("__name__")).cast<std::string>() + " (" +
                       shown + ")");
    }
    value.value = cast_op<T&&>(std::move(inner));
    return true;
  }

  static handle cast(const Argument& source, return_value_policy policy, handle parent) {
    return make_caster<T>::cast(source.value, policy, parent);
  }
};

}  // namespace pybind11::detail

// Template part of config_reader.hpp.
#pragma once

#include <string>
#include <type_traits>

#include "core/error.hpp"

namespace meshlm {

template <typename T>
T ConfigReader::get(const std::string& key, const T& fallback) {
  YAML::Node value = lookup(key);
  if (!value) return fallback;
  // `key:` with nothing after it (or the override `key=`) means "empty", not
  // the text "null" that yaml-cpp would read as a string.
  if constexpr (std::is_same<T, std::string>::value) {
    if (value.IsNull()) return std::string();
  }
  try {
    return value.as<T>();
  } catch (const YAML::Exception&) {
    MESHLM_FAIL(where(key) << ": expected " << (std::is_same<T, bool>::value       ? "true or false"
                                                 : std::is_integral<T>::value        ? "an integer"
                                                 : std::is_floating_point<T>::value ? "a number"
                                                 : std::is_same<T, std::string>::value ? "a string"
                                                                                       : "a list of the right length")
                           << ", got '" << YAML::Dump(value) << "'");
  }
}

template <typename T>
T ConfigReader::require(const std::string& key) {
  MESHLM_CHECK(has(key), where(key) << ": required key is missing");
  return get<T>(key, T{});
}

}  // namespace meshlm

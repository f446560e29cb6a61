#pragma once
/// Checks of numeric options that refuse what CLI11's own let through: its Range and PositiveNumber compare,
/// and every comparison with NaN is false, so "nan" passed them (and "inf" passed PositiveNumber). These
/// first require a finite number, then the bound. CLI11 applies an option's checks to values from config
/// files (TOML) too, so one check covers both.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

namespace daisy::runtime {

/// A check that `value` is a finite number for which `accept(number)` holds; `what` names the bound in
/// the error ("> 0") and in the help ("NUMBER > 0").
template <class Accept>
CLI::Validator finiteNumberCheck(Accept accept, const std::string& what) {
  return CLI::Validator(
      [accept, what](std::string& value) -> std::string {
        const char* begin = value.c_str();
        char* end = nullptr;
        const double number = std::strtod(begin, &end);
        const bool parsed = end != begin && *end == '\0';
        if (!parsed || !std::isfinite(number)) return "must be a finite number, not '" + value + "'";
        if (!accept(number)) return "must be " + what + ", not " + value;
        return {};
      },
      "NUMBER " + what);
}

/// A finite number > 0.
inline CLI::Validator finitePositive() {
  return finiteNumberCheck([](double v) { return v > 0; }, "> 0");
}

/// A finite number >= 0.
inline CLI::Validator finiteNonNegative() {
  return finiteNumberCheck([](double v) { return v >= 0; }, ">= 0");
}

/// A finite number in [low, high].
inline CLI::Validator finiteRange(double low, double high) {
  return finiteNumberCheck([low, high](double v) { return v >= low && v <= high; },
                           "in [" + CLI::detail::to_string(low) + ", " + CLI::detail::to_string(high) + "]");
}

}  // namespace daisy::runtime

#pragma once
// What every program that takes a scenario shares on its command line (CLI11): the version flag
// and the checks of the options that override scenario values. Header only: the programs link
// CLI11, bpe::scenario does not.

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

#include "bpe/scenario/version.hpp"

namespace bpe::cli {

/// A finite number > 0 ("--rate: must be a number > 0, got -5").
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double x = 0.0;
        if (!CLI::detail::lexical_cast(text, x)) return "must be a number, got " + text;
        if (!std::isfinite(x) || !(x > 0.0)) return "must be a number > 0, got " + text;
        return {};
      },
      "> 0");
}

/// `--version`: prints "NAME bpe VERSION" and exits 0.
inline void add_version(CLI::App& app, const std::string& name) {
  app.set_version_flag("--version", name + " (bpe " + std::string(kVersion) + ")");
}

}  // namespace bpe::cli

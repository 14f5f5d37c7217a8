// `ikeer version`: the program version and the versions of the libraries it was built with.
#include <ceres/version.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <iostream>

#include "tools/ikeer/command.h"

namespace {
ikeer::cli::Action Setup(CLI::App*) {
  return [] {
    std::cout << "ikeer " << IKEER_VERSION << "\n"
              << "  Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
              << EIGEN_MINOR_VERSION << "\n"
              << "  Ceres " << CERES_VERSION_STRING << "\n";
    return 0;
  };
}
}  // namespace

IKEER_COMMAND("version", "Print the program and library versions", Setup);

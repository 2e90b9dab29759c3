#pragma once
/// @file
/// The input files of a run, for the same-file refusal of its outputs
/// (cdi/common/atomic_file.h, RefuseSameFile): writing an output over one of
/// them would destroy it.
#include <string>
#include <vector>

#include "cdi/common/atomic_file.h"
#include "cdi/model/arm.h"

namespace cdi::apps {

/// The files an arm was read from: `path`, and its chain's source files
/// (cdi/model/serial_chain.h: the files it extends and a robot's URDF).
/// @param path the arm file given on the command line
/// @param arm the arm loaded from it
/// @returns `path` and every file the arm was read from
/// @throws nothing but std::bad_alloc
inline std::vector<std::string> ArmFiles(const std::string& path, const model::Arm& arm) {
  std::vector<std::string> files{path};
  files.insert(files.end(), arm.chain.source_files.begin(), arm.chain.source_files.end());
  return files;
}

/// RefuseSameFile(output, input) for every non-empty input.
/// @throws FileError naming the output and the input it is
inline void RefuseSameFiles(const std::string& output, const std::vector<std::string>& inputs) {
  for (const std::string& input : inputs) {
    if (!input.empty()) common::RefuseSameFile(output, input);
  }
}

}  // namespace cdi::apps

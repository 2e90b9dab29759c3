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

/// The files an arm was read from: `path`, and from its chain's `source`
/// (cdi/model/robot.h: "YAML (extends A, B), URDF U") the files it extends
/// and a robot's URDF.
inline std::vector<std::string> ArmFiles(const std::string& path, const model::Arm& arm) {
  std::vector<std::string> files{path};
  std::string source = arm.chain.source;
  const std::string urdf_tag = ", URDF ";
  const std::size_t urdf = source.rfind(urdf_tag);
  if (urdf != std::string::npos) {
    files.push_back(source.substr(urdf + urdf_tag.size()));
    source.resize(urdf);
  }
  const std::string extends_tag = " (extends ";
  const std::size_t extends = source.find(extends_tag);
  if (extends != std::string::npos && source.back() == ')') {
    std::string list = source.substr(extends + extends_tag.size());
    list.pop_back();
    for (std::size_t start = 0; start <= list.size();) {
      const std::size_t comma = list.find(", ", start);
      files.push_back(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 2;
    }
  }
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

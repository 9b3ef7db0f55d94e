// util/overwrite_guard.h — a command never overwrites what it reads: every output path is
// checked against the command's input files (the same file under another name, a hard
// link or a symbolic link, counts: std::filesystem::equivalent) before anything is written.
#pragma once

#include <string>
#include <vector>

namespace microsculpt {

/// Throws Error("<output>: the output is an input of this command (<input>); choose another
/// output path") when `output` exists and is the same file as one of `inputs` (empty paths
/// are ignored, and so is an empty `output`).
void refuse_overwriting_inputs(const std::string &output, const std::vector<std::string> &inputs);

}  // namespace microsculpt

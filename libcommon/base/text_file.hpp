// Small text outputs (summary.json) written like every output: to a
// temporary file that is renamed onto the target once complete.
#pragma once
#include <string>

namespace lsc {

// Writes `text` to <path>.tmp.<pid>, fsyncs and renames it onto `path`;
// throws lsc::Error naming the file, leaving `path` untouched, on failure.
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace lsc

#pragma once
// Writing a file so that a reader sees its old or its new contents, never a
// part: the text goes to FILE.tmp first, which is then renamed over FILE.

#include <filesystem>
#include <string>

namespace tvcbf::io {

/// Writes `text` to `file` through `file` + ".tmp" and a rename. Throws
/// std::runtime_error "cannot write FILE" (with the reason if the rename
/// failed).
void WriteFileAtomic(const std::filesystem::path& file, const std::string& text);

}  // namespace tvcbf::io

#include "tvcbf/io/atomic_file.h"

#include <fstream>
#include <stdexcept>
#include <system_error>

namespace tvcbf::io {

namespace fs = std::filesystem;

void WriteFileAtomic(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
}

}  // namespace tvcbf::io

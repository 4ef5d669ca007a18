#include "tvcbf/common/check.h"

namespace tvcbf {

std::string InputErrorMessage(std::string_view field, std::string_view what) {
  std::string msg;
  msg.reserve(field.size() + 1 + what.size());
  msg.append(field);
  if (!field.empty() && !what.empty()) msg.push_back(' ');
  msg.append(what);
  return msg;
}

}  // namespace tvcbf

#pragma once
// The one check of an input error shared by the module tests: f() throws
// std::invalid_argument (the base of the modules' input errors) whose message
// contains every fragment.

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace tvcbf::testing {

template <class F>
void ExpectInvalidArgument(F&& f, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one mentioning '" << fragments.front() << "'";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (const auto& fragment : fragments) EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

}  // namespace tvcbf::testing

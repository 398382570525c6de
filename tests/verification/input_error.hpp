#pragma once
// Expectation shared by the loader tests: f must throw InputError naming exactly `key`, with a
// one-line message whose reason contains `reason`.

#include <gtest/gtest.h>

#include <string>

#include "verification/run/errors.hpp"

namespace ibdem::test {

template <class F>
void expect_input_error(F&& f, const std::string& key, const std::string& reason) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(e.reason().find(reason), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message is not one line: " << e.what();
  }
}

}  // namespace ibdem::test

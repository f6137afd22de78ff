// Test support: the message of the DataError a call throws, to check what a user would read.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "motortune/error.hpp"

namespace motortune::testing {

/// The message of the DataError that `parse` throws; fails the test when it throws nothing.
template <typename F>
std::string data_error_message(F&& parse) {
  try {
    parse();
  } catch (const DataError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a DataError";
  return "";
}

}  // namespace motortune::testing

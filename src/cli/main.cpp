// motortune — command-line entry point: parses, dispatches, maps errors to exit codes (app.cpp).
#include <iostream>

#if defined(MOTORTUNE_HAVE_GLOG)
#include <glog/logging.h>
#endif

#include "app.hpp"

int main(int argc, char** argv) {
#if defined(MOTORTUNE_HAVE_GLOG)
  FLAGS_minloglevel = google::GLOG_FATAL;  // solver chatter would interleave with the command's output
#endif
  return motortune::cli::run_cli(argc, argv, std::cout, std::cerr);
}

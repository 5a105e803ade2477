#include <iostream>

#include "cli.h"

int main(int argc, char** argv) {
  keypose::cli::keep_freed_memory_for_reuse();
  return keypose::cli::run(argc, argv, std::cout, std::cerr);
}

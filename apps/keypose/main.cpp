#include <unistd.h>

#include <iostream>

#include "cli.h"
#include "interrupt.h"

int main(int argc, char** argv) {
  keypose::cli::install_interrupt_handler(std::cout, ::isatty(STDERR_FILENO) == 1);
  return keypose::cli::run(argc, argv, std::cout, std::cerr);
}

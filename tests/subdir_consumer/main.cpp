// A parent project's program: it only has to compile and link against keypose::keypose.
#include <cstdio>

#include "keypose/keypose.h"

int main() {
  std::printf("keypose %s\n", keypose::kVersion);
  return 0;
}

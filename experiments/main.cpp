#include <cstdio>

int main() {
  std::puts("brickyard: not yet");
  return 0;
}

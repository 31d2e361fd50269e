#include <iostream>

#include "zenith/landmark/codec.hpp"
#include "zenith/version.hpp"

int main() {
  const auto ids = zenith::AllValidIds();
  std::cout << "zenith " << zenith::kVersion << ": " << ids.size() << " landmark IDs\n";
  return ids.size() == 4095 ? 0 : 1;
}

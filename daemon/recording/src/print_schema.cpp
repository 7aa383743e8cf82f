// Writes recording_schema.json (the trial CSV schema) for tools in other
// languages; run by the build.
#include <cstdio>

#include "gpt/recording/schema.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: gpt-recording-schema OUT.json\n");
    return 2;
  }
  std::FILE* f = std::fopen(argv[1], "w");
  if (f == nullptr) return 1;
  const std::string j = gpt::recording::schema_json();
  const bool ok = std::fwrite(j.data(), 1, j.size(), f) == j.size();
  return (std::fclose(f) == 0 && ok) ? 0 : 1;
}
